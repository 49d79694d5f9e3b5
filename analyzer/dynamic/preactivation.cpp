#include "analyzer/dynamic/preactivation.hpp"

#include <algorithm>
#include <utility>

#include <fmt/format.h>

#include "analyzer/dynamic/dynamic_modules.hpp"

namespace rewardc::analyzer {

std::vector<ResidualPairRegion> residual_pair_regions(const Decomposition& decomposition) {
  std::vector<ResidualPairRegion> out;
  const auto& splits = decomposition.approximation.splits;
  auto sensors_of = [&](std::int32_t module) {
    std::vector<std::int32_t> slots;
    for (const SensorUse& use : decomposition.modules[static_cast<std::size_t>(module)].sensors) {
      slots.push_back(use.slot);
    }
    return slots;
  };
  for (std::size_t s = 0; s < splits.size(); ++s) {
    const ApproximateSplit& split = splits[s];
    if (!split.applied) {
      continue;
    }
    for (std::size_t p = 0; p < split.pairs.size(); ++p) {
      const ResidualPair& pair = split.pairs[p];
      std::array<std::int32_t, 2> modules{};
      bool both = true;
      for (std::size_t i = 0; i < 2; ++i) {
        const auto part = static_cast<std::size_t>(pair.parts[i]);
        modules[i] = part < split.parts.size() ? split.parts[part].module : -1;
        both = both && modules[i] >= 0 &&
               static_cast<std::size_t>(modules[i]) < decomposition.modules.size();
      }
      // Two parts that became one module need no merged module.
      if (!both || modules[0] == modules[1]) {
        continue;
      }
      std::sort(modules.begin(), modules.end());
      ResidualPairRegion r;
      r.split = static_cast<std::int32_t>(s);
      r.pair = static_cast<std::int32_t>(p);
      r.modules = {static_cast<std::uint32_t>(modules[0]), static_cast<std::uint32_t>(modules[1])};
      r.first_sensors = sensors_of(modules[0]);
      r.second_sensors = sensors_of(modules[1]);
      r.slots.assign(pair.slots.begin(), pair.slots.end());
      r.region = pair.region;
      r.max_abs = pair.max_abs;
      out.push_back(std::move(r));
    }
  }
  return out;
}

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
