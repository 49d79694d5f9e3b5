// Exploration: epsilon-greedy under a constant, linear or exponential schedule, or Boltzmann
// (softmax) over the arbiter's combined scores; ties broken uniformly at random.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>

#include "rewardc/arbiter.hpp"
#include "rewardc/rng.hpp"

namespace rewardc {

enum class ScheduleKind : std::uint8_t {
  constant,     // start
  linear,       // start to end over `steps` steps, then end
  exponential,  // max(end, start * decay^t)
};

// A parameter (epsilon, or a temperature) as a function of the agent's step count t.
struct Schedule {
  ScheduleKind kind = ScheduleKind::constant;
  double start = 0.1;
  double end = 0.1;
  std::uint64_t steps = 1;  // linear only
  double decay = 1.0;       // exponential only, per step

  static Schedule constant(double value) { return {ScheduleKind::constant, value, value, 1, 1.0}; }
  static Schedule linear(double start, double end, std::uint64_t steps) {
    return {ScheduleKind::linear, start, end, steps, 1.0};
  }
  static Schedule exponential(double start, double end, double decay) {
    return {ScheduleKind::exponential, start, end, 1, decay};
  }

  double at(std::uint64_t t) const {
    switch (kind) {
      case ScheduleKind::constant:
        return start;
      case ScheduleKind::linear:
        if (t >= steps) {
          return end;
        }
        return start + (end - start) * (double(t) / double(steps));
      case ScheduleKind::exponential:
        return std::max(end, start * std::pow(decay, double(t)));
    }
    return start;
  }
};

enum class ExplorationKind : std::uint8_t {
  epsilon_greedy,  // with probability epsilon a uniform action, else the arbiter's choice
  boltzmann,       // P(a) proportional to exp(score_a / temperature)
};

struct ExplorationConfig {
  ExplorationKind kind = ExplorationKind::epsilon_greedy;
  Schedule parameter = Schedule::constant(0.1);  // epsilon, or the temperature

  static ExplorationConfig epsilon_greedy(Schedule epsilon) {
    return {ExplorationKind::epsilon_greedy, epsilon};
  }
  static ExplorationConfig boltzmann(Schedule temperature) {
    return {ExplorationKind::boltzmann, temperature};
  }

  void validate() const {
    for (double v : {parameter.start, parameter.end}) {
      if (kind == ExplorationKind::epsilon_greedy && !(v >= 0.0 && v <= 1.0)) {
        throw std::invalid_argument("epsilon must be in [0, 1], not " + std::to_string(v));
      }
      if (kind == ExplorationKind::boltzmann && !(v > 0.0)) {
        throw std::invalid_argument("the Boltzmann temperature must be positive, not " +
                                    std::to_string(v));
      }
    }
    if (parameter.kind == ScheduleKind::linear && parameter.steps == 0) {
      throw std::invalid_argument("a linear schedule needs at least one step");
    }
    if (parameter.kind == ScheduleKind::exponential &&
        !(parameter.decay > 0.0 && parameter.decay <= 1.0)) {
      throw std::invalid_argument("an exponential schedule's decay must be in (0, 1], not " +
                                  std::to_string(parameter.decay));
    }
  }
};

// The exploring choice at step t from the arbiter's scores. `scores` is scratch: Boltzmann
// overwrites it with the unnormalized probabilities. Epsilon-greedy draws one uniform number
// every time, whatever epsilon is, so a schedule's value never shifts the stream. With a
// static extent (a constant action count) the loops have a constant length.
template <std::size_t Extent>
std::int32_t explore(const ExplorationConfig& config, std::span<double, Extent> scores,
                     std::uint64_t t, Rng& rng) {
  const double p = config.parameter.at(t);
  if (config.kind == ExplorationKind::epsilon_greedy) {
    if (rng.uniform() < p) {
      return std::int32_t(rng.below(scores.size()));
    }
    return argmax_random_tie(std::span<const double, Extent>(scores), rng);
  }
  // Subtracting the best score keeps exp() from overflowing; the best action weighs 1.
  const double best = *std::max_element(scores.begin(), scores.end());
  double total = 0;
  for (double& s : scores) {
    s = std::exp((s - best) / p);
    total += s;
  }
  double u = rng.uniform() * total;
  for (std::size_t a = 0; a < scores.size(); ++a) {
    if (u < scores[a]) {
      return std::int32_t(a);
    }
    u -= scores[a];
  }
  // Rounding can leave u just above the last weight: the last action with any weight.
  for (std::size_t a = scores.size(); a-- > 0;) {
    if (scores[a] > 0) {
      return std::int32_t(a);
    }
  }
  return 0;
}

inline std::int32_t explore(const ExplorationConfig& config, std::span<double> scores,
                            std::uint64_t t, Rng& rng) {
  return explore<std::dynamic_extent>(config, scores, t, rng);
}

}  // namespace rewardc
