#include "analyzer/decompose/residual_regions.hpp"

#include <algorithm>
#include <utility>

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

}  // namespace rewardc::analyzer
