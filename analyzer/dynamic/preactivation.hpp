// Pre-activation's plan (docs/merging.md): the merged states each of a decomposition's residual
// pairs would start with under a bound, or why it is skipped.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/residual_regions.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/observation_layout.hpp"

namespace rewardc::analyzer {

// One pair's plan: the merged module's states, or why it is skipped.
struct PlannedPair {
  ResidualPairRegion pair;
  std::uint64_t states = 0;  // the region's union states, counted
  bool fits = false;
  std::string skipped;                // why not, when it does not fit
  std::vector<MergedPairState> keys;  // when it fits: every state, sorted
};

// The pairs in order, each fitting in what `max_merged_states` leaves after the pairs before
// it, or skipped ("union of N states does not fit --max-merged-states M"); a region too large
// is counted, not enumerated.
std::vector<PlannedPair> preactivation_plan(const Model& model, const Decomposition& decomposition,
                                            std::uint64_t max_merged_states);

// The skip message for a region of `states` states where `room` of the bound `bound` is left.
std::string preactivation_skip_reason(std::uint64_t states, std::uint64_t room,
                                      std::uint64_t bound);

}  // namespace rewardc::analyzer
