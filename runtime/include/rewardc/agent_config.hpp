// The settings an agent is built with: arbiter, learner, exploration, seed, and the modular
// agent's arbitration statistics and merging. Shared by the modular and the monolithic agent so
// that experiments compare like with like.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"

namespace rewardc {

struct AgentConfig {
  ArbiterKind arbiter = ArbiterKind::greatest_mass;
  LearnerConfig learner;
  ExplorationConfig exploration;
  std::uint64_t seed = 0;
  std::uint64_t stream = 0;  // Rng(seed, stream): one stream per run of a sweep
  float initial_q = 0.0f;
  ArbitrationStatsConfig arbitration;  // the modular agent's only
  MergeConfig merge;                   // the same; merging judges by the statistics' thresholds

  void validate() const {
    learner.validate();
    exploration.validate();
    arbitration.validate();
    merge.validate();
    if (merge.enabled && !arbitration.enabled) {
      throw std::invalid_argument(
          "merging needs the arbitration statistics: their judgements and thresholds decide "
          "which states to merge (set arbitration.enabled too)");
    }
    if (arbitration.enabled && !(learner.gamma < 1.0)) {
      throw std::invalid_argument(
          "the arbitration statistics need a gamma below 1: they judge a module's values "
          "against max |r| / (1 - gamma), which gamma 1 leaves unbounded");
    }
  }
};

}  // namespace rewardc
