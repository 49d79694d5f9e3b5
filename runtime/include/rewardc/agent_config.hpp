// The settings an agent is built with: arbiter, learner, exploration, seed, and the modular
// agent's arbitration statistics and merging. Shared by the modular and the monolithic agent so
// that experiments compare like with like.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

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
  // The modular agent's only: learn also from each transition relabelled, with each module's
  // static relabel slot set to every other value of its domain (ModularAgent's class comment).
  bool relabel = false;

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
    if (relabel && learner.kind != LearnerKind::q_learning && learner.kind != LearnerKind::mean) {
      throw std::invalid_argument(
          "relabelling needs the q or the mean learner, not " +
          std::string(learner_name(learner.kind)) +
          ": its target bootstraps on the agent's choice in the real next state, which is not "
          "the relabelled transition's");
    }
    if (relabel && merge.enabled) {
      throw std::invalid_argument(
          "relabelling with merging on: merged modules are not relabelled (turn one of them "
          "off)");
    }
    if (arbitration.enabled && !(learner.gamma < 1.0)) {
      throw std::invalid_argument(
          "the arbitration statistics need a gamma below 1: they judge a module's values "
          "against max |r| / (1 - gamma), which gamma 1 leaves unbounded");
    }
  }
};

}  // namespace rewardc
