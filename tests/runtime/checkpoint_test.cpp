// Checkpoints: round trip, the training record (version 5, with replay) and older versions, and
// every
// refusal (another spec, other shapes, truncation, corruption, a missing file) leaves the
// agent exactly as it was.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <tuple>
#include <vector>

#include <rewardc/checkpoint.hpp>
#include <rewardc/modular_agent.hpp>
#include <rewardc/monolithic_agent.hpp>

#include "test_mdp.hpp"
#include "tests/support/files.hpp"

using rewardc::testing::TempDir;
using namespace rewardc;
using namespace rewardc::test;
namespace fs = std::filesystem;

namespace {

const RewardFn right_end = [](int n, int) { return n == 4 ? 1.0 : 0.0; };
const RewardFn left_end = [](int n, int a) { return n == 0 ? 0.5 : -0.01 * a; };

AgentConfig config(std::uint64_t seed) {
  AgentConfig c;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::inverse_visits, 0};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
  c.seed = seed;
  return c;
}

using MdpAgent = ModularAgent<MdpModules>;
MdpAgent make_agent(std::uint64_t seed) {
  return MdpAgent(MdpModules{5, 2, {right_end, left_end}}, {{"s", 5, 0}}, config(seed));
}

struct Snapshot {
  std::vector<std::vector<float>> values;
  std::vector<std::vector<std::uint32_t>> visits;
  Rng::State rng;
  std::uint64_t steps;
  bool operator==(const Snapshot&) const = default;
};
template <class A>
Snapshot snapshot(const A& agent) {
  Snapshot s;
  for (const QTable& t : agent.tables()) {
    s.values.emplace_back(t.values().begin(), t.values().end());
    s.visits.emplace_back(t.visit_counts().begin(), t.visit_counts().end());
  }
  s.rng = agent.rng().state();
  s.steps = agent.steps();
  return s;
}

std::vector<char> bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void write_bytes(const fs::path& p, const std::vector<char>& data) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(data.data(), std::streamsize(data.size()));
}

// Loading `file` into a trained agent fails with a message naming the path and `reason`,
// and the agent is exactly as before.
void refused(const fs::path& file, std::uint64_t fingerprint, const std::string& reason) {
  MdpAgent victim = make_agent(77);
  train(victim, chain(5), 0, 500, 30, 8);
  const Snapshot before = snapshot(victim);
  try {
    load_checkpoint(victim, file.string(), fingerprint);
    FAIL("the checkpoint was accepted");
  } catch (const CheckpointError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find(file.string()) != std::string::npos);
    CHECK(what.find(reason) != std::string::npos);
  }
  CHECK(snapshot(victim) == before);
}

}  // namespace

TEST_CASE("a checkpoint round trip restores tables, counts, steps and RNG") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 3000, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL);
  // Nothing but the checkpoint is left in the directory.
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);
  // 32 header + 8 fingerprint + 8 count + 16 shape + 8 steps + 32 RNG + 10 rows x 2 x 8 bytes
  // + 16 for no merged module and no merged row + 96 of training record.
  CHECK(fs::file_size(file) == 32 + 8 + 8 + 16 + 8 + 32 + 10 * 2 * 8 + 16 + 96);

  MdpAgent restored = make_agent(99);
  CHECK_FALSE(snapshot(restored) == snapshot(trained));
  load_checkpoint(restored, file.string(), 0xfeedULL);
  CHECK(snapshot(restored) == snapshot(trained));
  CHECK(restored.steps() == 3000);

  // Both continue identically from there.
  train(trained, chain(5), 0, 1000, 30, 3);
  train(restored, chain(5), 0, 1000, 30, 3);
  CHECK(snapshot(restored) == snapshot(trained));

  // Saving over an existing checkpoint replaces it.
  save_checkpoint(trained, file.string(), 0xfeedULL);
  MdpAgent again = make_agent(5);
  load_checkpoint(again, file.string(), 0xfeedULL);
  CHECK(snapshot(again) == snapshot(trained));
}

TEST_CASE("a checkpoint in memory is the file's bytes, and loads with the file's checks") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 2000, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL);
  const std::vector<unsigned char> bytes =
      checkpoint_bytes(trained, 0xfeedULL, training_record(trained.config()));
  const std::vector<char> on_disk = bytes_of(file);
  CHECK(std::equal(bytes.begin(), bytes.end(), on_disk.begin(), on_disk.end(),
                   [](unsigned char a, char b) { return a == static_cast<unsigned char>(b); }));

  MdpAgent restored = make_agent(99);
  const CheckpointInfo info = load_checkpoint_bytes(restored, bytes, 0xfeedULL);
  CHECK(info.steps == 2000);
  CHECK(snapshot(restored) == snapshot(trained));

  MdpAgent victim = make_agent(7);
  const Snapshot before = snapshot(victim);
  std::vector<unsigned char> damaged = bytes;
  damaged.back() ^= 0xff;
  CHECK_THROWS_WITH(load_checkpoint_bytes(victim, damaged, 0xfeedULL, "pickled agent"),
                    Catch::Contains("pickled agent") && Catch::Contains("corrupted"));
  CHECK_THROWS_WITH(load_checkpoint_bytes(victim, bytes, 0xbeefULL),
                    Catch::Contains("<bytes>") && Catch::Contains("another spec"));
  CHECK(snapshot(victim) == before);
}

TEST_CASE("a monolithic agent round-trips too") {
  TempDir dir;
  const fs::path file = dir.path / "mono.ckpt";
  MonolithicAgent a({{"x", 3, 0}, {"y", 4, -2}}, 3, config(1));
  a.tables()[0].q(0, 7, 2) = 1.25f;
  a.tables()[0].visit_row(0, 11)[0] = 9;
  a.set_steps(42);
  a.rng().next();
  save_checkpoint(a, file.string(), 7);
  MonolithicAgent b({{"x", 3, 0}, {"y", 4, -2}}, 3, config(2));
  load_checkpoint(b, file.string(), 7);
  CHECK(snapshot(b) == snapshot(a));
  CHECK(b.tables()[0].q(0, 7, 2) == 1.25f);
}

TEST_CASE("checkpoints of another spec or shape are refused") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL);
  refused(file, 0xbeefULL, "written for another spec");

  // Same fingerprint, other shapes: one module instead of two.
  const fs::path one = dir.path / "one.ckpt";
  MdpAgent single(MdpModules{5, 2, {right_end}}, {{"s", 5, 0}}, config(1));
  save_checkpoint(single, one.string(), 0xfeedULL);
  refused(one, 0xfeedULL, "table 0 is 5 x 2 in the file, 10 x 2 in the agent");
  const fs::path mono = dir.path / "mono.ckpt";
  MonolithicAgent m({{"s", 5, 0}, {"t", 2, 0}}, 3, config(1));
  save_checkpoint(m, mono.string(), 0xfeedULL);
  refused(mono, 0xfeedULL, "table 0 is 10 x 3 in the file, 10 x 2 in the agent");
}

TEST_CASE("truncated, corrupted and missing checkpoints are refused") {
  TempDir dir;
  const fs::path good = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  save_checkpoint(trained, good.string(), 0xfeedULL);
  const std::vector<char> data = bytes_of(good);
  const fs::path bad = dir.path / "bad.ckpt";

  std::vector<char> cut(data.begin(), data.end() - 1);
  write_bytes(bad, cut);
  refused(bad, 0xfeedULL, "truncated: the header announces");
  cut.resize(10);
  write_bytes(bad, cut);
  refused(bad, 0xfeedULL, "truncated: 10 bytes");
  write_bytes(bad, {});
  refused(bad, 0xfeedULL, "truncated: 0 bytes");

  std::vector<char> longer = data;
  longer.push_back(0);
  write_bytes(bad, longer);
  refused(bad, 0xfeedULL, "trailing bytes");

  // One bit flipped in a Q-value, in the RNG state, in the fingerprint, in the training record:
  // the checksum sees each.
  for (std::size_t at : {data.size() - 200, std::size_t(32 + 8 + 8 + 16 + 8 + 3), std::size_t(33),
                         data.size() - 20}) {
    std::vector<char> flipped = data;
    flipped[at] = char(flipped[at] ^ 0x10);
    write_bytes(bad, flipped);
    refused(bad, 0xfeedULL, "corrupted");
  }
  std::vector<char> magic = data;
  magic[0] = 'X';
  write_bytes(bad, magic);
  refused(bad, 0xfeedULL, "bad magic");
  std::vector<char> version = data;
  version[8] = 6;
  write_bytes(bad, version);
  refused(bad, 0xfeedULL, "format version 6, this build reads 1 to 5");
  version[8] = 0;
  write_bytes(bad, version);
  refused(bad, 0xfeedULL, "format version 0");

  refused(dir.path / "missing.ckpt", 0xfeedULL, "cannot open");
  // The good file still loads after all that.
  MdpAgent fresh = make_agent(3);
  load_checkpoint(fresh, good.string(), 0xfeedULL);
  CHECK(snapshot(fresh) == snapshot(trained));
}

TEST_CASE("a checkpoint that cannot be written leaves no file behind") {
  TempDir dir;
  MdpAgent agent = make_agent(1);
  const fs::path nowhere = dir.path / "no_such_dir" / "agent.ckpt";
  CHECK_THROWS_AS(save_checkpoint(agent, nowhere.string(), 1), CheckpointError);
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 0);
}

// A version 1 file, as builds before merging wrote it: version 5's without the training record
// and the merged section, its header's size and checksum made anew.
TEST_CASE("a version 1 checkpoint still loads") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL);
  std::vector<char> data = bytes_of(file);
  data.resize(data.size() - 96 - 16);
  auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      data[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
    }
  };
  checkpoint_detail::Fnv1a hash;
  hash.add(reinterpret_cast<const unsigned char*>(data.data()) + 32, data.size() - 32);
  put(8, 1, 4);
  put(16, data.size() - 32, 8);
  put(24, hash.hash, 8);
  const fs::path old = dir.path / "old.ckpt";
  write_bytes(old, data);
  MdpAgent restored = make_agent(7);
  load_checkpoint(restored, old.string(), 0xfeedULL);
  CHECK(snapshot(restored) == snapshot(trained));
  // Version 1 with the merged section's bytes is malformed.
  std::vector<char> both = bytes_of(file);
  data = both;
  data.resize(data.size() - 96);
  checkpoint_detail::Fnv1a again;
  again.add(reinterpret_cast<const unsigned char*>(data.data()) + 32, data.size() - 32);
  put(8, 1, 4);
  put(16, data.size() - 32, 8);
  put(24, again.hash, 8);
  write_bytes(old, data);
  MdpAgent victim = make_agent(7);
  CHECK_THROWS_WITH(load_checkpoint(victim, old.string(), 0xfeedULL),
                    Catch::Contains("bytes of tables, their shapes need"));
}

namespace {

// `data` (a checkpoint's bytes) with its header made anew for `version`.
void reheader(std::vector<char>& data, std::uint32_t version) {
  auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      data[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
    }
  };
  checkpoint_detail::Fnv1a hash;
  hash.add(reinterpret_cast<const unsigned char*>(data.data()) + 32, data.size() - 32);
  put(8, version, 4);
  put(16, data.size() - 32, 8);
  put(24, hash.hash, 8);
}

TrainingRecord unusual_record() {
  TrainingRecord r;
  r.arbiter = ArbiterKind::nearest_neighbor;
  r.learner = {LearnerKind::sarsa, 0.95, StepSizeKind::inverse_visits, 0.25};
  r.exploration = ExplorationConfig::boltzmann(Schedule::linear(2.0, 0.5, 1234));
  r.merge = MergeRecord::detected;
  r.relabel = true;
  r.replay = 7;
  r.approximate = true;
  r.reward_fingerprint = 0x1234abcdULL;
  return r;
}

}  // namespace

TEST_CASE("a version 5 checkpoint records how its agent was trained") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  const TrainingRecord written = unusual_record();
  save_checkpoint(trained, file.string(), 0xfeedULL, written);

  const CheckpointInfo info = read_checkpoint_info(file.string());
  CHECK(info.version == 5);
  CHECK(info.fingerprint == 0xfeedULL);
  CHECK(info.steps == 1000);
  MdpAgent restored = make_agent(9);
  const CheckpointInfo loaded = load_checkpoint(restored, file.string(), 0xfeedULL);
  CHECK(snapshot(restored) == snapshot(trained));
  for (const CheckpointInfo* i : {&info, &loaded}) {
    REQUIRE(i->training);
    const TrainingRecord& r = *i->training;
    CHECK(r.arbiter == ArbiterKind::nearest_neighbor);
    CHECK(r.learner.kind == LearnerKind::sarsa);
    CHECK(r.learner.gamma == 0.95);
    CHECK(r.learner.step_size == StepSizeKind::inverse_visits);
    CHECK(r.learner.alpha == 0.25);
    CHECK(r.exploration.kind == ExplorationKind::boltzmann);
    CHECK(r.exploration.parameter.kind == ScheduleKind::linear);
    CHECK(r.exploration.parameter.start == 2.0);
    CHECK(r.exploration.parameter.end == 0.5);
    CHECK(r.exploration.parameter.steps == 1234);
    CHECK(r.merge == MergeRecord::detected);
    CHECK(r.relabel);
    CHECK(r.replay == 7);
    CHECK(r.approximate == std::optional<bool>(true));
    CHECK(r.reward_fingerprint == std::optional<std::uint64_t>(0x1234abcdULL));
    // Nothing differs from what was written.
    CHECK(training_differences(r, written).empty());
  }

  // Without a record: the agent's configuration, approximate and the reward not recorded.
  save_checkpoint(trained, file.string(), 0xfeedULL);
  const CheckpointInfo plain = read_checkpoint_info(file.string());
  REQUIRE(plain.training);
  CHECK(plain.training->arbiter == ArbiterKind::greatest_mass);
  CHECK(plain.training->learner.step_size == StepSizeKind::inverse_visits);
  CHECK(plain.training->exploration.parameter.start == 0.3);
  CHECK_FALSE(plain.training->approximate);
  CHECK_FALSE(plain.training->reward_fingerprint);
  CHECK(plain.training->replay == 0);
  // A replaying agent's configuration records its passes.
  AgentConfig replaying = config(1);
  replaying.replay = 3;
  MdpAgent replayer(MdpModules{5, 2, {right_end, left_end}}, {{"s", 5, 0}}, replaying);
  train(replayer, chain(5), 0, 300, 30, 2);
  save_checkpoint(replayer, file.string(), 0xfeedULL);
  const CheckpointInfo replayed = read_checkpoint_info(file.string());
  REQUIRE(replayed.training);
  CHECK(replayed.training->replay == 3);
  // Its tables load into an agent that does not replay, which the differences name.
  MdpAgent plain_agent = make_agent(2);
  const CheckpointInfo into = load_checkpoint(plain_agent, file.string(), 0xfeedULL);
  CHECK(snapshot(plain_agent) == snapshot(replayer));
  REQUIRE(into.training);
  const std::vector<TrainingDifference> differences =
      training_differences(*into.training, training_record(plain_agent.config()));
  REQUIRE(differences.size() == 1);
  CHECK(differences[0].setting == "replay");
  CHECK(differences[0].recorded == "3");
  CHECK(differences[0].current == "0");
}

// Version 4, as builds before replay wrote it: version 5's without the record's last 8 bytes
// (replay and the reserved word). It loads, its record whole but for replay, which is 0: no
// front end could replay when version 4 was written.
TEST_CASE("a version 4 checkpoint still loads, its replay 0") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  const TrainingRecord written = unusual_record();
  save_checkpoint(trained, file.string(), 0xfeedULL, written);
  std::vector<char> data = bytes_of(file);
  data.resize(data.size() - 8);
  reheader(data, 4);
  const fs::path old = dir.path / "v4.ckpt";
  write_bytes(old, data);
  MdpAgent restored = make_agent(7);
  const CheckpointInfo loaded = load_checkpoint(restored, old.string(), 0xfeedULL);
  CHECK(snapshot(restored) == snapshot(trained));
  const CheckpointInfo read = read_checkpoint_info(old.string());
  for (const CheckpointInfo* i : {&loaded, &read}) {
    CHECK(i->version == 4);
    REQUIRE(i->training);
    CHECK(i->training->replay == 0);
    TrainingRecord expected = written;
    expected.replay = 0;
    CHECK(training_differences(*i->training, expected).empty());
    CHECK(i->training->learner.kind == LearnerKind::sarsa);
    CHECK(i->training->reward_fingerprint == std::optional<std::uint64_t>(0x1234abcdULL));
  }
  // Version 5 without those bytes is malformed: its record would start 8 bytes early.
  reheader(data, 5);
  write_bytes(old, data);
  refused(old, 0xfeedULL, "malformed");
}

TEST_CASE("training differences name each setting with both values") {
  const TrainingRecord recorded = unusual_record();
  TrainingRecord current = training_record(config(1));
  current.approximate = false;
  current.reward_fingerprint = 0x99ULL;
  std::vector<std::string> lines;
  for (const TrainingDifference& d : training_differences(recorded, current)) {
    lines.push_back(d.setting + " " + d.recorded + " / " + d.current);
  }
  CHECK(lines == std::vector<std::string>{
                     "learner sarsa / q",
                     "arbiter nearest_neighbor / greatest_mass",
                     "gamma 0.95 / 0.9",
                     "exploration Boltzmann temperature 2 to 0.5 over 1234 steps / 0.3",
                     "merge detected / off",
                     "relabel on / off",
                     "replay 7 / 0",
                     "approximate on / off",
                     "reward 0x1234abcd / 0x99",
                 });
  // What a side did not record is not compared.
  current.approximate.reset();
  current.reward_fingerprint.reset();
  CHECK(training_differences(recorded, current).size() == 7);
  // A constant step size that differs; epsilon against epsilon.
  TrainingRecord a = training_record(config(1));
  TrainingRecord b = a;
  a.learner.step_size = b.learner.step_size = StepSizeKind::constant;
  a.learner.alpha = 0.1;
  b.learner.alpha = 0.5;
  b.exploration.parameter = Schedule::constant(0.05);
  const std::vector<TrainingDifference> two = training_differences(a, b);
  REQUIRE(two.size() == 2);
  CHECK(two[0].setting == "alpha");
  CHECK(two[0].recorded == "0.1");
  CHECK(two[0].current == "0.5");
  CHECK(two[1].setting == "epsilon");
  CHECK(two[1].recorded == "0.3");
  CHECK(two[1].current == "0.05");
}

// Version 3, as builds before the training record wrote it: version 5's without its last 96
// bytes. It loads, and says it recorded nothing.
TEST_CASE("a version 3 checkpoint still loads, its training not recorded") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 1000, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL, unusual_record());
  std::vector<char> data = bytes_of(file);
  data.resize(data.size() - 96);
  reheader(data, 3);
  const fs::path old = dir.path / "v3.ckpt";
  write_bytes(old, data);
  MdpAgent restored = make_agent(7);
  const CheckpointInfo info = load_checkpoint(restored, old.string(), 0xfeedULL);
  CHECK(snapshot(restored) == snapshot(trained));
  CHECK(info.version == 3);
  CHECK_FALSE(info.training);
  const CheckpointInfo read = read_checkpoint_info(old.string());
  CHECK(read.version == 3);
  CHECK(read.steps == 1000);
  CHECK_FALSE(read.training);
  // Version 4 without its record is malformed: the merged section's count is read from the
  // wrong bytes, or the body is too short.
  reheader(data, 4);
  write_bytes(old, data);
  refused(old, 0xfeedULL, "malformed");
}

TEST_CASE("a training record out of its enumerations' ranges is refused") {
  TempDir dir;
  const fs::path file = dir.path / "agent.ckpt";
  MdpAgent trained = make_agent(1);
  train(trained, chain(5), 0, 500, 30, 2);
  save_checkpoint(trained, file.string(), 0xfeedULL, unusual_record());
  const std::vector<char> good = bytes_of(file);
  const std::size_t record = good.size() - 96;
  // The learner (the record's first u32), the arbiter (at 24), merge (at 36), approximate (at
  // 76), replay (at 88): each one past its last value.
  for (const auto& [at, value, reason] :
       {std::tuple<std::size_t, char, std::string>{0, 9, "the training record's learner is 9"},
        {24, 9, "the training record's arbiter is 9"},
        {36, 9, "the training record's merge is 9"},
        {76, 9, "the training record's approximate is 9"},
        {88, 101, "the training record's replay is 101"}}) {
    std::vector<char> bad = good;
    bad[record + at] = value;
    reheader(bad, 5);
    write_bytes(file, bad);
    refused(file, 0xfeedULL, "malformed: " + reason);
    CHECK_THROWS_WITH(read_checkpoint_info(file.string()), Catch::Contains(reason));
  }
}

TEST_CASE("a version 4 or 5 body too short for its training record is refused") {
  TempDir dir;
  const fs::path file = dir.path / "short.ckpt";
  // A header and a body of a fingerprint only: version 3 reads a field past it, versions 4 and 5
  // have no room for their records.
  std::vector<char> data(32 + 8, 0);
  std::copy(checkpoint_detail::magic.begin(), checkpoint_detail::magic.end(), data.begin());
  data[32] = char(0xed);
  data[33] = char(0xfe);
  for (const auto& [version, reason] :
       {std::pair<std::uint32_t, std::string>{5,
                                              "malformed: the body is too short for its "
                                              "training record"},
        {4, "malformed: the body is too short for its training record"},
        {3, "malformed: the body ends inside a field"}}) {
    reheader(data, version);
    write_bytes(file, data);
    refused(file, 0xfeedULL, reason);
    CHECK_THROWS_WITH(read_checkpoint_info(file.string()), Catch::Contains(reason));
  }
}
