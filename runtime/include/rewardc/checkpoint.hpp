// Checkpoints: an agent's Q-tables, visit counts, step count, RNG state and how it was trained
// in one file, written atomically (temporary file, fsync, rename) and checked completely before
// loading.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <bit>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rewardc/atomic_file.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/q_table.hpp"
#include "rewardc/rng.hpp"
#include "rewardc/sparse_q_table.hpp"
#include "rewardc/training_record.hpp"

namespace rewardc {

// A modular agent that merges also saves and restores its merged modules.
template <class A>
concept HasMergedModules = requires(A& a, const A& ca, std::vector<MergedModule> m,
                                    SparseQTable t) {
  { ca.merged_modules() } -> std::convertible_to<std::span<const MergedModule>>;
  { ca.merged_table() } -> std::same_as<const SparseQTable&>;
  { ca.merged_fit_error(m, t) } -> std::same_as<std::optional<std::string>>;
  a.restore_merged(m, t);
};

// Both agents satisfy it.
template <class A>
concept Checkpointable = requires(A& a, const A& ca, std::uint64_t n) {
  { a.tables() } -> std::same_as<std::vector<QTable>&>;
  { ca.tables() } -> std::same_as<const std::vector<QTable>&>;
  { a.rng() } -> std::same_as<Rng&>;
  { ca.rng() } -> std::same_as<const Rng&>;
  { ca.steps() } -> std::convertible_to<std::uint64_t>;
  a.set_steps(n);
};

class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(const std::string& path, const std::string& reason)
      : std::runtime_error("checkpoint '" + path + "': " + reason) {}
};

// The file, every integer little-endian:
//   0   8 bytes  magic "RWDCCKPT"
//   8   u32      format version (5; version 4, the same with the training record's first
//                88 bytes only, loads with replay 0, since it was written before a front end
//                could replay; version 3, without the training record, version 2, also without
//                residual marks, and version 1, also without the merged section, load, their
//                training "not recorded")
//   12  u32      0 (reserved)
//   16  u64      body size in bytes (everything from offset 32)
//   24  u64      FNV-1a 64 of the body
//   32  body:    u64 spec fingerprint, u64 table count T, T x (u64 rows, u64 actions),
//                u64 steps, 4 x u64 RNG state,
//                then per table rows*actions f32 Q-values (row-major), then as many u32
//                visit counts;
//                then the merged section: u64 merged modules M, M x (u32 first, u32 second,
//                u64 created step, u32 trigger, u32 0, f64 discrepancy, u64 marks, u64 loss
//                marks, u64 surprise marks, u64 growth marks, u64 residual marks), u64 rows R,
//                R x (u32 merged module, u32 0, u64 first's state, u64 second's state),
//                R*actions f32 Q-values, as many u32 visit counts (M = R = 0 for an agent that
//                does not merge);
//                then the training record (TrainingRecord, 96 bytes; version 4's, 88): u32
//                learner, u32 step size kind, f64 alpha, f64 gamma, u32 arbiter, u32
//                exploration kind, u32 schedule kind, u32 merge (0 off, 1 auto, 2 detected),
//                f64 schedule start, f64 end, u64 steps, f64 decay, u32 relabel (0, 1), u32
//                approximate (0, 1, or 2: not recorded), u64 reward fingerprint (0: not
//                recorded), then (version 5) u32 replay passes (0 .. 100), u32 0. Enumerations
//                are their enum's ordinals.
namespace checkpoint_detail {

inline constexpr std::array<char, 8> magic{'R', 'W', 'D', 'C', 'C', 'K', 'P', 'T'};
inline constexpr std::uint32_t version = 5;
inline constexpr std::uint32_t oldest_version = 1;
inline constexpr std::size_t header_bytes = 32;
// The training record's bytes in a file of `file_version`: none before 4, 88 in 4, whose
// record ends at the reward fingerprint, 96 from 5 on (replay and a reserved u32).
constexpr std::size_t training_bytes(std::uint32_t file_version) {
  return file_version >= 5 ? 96 : file_version == 4 ? 88 : 0;
}

struct Fnv1a {
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  void add(const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      hash = (hash ^ p[i]) * 0x100000001b3ULL;
    }
  }
};

inline void put_u64(unsigned char* p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) {
    p[i] = static_cast<unsigned char>(v >> (8 * i));
  }
}
inline void put_u32(unsigned char* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    p[i] = static_cast<unsigned char>(v >> (8 * i));
  }
}
inline std::uint64_t get_u64(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) {
    v |= std::uint64_t(p[i]) << (8 * i);
  }
  return v;
}
inline std::uint32_t get_u32(const unsigned char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    v |= std::uint32_t(p[i]) << (8 * i);
  }
  return v;
}

inline std::string errno_text() {
  return std::strerror(errno);
}

// Buffered writes of the body to a file descriptor, hashing as it goes.
class BodyWriter {
 public:
  BodyWriter(int fd, const std::string& path) : fd_(fd), path_(path) { buffer_.reserve(1 << 16); }
  // Into memory: the body is appended to `memory` instead of written to a file.
  BodyWriter(std::vector<unsigned char>& memory, const std::string& path)
      : fd_(-1), path_(path), memory_(&memory) {
    buffer_.reserve(1 << 16);
  }
  void u64(std::uint64_t v) {
    unsigned char b[8];
    put_u64(b, v);
    bytes(b, 8);
  }
  void u32(std::uint32_t v) {
    unsigned char b[4];
    put_u32(b, v);
    bytes(b, 4);
  }
  void bytes(const unsigned char* p, std::size_t n) {
    hash_.add(p, n);
    size_ += n;
    buffer_.insert(buffer_.end(), p, p + n);
    if (buffer_.size() >= (1 << 16)) {
      flush();
    }
  }
  void flush() {
    if (memory_ != nullptr) {
      memory_->insert(memory_->end(), buffer_.begin(), buffer_.end());
    } else {
      write_all(fd_, path_, buffer_.data(), buffer_.size());
    }
    buffer_.clear();
  }
  std::uint64_t hash() const { return hash_.hash; }
  std::uint64_t size() const { return size_; }

  static void write_all(int fd, const std::string& path, const unsigned char* p, std::size_t n) {
    while (n > 0) {
      const ssize_t w = ::write(fd, p, n);
      if (w < 0) {
        if (errno == EINTR) {
          continue;
        }
        throw CheckpointError(path, "cannot write: " + errno_text());
      }
      p += w;
      n -= std::size_t(w);
    }
  }

 private:
  int fd_;
  const std::string& path_;
  std::vector<unsigned char>* memory_ = nullptr;
  std::vector<unsigned char> buffer_;
  Fnv1a hash_;
  std::uint64_t size_ = 0;
};

inline std::vector<unsigned char> read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw CheckpointError(path, "cannot open: " + errno_text());
  }
  std::vector<unsigned char> data;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size > 0) {
    data.reserve(std::size_t(st.st_size));
  }
  unsigned char chunk[1 << 16];
  while (true) {
    const ssize_t r = ::read(fd, chunk, sizeof chunk);
    if (r < 0) {
      if (errno == EINTR) {
        continue;
      }
      const std::string why = errno_text();
      ::close(fd);
      throw CheckpointError(path, "cannot read: " + why);
    }
    if (r == 0) {
      break;
    }
    data.insert(data.end(), chunk, chunk + r);
  }
  ::close(fd);
  return data;
}

// A file whose header, length and checksum are checked; the body starts at header_bytes.
struct CheckedFile {
  std::vector<unsigned char> data;
  std::uint32_t version = 0;
  std::uint64_t body_size = 0;
  const unsigned char* body() const { return data.data() + header_bytes; }
};

// `data` checked as a checkpoint file's bytes; `path` names it in errors.
inline CheckedFile check_bytes(std::vector<unsigned char> data_in, const std::string& path) {
  CheckedFile file;
  file.data = std::move(data_in);
  const std::vector<unsigned char>& data = file.data;
  if (data.size() < header_bytes) {
    throw CheckpointError(path, "truncated: " + std::to_string(data.size()) +
                                    " bytes, shorter than the " + std::to_string(header_bytes) +
                                    "-byte header");
  }
  if (std::memcmp(data.data(), magic.data(), magic.size()) != 0) {
    throw CheckpointError(path, "not a rewardc checkpoint (bad magic)");
  }
  file.version = get_u32(data.data() + 8);
  if (file.version < oldest_version || file.version > version) {
    throw CheckpointError(path, "format version " + std::to_string(file.version) +
                                    ", this build reads " + std::to_string(oldest_version) +
                                    " to " + std::to_string(version));
  }
  file.body_size = get_u64(data.data() + 16);
  const std::uint64_t actual = data.size() - header_bytes;
  if (actual != file.body_size) {
    throw CheckpointError(path,
                          std::string(actual < file.body_size ? "truncated" : "trailing bytes") +
                              ": the header announces " + std::to_string(file.body_size) +
                              " body bytes, the file holds " + std::to_string(actual));
  }
  Fnv1a hash;
  hash.add(file.body(), file.body_size);
  if (hash.hash != get_u64(data.data() + 24)) {
    throw CheckpointError(path, "corrupted: the checksum does not match the contents");
  }
  if (file.version >= 4 && file.body_size < 8 + training_bytes(file.version)) {
    throw CheckpointError(path, "malformed: the body is too short for its training record");
  }
  return file;
}

inline CheckedFile read_checked(const std::string& path) {
  return check_bytes(read_file(path), path);
}

inline void write_training(BodyWriter& body, const TrainingRecord& r) {
  body.u32(std::uint32_t(r.learner.kind));
  body.u32(std::uint32_t(r.learner.step_size));
  body.u64(std::bit_cast<std::uint64_t>(r.learner.alpha));
  body.u64(std::bit_cast<std::uint64_t>(r.learner.gamma));
  body.u32(std::uint32_t(r.arbiter));
  body.u32(std::uint32_t(r.exploration.kind));
  body.u32(std::uint32_t(r.exploration.parameter.kind));
  body.u32(std::uint32_t(r.merge));
  body.u64(std::bit_cast<std::uint64_t>(r.exploration.parameter.start));
  body.u64(std::bit_cast<std::uint64_t>(r.exploration.parameter.end));
  body.u64(r.exploration.parameter.steps);
  body.u64(std::bit_cast<std::uint64_t>(r.exploration.parameter.decay));
  body.u32(r.relabel ? 1 : 0);
  body.u32(r.approximate ? (*r.approximate ? 1 : 0) : 2);
  body.u64(r.reward_fingerprint.value_or(0));
  body.u32(std::uint32_t(r.replay));
  body.u32(0);
}

// The record at `p` (training_bytes(file_version) of a checked body), every enumeration and
// replay's range checked.
inline TrainingRecord read_training(const unsigned char* p, std::uint32_t file_version,
                                    const std::string& path) {
  std::size_t at = 0;
  auto u32 = [&] {
    const std::uint32_t v = get_u32(p + at);
    at += 4;
    return v;
  };
  auto u64 = [&] {
    const std::uint64_t v = get_u64(p + at);
    at += 8;
    return v;
  };
  auto f64 = [&] { return std::bit_cast<double>(u64()); };
  auto choice = [&](const char* what, std::uint32_t limit) {
    const std::uint32_t v = u32();
    if (v >= limit) {
      throw CheckpointError(path, std::string("malformed: the training record's ") + what + " is " +
                                      std::to_string(v));
    }
    return v;
  };
  TrainingRecord r;
  r.learner.kind = LearnerKind(choice("learner", std::uint32_t(learner_names.size())));
  r.learner.step_size = StepSizeKind(choice("step size", 2));
  r.learner.alpha = f64();
  r.learner.gamma = f64();
  r.arbiter = ArbiterKind(choice("arbiter", std::uint32_t(arbiter_names.size())));
  r.exploration.kind = ExplorationKind(choice("exploration", 2));
  r.exploration.parameter.kind = ScheduleKind(choice("schedule", 3));
  r.merge = MergeRecord(choice("merge", std::uint32_t(merge_record_names.size())));
  r.exploration.parameter.start = f64();
  r.exploration.parameter.end = f64();
  r.exploration.parameter.steps = u64();
  r.exploration.parameter.decay = f64();
  r.relabel = choice("relabel", 2) != 0;
  if (const std::uint32_t approximate = choice("approximate", 3); approximate != 2) {
    r.approximate = approximate == 1;
  }
  if (const std::uint64_t reward = u64(); reward != 0) {
    r.reward_fingerprint = reward;
  }
  if (file_version >= 5) {
    r.replay = std::int32_t(choice("replay", 101));
  }
  return r;
}

}  // namespace checkpoint_detail

// What a checkpoint says of itself, beside its tables: its format version, the spec
// fingerprint it was written for, its agent's step count, and how it was trained (nothing
// for versions 1 to 3, which did not record it).
struct CheckpointInfo {
  std::uint32_t version = 0;
  std::uint64_t fingerprint = 0;
  std::uint64_t steps = 0;
  std::optional<TrainingRecord> training;
};

// Reads and checks `path` as load_checkpoint does up to its contents (magic, version, length,
// checksum, the training record), without an agent: for a front end that chooses the agent's
// settings from the record, or compares them before loading. Throws CheckpointError.
inline CheckpointInfo read_checkpoint_info(const std::string& path) {
  using namespace checkpoint_detail;
  const CheckedFile file = read_checked(path);
  CheckpointInfo info;
  info.version = file.version;
  if (file.body_size < 8) {
    throw CheckpointError(path, "malformed: the body ends inside a field");
  }
  info.fingerprint = get_u64(file.body());
  // The steps follow the table shapes: 8 fingerprint, 8 count, 16 per table.
  const std::uint64_t count = file.body_size >= 16 ? get_u64(file.body() + 8) : 0;
  if (file.body_size < 24 || count > (file.body_size - 24) / 16) {
    throw CheckpointError(path, "malformed: the body ends inside a field");
  }
  info.steps = get_u64(file.body() + 16 + count * 16);
  if (file.version >= 4) {
    info.training = read_training(file.body() + file.body_size - training_bytes(file.version),
                                  file.version, path);
  }
  return info;
}

// Writes `agent` to `path` atomically, by AtomicFile's rules (atomic_file.hpp): the old file,
// if any, stays whole until the rename and keeps its permissions; a write-protected file, a
// directory, a device or a FIFO is refused.
// `fingerprint` identifies the spec (and whatever else must match on load); `training` is how
// the agent was trained, which loading reports and does not check.
namespace checkpoint_detail {
inline void fill_header(unsigned char* header, const BodyWriter& body);
template <Checkpointable Agent>
void write_body(const Agent& agent, BodyWriter& body, std::uint64_t fingerprint,
                const TrainingRecord& training);
}  // namespace checkpoint_detail

template <Checkpointable Agent>
void save_checkpoint(const Agent& agent, const std::string& path, std::uint64_t fingerprint,
                     const TrainingRecord& training) {
  using namespace checkpoint_detail;
  // Asked before opening: opening a FIFO to write waits for a reader.
  struct stat st {};
  const bool special =
      ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISDIR(st.st_mode);
  std::optional<AtomicFile> file;
  try {
    if (!special) {
      file.emplace(path);
    }
  } catch (const AtomicFileError& e) {
    throw CheckpointError(path, e.what());
  }
  if (special || file->in_place()) {
    throw CheckpointError(path,
                          "not a regular file: a checkpoint replaces its file whole, which "
                          "a device or FIFO cannot be; name a file");
  }
  const int fd = file->fd();
  {
    unsigned char header[header_bytes] = {};
    BodyWriter::write_all(fd, path, header, header_bytes);  // rewritten once the hash is known
    BodyWriter body(fd, path);
    checkpoint_detail::write_body(agent, body, fingerprint, training);
    checkpoint_detail::fill_header(header, body);
    if (::lseek(fd, 0, SEEK_SET) != 0) {
      throw CheckpointError(path, "cannot seek in its temporary file: " + errno_text());
    }
    BodyWriter::write_all(fd, path, header, header_bytes);
  }
  try {
    file->commit();
  } catch (const AtomicFileError& e) {
    throw CheckpointError(path, e.what());
  }
}

// The checkpoint file's bytes, in memory: what save_checkpoint writes, for a front end that
// carries an agent elsewhere than in a file (Python's pickle). load_checkpoint_bytes reads them.
template <Checkpointable Agent>
std::vector<unsigned char> checkpoint_bytes(const Agent& agent, std::uint64_t fingerprint,
                                            const TrainingRecord& training) {
  using namespace checkpoint_detail;
  const std::string name = "<bytes>";
  std::vector<unsigned char> out(header_bytes, 0);
  BodyWriter body(out, name);
  write_body(agent, body, fingerprint, training);
  fill_header(out.data(), body);
  return out;
}

namespace checkpoint_detail {

inline void fill_header(unsigned char* header, const BodyWriter& body) {
  std::memcpy(header, magic.data(), magic.size());
  put_u32(header + 8, version);
  put_u32(header + 12, 0);
  put_u64(header + 16, body.size());
  put_u64(header + 24, body.hash());
}

template <Checkpointable Agent>
void write_body(const Agent& agent, BodyWriter& body, std::uint64_t fingerprint,
                const TrainingRecord& training) {
  {
    const std::vector<QTable>& tables = agent.tables();
    body.u64(fingerprint);
    body.u64(tables.size());
    for (const QTable& t : tables) {
      body.u64(std::uint64_t(t.rows()));
      body.u64(std::uint64_t(t.actions()));
    }
    body.u64(agent.steps());
    for (std::uint64_t word : agent.rng().state()) {
      body.u64(word);
    }
    for (const QTable& t : tables) {
      for (float q : t.values()) {
        body.u32(std::bit_cast<std::uint32_t>(q));
      }
      for (std::uint32_t n : t.visit_counts()) {
        body.u32(n);
      }
    }
    if constexpr (HasMergedModules<Agent>) {
      const std::span<const MergedModule> merged = agent.merged_modules();
      body.u64(merged.size());
      for (const MergedModule& m : merged) {
        body.u32(m.first);
        body.u32(m.second);
        body.u64(m.created_step);
        body.u32(std::uint32_t(m.trigger));
        body.u32(0);
        body.u64(std::bit_cast<std::uint64_t>(m.discrepancy));
        body.u64(m.marks);
        body.u64(m.loss_marks);
        body.u64(m.surprise_marks);
        body.u64(m.growth_marks);
        body.u64(m.residual_marks);
      }
      const SparseQTable& t = agent.merged_table();
      body.u64(merged.empty() ? 0 : t.rows());
      if (!merged.empty()) {
        for (const MergedKey& k : t.keys()) {
          body.u32(k.merged);
          body.u32(0);
          body.u64(k.first);
          body.u64(k.second);
        }
        for (float q : t.values()) {
          body.u32(std::bit_cast<std::uint32_t>(q));
        }
        for (std::uint32_t n : t.visit_counts()) {
          body.u32(n);
        }
      }
    } else {
      body.u64(0);
      body.u64(0);
    }
    write_training(body, training);
    body.flush();
  }
}

}  // namespace checkpoint_detail

// Without a record: what the agent's configuration says (training_record), approximate and the
// reward not recorded. What generated agents' users call (`NS::training_record(config)` records
// those too).
template <Checkpointable Agent>
void save_checkpoint(const Agent& agent, const std::string& path, std::uint64_t fingerprint) {
  if constexpr (requires { agent.config(); }) {
    save_checkpoint(agent, path, fingerprint, training_record(agent.config()));
  } else {
    save_checkpoint(agent, path, fingerprint, TrainingRecord{});
  }
}

// Loads `path` into `agent`, or throws CheckpointError naming the path and the reason with
// the agent untouched: the whole file is read and checked (magic, version, length, checksum,
// fingerprint, every table's shape, the RNG state, the training record) before the first byte
// is copied in. Returns what the file says of itself; its training record is the caller's to
// compare (training_differences): a table trained otherwise still loads.
template <Checkpointable Agent>
CheckpointInfo load_checkpoint(Agent& agent, const std::string& path, std::uint64_t fingerprint);

namespace checkpoint_detail {
template <Checkpointable Agent>
CheckpointInfo load_checked(Agent& agent, const CheckedFile& file, const std::string& path,
                            std::uint64_t fingerprint);
}

template <Checkpointable Agent>
CheckpointInfo load_checkpoint(Agent& agent, const std::string& path, std::uint64_t fingerprint) {
  return checkpoint_detail::load_checked(agent, checkpoint_detail::read_checked(path), path,
                                         fingerprint);
}

// load_checkpoint from the file's bytes in memory (checkpoint_bytes); `name` names them in
// errors.
template <Checkpointable Agent>
CheckpointInfo load_checkpoint_bytes(Agent& agent, std::span<const unsigned char> bytes,
                                     std::uint64_t fingerprint,
                                     const std::string& name = "<bytes>") {
  return checkpoint_detail::load_checked(
      agent, checkpoint_detail::check_bytes({bytes.begin(), bytes.end()}, name), name, fingerprint);
}

namespace checkpoint_detail {

template <Checkpointable Agent>
CheckpointInfo load_checked(Agent& agent, const CheckedFile& file, const std::string& path,
                            std::uint64_t fingerprint) {
  const std::uint32_t file_version = file.version;
  const unsigned char* body = file.body();
  // The training record is the body's tail; the fields before it end where it begins.
  const std::uint64_t body_size = file.body_size - training_bytes(file_version);
  CheckpointInfo info;
  info.version = file_version;
  info.fingerprint = fingerprint;
  if (file_version >= 4) {
    info.training = read_training(body + body_size, file_version, path);
  }
  // The checksum vouches for the bytes; what follows checks they fit this agent.
  std::size_t at = 0;
  auto need = [&](std::uint64_t n) {
    if (n > body_size - at) {
      throw CheckpointError(path, "malformed: the body ends inside a field");
    }
  };
  auto next_u64 = [&] {
    need(8);
    const std::uint64_t v = get_u64(body + at);
    at += 8;
    return v;
  };
  if (const std::uint64_t f = next_u64(); f != fingerprint) {
    throw CheckpointError(path, "written for another spec (fingerprint " + std::to_string(f) +
                                    ", this agent's is " + std::to_string(fingerprint) + ")");
  }
  std::vector<QTable>& tables = agent.tables();
  if (const std::uint64_t count = next_u64(); count != tables.size()) {
    throw CheckpointError(path, "holds " + std::to_string(count) + " tables, the agent has " +
                                    std::to_string(tables.size()));
  }
  std::uint64_t entries = 0;
  for (std::size_t t = 0; t < tables.size(); ++t) {
    const std::uint64_t rows = next_u64();
    const std::uint64_t actions = next_u64();
    if (rows != std::uint64_t(tables[t].rows()) || actions != std::uint64_t(tables[t].actions())) {
      throw CheckpointError(path, "table " + std::to_string(t) + " is " + std::to_string(rows) +
                                      " x " + std::to_string(actions) + " in the file, " +
                                      std::to_string(tables[t].rows()) + " x " +
                                      std::to_string(tables[t].actions()) + " in the agent");
    }
    entries += rows * actions;
  }
  const std::uint64_t steps = next_u64();
  Rng::State state{};
  for (auto& word : state) {
    word = next_u64();
  }
  if (state == Rng::State{}) {
    throw CheckpointError(path, "malformed: an all-zero RNG state");
  }
  const std::size_t tables_at = at;
  if (file_version == 1 && body_size - at != entries * 8) {
    throw CheckpointError(path, "malformed: " + std::to_string(body_size - at) +
                                    " bytes of tables, their shapes need " +
                                    std::to_string(entries * 8));
  }
  need(entries * 8);
  at += entries * 8;
  // The merged section (versions 2 to 5), read whole and checked against the agent before
  // anything is copied in.
  std::vector<MergedModule> merged;
  std::int32_t actions = tables.empty() ? 1 : tables.front().actions();
  SparseQTable merged_table(actions);
  if (file_version >= 2) {
    auto next_u32 = [&] {
      need(4);
      const std::uint32_t v = get_u32(body + at);
      at += 4;
      return v;
    };
    const std::uint64_t count = next_u64();
    // A record's bytes; version 2's have no residual marks (and know no residual trigger).
    const std::uint64_t record = file_version >= 3 ? 72 : 64;
    const std::uint32_t last_trigger =
        std::uint32_t(file_version >= 3 ? MergeTrigger::residual : MergeTrigger::growth);
    need(count > (body_size - at) / record ? body_size : count * record);
    for (std::uint64_t j = 0; j < count; ++j) {
      MergedModule m;
      m.first = next_u32();
      m.second = next_u32();
      m.created_step = next_u64();
      const std::uint32_t trigger = next_u32();
      if (trigger > last_trigger) {
        throw CheckpointError(path, "malformed: merged module " + std::to_string(j) +
                                        " has trigger " + std::to_string(trigger));
      }
      m.trigger = MergeTrigger(trigger);
      (void)next_u32();
      m.discrepancy = std::bit_cast<double>(next_u64());
      m.marks = next_u64();
      m.loss_marks = next_u64();
      m.surprise_marks = next_u64();
      m.growth_marks = next_u64();
      m.residual_marks = file_version >= 3 ? next_u64() : 0;
      merged.push_back(m);
    }
    const std::uint64_t rows = next_u64();
    const std::uint64_t row_bytes = 24 + std::uint64_t(actions) * 8;
    if (rows > (body_size - at) / row_bytes || rows * row_bytes != body_size - at) {
      throw CheckpointError(path, "malformed: " + std::to_string(body_size - at) + " bytes for " +
                                      std::to_string(rows) + " merged rows of " +
                                      std::to_string(actions) + " actions");
    }
    std::vector<MergedKey> keys;
    for (std::uint64_t r = 0; r < rows; ++r) {
      MergedKey k;
      k.merged = next_u32();
      (void)next_u32();
      k.first = next_u64();
      k.second = next_u64();
      if (merged_table.find(k) != SparseQTable::none) {
        throw CheckpointError(path,
                              "malformed: merged row " + std::to_string(r) + " repeats a state");
      }
      // The values follow all R keys: after key r, R - r - 1 keys on.
      std::vector<float> values(std::size_t(actions), 0.0f);
      for (std::int32_t a = 0; a < actions; ++a) {
        values[std::size_t(a)] = std::bit_cast<float>(get_u32(
            body + at + (rows - r - 1) * 24 + (r * std::uint64_t(actions) + std::uint64_t(a)) * 4));
      }
      merged_table.insert(k, values);
    }
    for (std::uint64_t r = 0; r < rows; ++r) {
      std::uint32_t* n = merged_table.visit_row(std::uint32_t(r));
      for (std::int32_t a = 0; a < actions; ++a) {
        n[a] = get_u32(body + at + rows * std::uint64_t(actions) * 4 +
                       (r * std::uint64_t(actions) + std::uint64_t(a)) * 4);
      }
    }
    at += rows * std::uint64_t(actions) * 8;
  }
  if (at != body_size) {
    throw CheckpointError(
        path, "malformed: " + std::to_string(body_size - at) + " bytes after the last field");
  }
  if constexpr (HasMergedModules<Agent>) {
    if (auto why = agent.merged_fit_error(merged, merged_table)) {
      throw CheckpointError(path, *why);
    }
  } else if (!merged.empty()) {
    throw CheckpointError(path, "holds " + std::to_string(merged.size()) +
                                    " merged modules, and this agent has none");
  }
  at = tables_at;
  // An agent whose merged modules are restored between episodes only would refuse them below,
  // after its tables were replaced: refused here, before anything changes.
  if constexpr (requires { Agent::restores_between_episodes_only; }) {
    if (Agent::restores_between_episodes_only && agent.in_episode()) {
      throw CheckpointError(path,
                            "an episode is in progress: this agent loads a checkpoint between "
                            "episodes only (end it, or abandon_episode(), first)");
    }
  }
  // Everything is checked; from here nothing can fail.
  for (QTable& t : tables) {
    for (float& q : t.values()) {
      q = std::bit_cast<float>(get_u32(body + at));
      at += 4;
    }
    for (std::uint32_t& n : t.visit_counts()) {
      n = get_u32(body + at);
      at += 4;
    }
  }
  agent.set_steps(steps);
  agent.rng().set_state(state);
  // The episode in progress learned on the tables just replaced: its replay would make those
  // updates on these (AgentConfig::replay).
  if constexpr (requires { agent.discard_replay(); }) {
    agent.discard_replay();
  }
  if constexpr (HasMergedModules<Agent>) {
    agent.restore_merged(std::move(merged), std::move(merged_table));
  }
  info.steps = steps;
  return info;
}

}  // namespace checkpoint_detail

}  // namespace rewardc
