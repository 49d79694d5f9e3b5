// The settings an agent is built with: arbiter, learner, exploration, seed, and the modular
// agent's arbitration statistics. Shared by the modular and the monolithic agent so that
// experiments compare like with like.
#pragma once

#include <cstdint>
#include <stdexcept>

#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"

namespace rewardc {

struct AgentConfig {
  ArbiterKind arbiter = ArbiterKind::greatest_mass;
  LearnerConfig learner;
  ExplorationConfig exploration;
  std::uint64_t seed = 0;
  std::uint64_t stream = 0;  // Rng(seed, stream): one stream per run of a sweep
  float initial_q = 0.0f;
  ArbitrationStatsConfig arbitration;  // the modular agent's only

  void validate() const {
    learner.validate();
    exploration.validate();
    arbitration.validate();
    if (arbitration.enabled && !(learner.gamma < 1.0)) {
      throw std::invalid_argument(
          "the arbitration statistics need a gamma below 1: they judge a module's values "
          "against max |r| / (1 - gamma), which gamma 1 leaves unbounded");
    }
  }
};

}  // namespace rewardc
