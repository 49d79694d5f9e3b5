// The arbitration statistic a modular agent can keep while it trains: how often and how much
// its arbiter's choices cost the modules, and how many penalties came unforeseen
// (arbitration_loss.hpp has the measures). Off unless asked for.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

namespace rewardc {

struct ArbitrationStatsConfig {
  bool enabled = false;
  // Fractions, each in [0, 1], of a module's value scale (relevance, the loss), of a module's
  // and of the spec's reward scale (surprise); see arbitration_loss.hpp.
  double relevance = 0.05;
  double loss_threshold = 0.1;
  double surprise_threshold = 0.1;
  // Agent steps (transitions observed, a checkpoint's included) before anything is counted:
  // early values are mostly their initial ones, and their conflicts say little.
  std::uint64_t warmup = 10000;

  void validate() const {
    for (const auto& [name, value] : {std::pair<const char*, double>{"relevance", relevance},
                                      {"loss threshold", loss_threshold},
                                      {"surprise threshold", surprise_threshold}}) {
      if (!(value >= 0.0 && value <= 1.0)) {
        throw std::invalid_argument(std::string("the arbitration statistics' ") + name +
                                    " must be in [0, 1], not " + std::to_string(value));
      }
    }
  }
};

// What the agent counted, over the steps after the warm-up. A step is measured when its action
// was the arbiter's own choice in the state (the best of its scores, whether or not an
// exploring draw picked it): an exploring action says nothing about the arbiter. The loss of a
// step is arbitration_loss's of that choice, over the modules voting in the state.
struct ArbitrationStats {
  std::uint64_t steps = 0;         // transitions after the warm-up
  std::uint64_t greedy_steps = 0;  // of which measured
  std::uint64_t losses_above = 0;  // measured steps whose relative loss > the threshold
  double relative_loss = 0;        // summed over the measured steps, in step order
  double value_loss = 0;           // the same, in the reward's units
  double worst_loss = 0;           // the same, of the one module losing most
  std::uint64_t penalties = 0;     // measured steps whose spec reward was a penalty
  std::uint64_t surprises = 0;     // of those, the ones the deciders did not foresee

  friend bool operator==(const ArbitrationStats&, const ArbitrationStats&) = default;
};

}  // namespace rewardc
