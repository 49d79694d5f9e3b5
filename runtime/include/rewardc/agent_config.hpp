// The settings an agent is built with: arbiter, learner, exploration, seed. Shared by the
// modular and the monolithic agent so that experiments compare like with like.
#pragma once

#include <cstdint>

#include "rewardc/arbiter.hpp"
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

  void validate() const {
    learner.validate();
    exploration.validate();
  }
};

}  // namespace rewardc
