// The sweep machinery every experiment shares: the (configuration, seed) list, its shards, one
// result file per finished run (written atomically, skipped on restart), threads, progress.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace rewardc::experiments {

// The options of every subcommand.
struct SweepOptions {
  std::int32_t seeds = 10;
  std::filesystem::path out = "experiments-out";
  std::int32_t jobs = 1;
  std::int32_t shard = 0;  // this process runs the runs whose index i has i % shards == shard
  std::int32_t shards = 1;
  bool progress = true;  // only ever shown on a terminal
  // The learning settings of every agent (docs/experiments.md).
  double alpha = 0.5;
  double gamma = 0.9;
  double epsilon = 0.1;

  // "alpha=0.5 gamma=0.9 epsilon=0.1": the learning settings as a sweep's settings record
  // starts them.
  std::string learning_settings() const;
};

// The learning settings as the last columns of a summary CSV: their header, and the values
// of every row.
inline constexpr const char* learning_columns = "alpha,gamma,epsilon";
std::string learning_values(const SweepOptions& options);

// Parses "K/N" (0 <= K < N) into options.shard and options.shards; throws
// std::invalid_argument with a message for anything else.
void parse_shard(const std::string& text, SweepOptions& options);

// One run of a sweep: `id` names its result file (unique in the sweep, a plain file name),
// `run` computes the file's whole content. It must be a pure function of the run's
// configuration and seed: that is what makes --jobs and --shard give the same results.
struct Run {
  std::string id;
  std::function<std::string()> run;
};

// Runs this shard's share of `runs` that has no result file yet in out/runs/<name>/, on
// options.jobs threads. `settings` (one line: every option that changes a run's result) is
// kept in out/runs/<name>/settings.txt; a sweep whose directory holds runs made with other
// settings is refused (std::invalid_argument) rather than mixed with them. Returns the contents of
// every run's result file in list order when all of them exist (this shard's and the others'),
// nothing otherwise (a message says how many are missing). Rethrows the first exception a run
// threw, after the other threads stopped.
std::optional<std::vector<std::string>> run_sweep(const std::string& name,
                                                  const std::vector<Run>& runs,
                                                  const SweepOptions& options,
                                                  const std::string& settings);

// Writes `text` to `path` through a temporary file beside it and a rename, so a reader (or a
// restart after a kill) sees the whole file or none.
void write_atomically(const std::filesystem::path& path, const std::string& text);

// The CSVs of an experiment that averages a value over seeds (Figure 3, fruit):
// OUT/<name>_runs.csv, every run's rows under `run_header`, and OUT/<name>.csv, one row per point
// (the values of a row's `key_columns`, in first-seen order) with the mean and quartiles of
// `value_column` over the seeds, then the learning settings. Prints both paths.
void write_curve_csvs(const std::string& name, const std::string& run_header,
                      const std::vector<std::string>& contents,
                      const std::vector<std::size_t>& key_columns, std::size_t value_column,
                      const std::string& key_header, const SweepOptions& options);

// Quartiles by linear interpolation between order statistics (R's type 7); `values` nonempty.
struct Quartiles {
  double q1 = 0;
  double median = 0;
  double q3 = 0;
};
Quartiles quartiles(std::vector<double> values);

// Splits CSV text into rows of fields (no quoting: our files never need it); skips the
// header line when `skip_header`.
std::vector<std::vector<std::string>> parse_csv(const std::string& text, bool skip_header);

// A double as the shortest text that reads back exactly, so files are byte-for-byte
// reproducible and lose nothing.
std::string exact(double value);

}  // namespace rewardc::experiments
