// Bootstrap intervals and Kaplan-Meier estimates; statistics.hpp says what each one means.
#include "statistics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <rewardc/rng.hpp>

namespace rewardc::experiments {

namespace {

// The q-quantile of sorted values by linear interpolation between order statistics (R's
// type 7, as the quartiles of sweep.hpp).
double quantile(const std::vector<double>& sorted, double q) {
  const double h = q * double(sorted.size() - 1);
  const auto lo = std::size_t(std::floor(h));
  const auto hi = std::min(lo + 1, sorted.size() - 1);
  return sorted[lo] + (h - double(lo)) * (sorted[hi] - sorted[lo]);
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return quantile(values, 0.5);
}

void check(const BootstrapOptions& options) {
  if (options.resamples < 1 || !(options.level > 0 && options.level < 1)) {
    throw std::invalid_argument("bootstrap: resamples must be positive and level in (0, 1)");
  }
}

// The percentile interval of `statistic` over resamples of the indices 0 .. n-1.
template <class Statistic>
Interval percentile_bootstrap(std::size_t n, double estimate, const BootstrapOptions& options,
                              Statistic statistic) {
  Rng rng(options.seed);
  std::vector<std::size_t> sample(n);
  std::vector<double> stats(std::size_t(options.resamples));
  for (double& s : stats) {
    for (std::size_t& k : sample) {
      k = std::size_t(rng.below(n));
    }
    s = statistic(sample);
  }
  std::sort(stats.begin(), stats.end());
  const double tail = (1 - options.level) / 2;
  return {estimate, quantile(stats, tail), quantile(stats, 1 - tail)};
}

}  // namespace

Interval bootstrap_mean(std::span<const double> values, const BootstrapOptions& options) {
  check(options);
  if (values.empty()) {
    throw std::invalid_argument("bootstrap_mean: no values");
  }
  const auto mean_of = [&](const std::vector<std::size_t>& sample) {
    double total = 0;
    for (std::size_t k : sample) {
      total += values[k];
    }
    return total / double(sample.size());
  };
  std::vector<std::size_t> all(values.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    all[k] = k;
  }
  return percentile_bootstrap(values.size(), mean_of(all), options, mean_of);
}

Interval bootstrap_paired_ratio(std::span<const double> numerator,
                                std::span<const double> denominator,
                                const BootstrapOptions& options) {
  check(options);
  if (numerator.size() != denominator.size() || numerator.empty()) {
    throw std::invalid_argument("bootstrap_paired_ratio: one value of each per seed, at least one");
  }
  std::vector<double> ratios(numerator.size());
  for (std::size_t s = 0; s < ratios.size(); ++s) {
    if (!(denominator[s] > 0)) {
      throw std::invalid_argument("bootstrap_paired_ratio: a denominator is not positive");
    }
    ratios[s] = numerator[s] / denominator[s];
  }
  std::vector<double> scratch;
  const auto median_of = [&](const std::vector<std::size_t>& sample) {
    scratch.clear();
    for (std::size_t k : sample) {
      scratch.push_back(ratios[k]);
    }
    return median(scratch);
  };
  return percentile_bootstrap(ratios.size(), median(ratios), options, median_of);
}

Interval bootstrap_mean_two_way(std::span<const double> values, std::size_t rows,
                                std::size_t columns, const BootstrapOptions& options) {
  check(options);
  if (rows == 0 || columns == 0 || values.size() != rows * columns) {
    throw std::invalid_argument(
        "bootstrap_mean_two_way: a nonempty table of rows * columns values");
  }
  double total = 0;
  for (double v : values) {
    total += v;
  }
  // A resample's mean is sum_i r_i sum_j c_j v_ij / (rows * columns), r and c how often each
  // row and column was drawn: the counts, not the draws, so each resample is one pass.
  Rng rng(options.seed);
  std::vector<double> row_count(rows);
  std::vector<double> column_count(columns);
  std::vector<double> stats(std::size_t(options.resamples));
  for (double& s : stats) {
    std::fill(row_count.begin(), row_count.end(), 0.0);
    std::fill(column_count.begin(), column_count.end(), 0.0);
    for (std::size_t k = 0; k < rows; ++k) {
      row_count[std::size_t(rng.below(rows))] += 1;
    }
    for (std::size_t k = 0; k < columns; ++k) {
      column_count[std::size_t(rng.below(columns))] += 1;
    }
    double sum = 0;
    for (std::size_t i = 0; i < rows; ++i) {
      if (row_count[i] == 0) {
        continue;
      }
      double row = 0;
      const double* v = values.data() + i * columns;
      for (std::size_t j = 0; j < columns; ++j) {
        row += column_count[j] * v[j];
      }
      sum += row_count[i] * row;
    }
    s = sum / double(rows * columns);
  }
  std::sort(stats.begin(), stats.end());
  const double tail = (1 - options.level) / 2;
  return {total / double(values.size()), quantile(stats, tail), quantile(stats, 1 - tail)};
}

std::vector<SurvivalPoint> kaplan_meier(std::span<const SurvivalTime> runs) {
  if (runs.empty()) {
    throw std::invalid_argument("kaplan_meier: no runs");
  }
  std::vector<SurvivalTime> sorted(runs.begin(), runs.end());
  // At a tie, events come before censorings: a run censored at t was still at risk at t.
  std::sort(sorted.begin(), sorted.end(), [](const SurvivalTime& a, const SurvivalTime& b) {
    return a.time != b.time ? a.time < b.time : (!a.censored && b.censored);
  });
  std::vector<SurvivalPoint> curve;
  double survival = 1;
  std::size_t at_risk = sorted.size();
  for (std::size_t k = 0; k < sorted.size();) {
    const double t = sorted[k].time;
    std::size_t events = 0;
    std::size_t leaving = 0;
    for (; k < sorted.size() && sorted[k].time == t; ++k, ++leaving) {
      events += sorted[k].censored ? 0 : 1;
    }
    if (events > 0) {
      survival *= 1 - double(events) / double(at_risk);
      curve.push_back({t, survival});
    }
    at_risk -= leaving;
  }
  return curve;
}

std::optional<double> kaplan_meier_median(std::span<const SurvivalTime> runs) {
  for (const SurvivalPoint& p : kaplan_meier(runs)) {
    if (p.survival <= 0.5) {
      return p.time;
    }
  }
  return std::nullopt;
}

}  // namespace rewardc::experiments
