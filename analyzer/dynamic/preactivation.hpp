// Pre-activation's plan (docs/merging.md): a decomposition's residual pairs as the runtime's
// regions, and the merged states each would start with under a bound, or why it is skipped.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/residual_region.hpp"

namespace rewardc::analyzer {

// One residual pair whose parts both became modules (of an applied split), with the data a
// ResidualRegion views.
struct ResidualPairRegion {
  std::int32_t split = 0;                   // in Decomposition::approximation.splits
  std::int32_t pair = 0;                    // in that split's pairs
  std::array<std::uint32_t, 2> modules{};   // module numbers, the lower first
  std::vector<std::int32_t> first_sensors;  // each module's sensors' slots, in slot order
  std::vector<std::int32_t> second_sensors;
  std::vector<std::int32_t> slots;
  std::vector<std::uint64_t> region;
  double max_abs = 0;

  // A view of this data; valid while it lives.
  ResidualRegion view() const {
    return {modules[0], modules[1], first_sensors, second_sensors, slots, region, max_abs};
  }
};

// Every applied split's residual pairs whose parts both became modules, in split order, then
// pair order: the order they are pre-activated in.
std::vector<ResidualPairRegion> residual_pair_regions(const Decomposition& decomposition);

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
