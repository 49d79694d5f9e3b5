// The sweep machinery: shards, atomic result files, the thread pool and the progress line.
#include "sweep.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <thread>

#include <fmt/format.h>

namespace rewardc::experiments {

namespace fs = std::filesystem;

void parse_shard(const std::string& text, SweepOptions& options) {
  const auto slash = text.find('/');
  const auto bad = [&] {
    return std::invalid_argument("--shard " + text +
                                 ": expected K/N with 0 <= K < N, e.g. 0/4 (Slurm: "
                                 "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
  };
  // Digits only: from_chars would take "-0" for 0.
  if (slash == std::string::npos || text.find_first_not_of("0123456789/") != std::string::npos) {
    throw bad();
  }
  std::int32_t k = -1;
  std::int32_t n = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  auto [p1, e1] = std::from_chars(begin, begin + slash, k);
  auto [p2, e2] = std::from_chars(begin + slash + 1, end, n);
  if (e1 != std::errc{} || e2 != std::errc{} || p1 != begin + slash || p2 != end || n <= 0 ||
      k < 0 || k >= n) {
    throw bad();
  }
  options.shard = k;
  options.shards = n;
}

void write_atomically(const fs::path& path, const std::string& text) {
  // The temporary's name is unique per process and thread, so concurrent writers (threads,
  // or two shards by mistake on one file system) never share one.
  const std::size_t thread = std::hash<std::thread::id>{}(std::this_thread::get_id());
  fs::path temp = path;
  temp += fmt::format(".tmp.{}.{:x}", ::getpid(), thread);
  {
    std::ofstream file(temp, std::ios::binary | std::ios::trunc);
    file << text;
    file.flush();
    if (!file) {
      throw std::runtime_error("cannot write " + temp.string());
    }
  }
  std::error_code error;
  fs::rename(temp, path, error);
  if (error) {
    fs::remove(temp);
    throw std::runtime_error("cannot rename " + temp.string() + " to " + path.string() + ": " +
                             error.message());
  }
}

namespace {

std::string read_file(const fs::path& path) {
  std::ifstream file(path, std::ios::binary);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

// The progress line: on a terminal only, at most five times a second, erased at the end.
class Progress {
 public:
  Progress(std::string name, std::size_t total, std::size_t skipped, bool wanted)
      : name_(std::move(name)),
        total_(total),
        skipped_(skipped),
        shown_(wanted && ::isatty(STDERR_FILENO) != 0),
        start_(std::chrono::steady_clock::now()) {
    show(true);
  }
  void finished_one() {
    std::lock_guard lock(mutex_);
    ++done_;
    show(done_ == total_);
  }
  ~Progress() {
    if (shown_) {
      std::fprintf(stderr, "\r\033[K");
      std::fflush(stderr);
    }
  }

 private:
  void show(bool force) {
    if (!shown_) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(200)) {
      return;
    }
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    std::fprintf(stderr, "\r\033[K%s: %zu of %zu runs done (%zu already there), %.0f s",
                 name_.c_str(), done_, total_, skipped_, elapsed);
    std::fflush(stderr);
  }

  std::mutex mutex_;
  std::string name_;
  std::size_t total_;
  std::size_t skipped_;
  std::size_t done_ = 0;
  bool shown_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace

std::string SweepOptions::learning_settings() const {
  return fmt::format("alpha={} gamma={} epsilon={}", exact(alpha), exact(gamma), exact(epsilon));
}

std::string learning_values(const SweepOptions& options) {
  return fmt::format("{},{},{}", exact(options.alpha), exact(options.gamma),
                     exact(options.epsilon));
}

std::optional<std::vector<std::string>> run_sweep(const std::string& name,
                                                  const std::vector<Run>& runs,
                                                  const SweepOptions& options,
                                                  const std::string& settings) {
  const fs::path dir = options.out / "runs" / name;
  fs::create_directories(dir);
  // A finished run is skipped by its file name alone, so the settings its result came from
  // must be those of this sweep: a restart with another --alpha would otherwise mix results.
  const fs::path settings_file = dir / "settings.txt";
  const std::string settings_line = settings + "\n";
  if (fs::exists(settings_file)) {
    const std::string recorded = read_file(settings_file);
    if (recorded != settings_line) {
      // One line, as every usage error (docs/cli.md).
      std::string theirs = recorded;
      while (!theirs.empty() && (theirs.back() == '\n' || theirs.back() == '\r')) {
        theirs.pop_back();
      }
      std::replace(theirs.begin(), theirs.end(), '\n', ' ');
      throw std::invalid_argument(fmt::format(
          "{} holds runs made with other settings (theirs: {}; these: {}): use another --out, "
          "or remove {} to start over",
          dir.string(), theirs, settings, dir.string()));
    }
  } else {
    write_atomically(settings_file, settings_line);
  }
  const auto file_of = [&](const Run& run) { return dir / (run.id + ".csv"); };

  std::vector<const Run*> todo;
  std::size_t skipped = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (std::int32_t(i % std::size_t(options.shards)) != options.shard) {
      continue;
    }
    if (fs::exists(file_of(runs[i]))) {
      ++skipped;
    } else {
      todo.push_back(&runs[i]);
    }
  }

  {
    Progress progress(name, todo.size(), skipped, options.progress);
    std::atomic<std::size_t> next{0};
    std::atomic<bool> failed{false};
    std::exception_ptr first_error;
    std::mutex error_mutex;
    const auto work = [&] {
      for (;;) {
        const std::size_t k = next.fetch_add(1);
        if (k >= todo.size() || failed.load()) {
          return;
        }
        try {
          write_atomically(file_of(*todo[k]), todo[k]->run());
        } catch (...) {
          std::lock_guard lock(error_mutex);
          if (!first_error) {
            first_error = std::current_exception();
          }
          failed = true;
          return;
        }
        progress.finished_one();
      }
    };
    const std::size_t threads =
        std::min<std::size_t>(std::size_t(std::max(options.jobs, 1)), todo.size());
    std::vector<std::jthread> pool;
    for (std::size_t t = 1; t < threads; ++t) {
      pool.emplace_back(work);
    }
    work();
    pool.clear();  // joins
    if (first_error) {
      std::rethrow_exception(first_error);
    }
  }

  std::vector<std::string> contents;
  std::size_t missing = 0;
  for (const Run& run : runs) {
    const fs::path file = file_of(run);
    if (fs::exists(file)) {
      contents.push_back(read_file(file));
    } else {
      ++missing;
    }
  }
  if (missing > 0) {
    std::printf(
        "%s: %zu of %zu runs are still missing (other shards); the CSV is written by "
        "the command that finds them all\n",
        name.c_str(), missing, runs.size());
    return std::nullopt;
  }
  return contents;
}

Quartiles quartiles(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const auto at = [&](double p) {
    const double h = p * double(values.size() - 1);
    const auto low = std::size_t(std::floor(h));
    const std::size_t high = std::min(low + 1, values.size() - 1);
    return values[low] + (h - double(low)) * (values[high] - values[low]);
  };
  return {at(0.25), at(0.5), at(0.75)};
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text, bool skip_header) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream lines(text);
  std::string line;
  bool first = true;
  while (std::getline(lines, line)) {
    if (line.empty() || (first && skip_header)) {
      first = false;
      continue;
    }
    first = false;
    std::vector<std::string> fields;
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(line.substr(start, comma - start));
      if (comma == std::string::npos) {
        break;
      }
      start = comma + 1;
    }
    rows.push_back(std::move(fields));
  }
  return rows;
}

void write_curve_csvs(const std::string& name, const std::string& run_header,
                      const std::vector<std::string>& contents,
                      const std::vector<std::size_t>& key_columns, std::size_t value_column,
                      const std::string& key_header, const SweepOptions& options) {
  std::string all = run_header;
  std::vector<std::string> keys;
  std::vector<std::vector<double>> values;
  std::map<std::string, std::size_t> index;
  for (const std::string& text : contents) {
    all += text.substr(text.find('\n') + 1);
    for (const auto& row : parse_csv(text, true)) {
      std::string key;
      for (std::size_t c : key_columns) {
        key += (key.empty() ? "" : ",") + row.at(c);
      }
      auto [it, added] = index.try_emplace(key, keys.size());
      if (added) {
        keys.push_back(key);
        values.emplace_back();
      }
      values[it->second].push_back(std::stod(row.at(value_column)));
    }
  }
  std::string summary = key_header + ",mean,q1,median,q3," + learning_columns + "\n";
  const std::string learning = learning_values(options);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    double mean = 0;
    for (double v : values[k]) {
      mean += v;
    }
    mean /= double(values[k].size());
    const Quartiles q = quartiles(values[k]);
    summary += fmt::format("{},{},{},{},{},{}\n", keys[k], exact(mean), exact(q.q1),
                           exact(q.median), exact(q.q3), learning);
  }
  const fs::path runs_csv = options.out / (name + "_runs.csv");
  const fs::path summary_csv = options.out / (name + ".csv");
  write_atomically(runs_csv, all);
  write_atomically(summary_csv, summary);
  std::printf("%s\n%s\n", summary_csv.c_str(), runs_csv.c_str());
}

std::string exact(double value) {
  return fmt::format("{}", value);
}

}  // namespace rewardc::experiments
