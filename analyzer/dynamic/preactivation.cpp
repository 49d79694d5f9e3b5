#include "analyzer/dynamic/preactivation.hpp"

#include <utility>

#include <fmt/format.h>

#include "analyzer/dynamic/dynamic_modules.hpp"
#include "rewardc/residual_region.hpp"

namespace rewardc::analyzer {

std::string preactivation_skip_reason(std::uint64_t states, std::uint64_t room,
                                      std::uint64_t bound) {
  const std::string count =
      states == residual_detail::saturated ? "over 2^64" : fmt::format("{}", states);
  if (room == bound) {
    return fmt::format("union of {} states does not fit --max-merged-states {}", count, bound);
  }
  return fmt::format("union of {} states does not fit --max-merged-states {} ({} left)", count,
                     bound, room);
}

std::vector<PlannedPair> preactivation_plan(const Model& model, const Decomposition& decomposition,
                                            std::uint64_t max_merged_states) {
  const ObservationLayout layout = observation_layout(model);
  std::vector<PlannedPair> plan;
  std::uint64_t room = max_merged_states;
  for (ResidualPairRegion& r : residual_pair_regions(decomposition)) {
    PlannedPair p;
    p.pair = std::move(r);
    p.states = residual_region_state_count(layout, p.pair.view());
    p.fits = p.states <= room;
    if (p.fits) {
      p.keys = residual_region_states(layout, p.pair.view());
      room -= p.states;
    } else {
      p.skipped = preactivation_skip_reason(p.states, room, max_merged_states);
    }
    plan.push_back(std::move(p));
  }
  return plan;
}

}  // namespace rewardc::analyzer
