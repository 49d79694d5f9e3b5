// The spec fingerprint stored in checkpoints: a hash of everything that gives an agent's
// tables their meaning, so that a checkpoint is never loaded into an agent of another spec.
#pragma once

#include <cstdint>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

// FNV-1a 64 over the observation layout (slot names and domains), the action names in order,
// and each module's name, sensors, state count, family shape and achievement slot. Rewards,
// constants that do not shape the layout, the arbiter and the task's name are left out: a
// table stays meaningful when they change, so continuing from it is the user's choice.
std::uint64_t fingerprint(const Model& model, const Decomposition& decomposition);

}  // namespace rewardc::analyzer
