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

// The reward's own fingerprint, which a checkpoint's training record keeps beside the one
// above: FNV-1a 64 over the reward's expression tree as resolved (each node's operation, type,
// constant, slot, sensor, binder with its range, and the values of the const arrays it reads)
// and the `terminates` condition's tree, which decides what a return sums. Names, spans, lets
// and formatting are left out (a let's use hashes as its expression written out); a rewritten
// expression that computes the same (`b + a` for `a + b`) still changes it. Never 0, which a
// record uses for "not recorded".
std::uint64_t reward_fingerprint(const Model& model);

}  // namespace rewardc::analyzer
