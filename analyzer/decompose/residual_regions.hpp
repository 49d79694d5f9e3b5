// An approximate decomposition's residual pairs as the data of the runtime's ResidualRegion
// (docs/merging.md, "Pre-activation"): what `rewardc run --preactivate` and a generated header's
// preactivate() start an agent with.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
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

}  // namespace rewardc::analyzer
