// The statistics the experiments report (docs/experiments.md): percentile bootstrap intervals
// over seeds (and over seeds and layouts at once), paired per-seed ratios, and Kaplan-Meier medians
// for times that may be censored.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace rewardc::experiments {

// A point estimate with a two-sided interval at `level` (0.95 unless stated).
struct Interval {
  double estimate = 0;
  double low = 0;
  double high = 0;
};

struct BootstrapOptions {
  std::int32_t resamples = 10'000;
  double level = 0.95;
  std::uint64_t seed = 1;  // the resampling is seeded: the same data give the same interval
};

// The mean of `values` with a percentile bootstrap interval (resampling the values with
// replacement). Throws std::invalid_argument for no values.
Interval bootstrap_mean(std::span<const double> values, const BootstrapOptions& options = {});

// The median of the per-seed ratios numerator[s] / denominator[s] (the pairing: both measured
// on seed s's layout), with a percentile bootstrap interval resampling the seeds. Throws
// std::invalid_argument for unequal lengths, no seeds or a denominator that is not positive.
Interval bootstrap_paired_ratio(std::span<const double> numerator,
                                std::span<const double> denominator,
                                const BootstrapOptions& options = {});

// The mean of a rows x columns table (row-major `values`: a reading per seed and layout, or a
// paired difference of two agents' readings, each cell the same seed on the same layout), with
// a percentile bootstrap interval that resamples the rows and the columns both, independently
// and with replacement: the interval then covers the draw of the layouts and the seeds'
// training alike, and the correlation of a seed's readings across layouts (one agent plays
// them all). Throws std::invalid_argument for an empty table or a size that is not
// rows * columns.
Interval bootstrap_mean_two_way(std::span<const double> values, std::size_t rows,
                                std::size_t columns, const BootstrapOptions& options = {});

// One run's time to an event: `time` the event's, or the last time observed when `censored`
// (the run stopped at a cap before the event).
struct SurvivalTime {
  double time = 0;
  bool censored = false;
};

// The Kaplan-Meier estimate of the median time to the event: the smallest event time at which
// the estimated survival S(t) is at most 1/2. Nothing when S stays above 1/2 over the data
// ("not reached": too many runs censored before half of them had the event). Throws
// std::invalid_argument for no runs.
std::optional<double> kaplan_meier_median(std::span<const SurvivalTime> runs);

// The survival curve itself, at each distinct event time: (t, S(t)).
struct SurvivalPoint {
  double time = 0;
  double survival = 1;
};
std::vector<SurvivalPoint> kaplan_meier(std::span<const SurvivalTime> runs);

}  // namespace rewardc::experiments
