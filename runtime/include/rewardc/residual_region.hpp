// Pre-activation (docs/merging.md): a residual pair's region as its merged module's states, and
// an agent started with them active; plain data, so dynamic and generated agents start alike.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rewardc/merging.hpp"
#include "rewardc/observation_layout.hpp"

namespace rewardc {

// One pair of modules whose approximation's residual is not zero somewhere.
struct ResidualRegion {
  std::uint32_t first = 0;  // module numbers k, first < second
  std::uint32_t second = 0;
  // Each module's sensors: observation slots in the order of its state's mixed-radix digits,
  // the first most significant (a module's state is its sensors' values less their lowest).
  std::span<const std::int32_t> first_sensors;
  std::span<const std::int32_t> second_sensors;
  // The residual's region: mixed-radix indices over `slots` (sorted, the last fastest, each
  // digit a value less its slot's lowest) of the assignments where the residual is not zero,
  // sorted.
  std::span<const std::int32_t> slots;
  std::span<const std::uint64_t> region;
  double max_abs = 0;  // the residual's largest |value| there: the merged module's discrepancy
};

namespace residual_detail {

inline constexpr std::uint64_t saturated = std::numeric_limits<std::uint64_t>::max();

inline std::uint64_t saturating_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > saturated / a) {
    return saturated;
  }
  return a * b;
}

// A region in the terms of the union of the two modules' sensors: the union's slots (sorted)
// and sizes, which of them the region constrains (the others are free), and the region's
// assignments of the constrained ones, each once. A slot of `slots` that neither module sees
// is dropped from the assignments: its value does not tell the merged module's states apart.
struct UnionShape {
  std::vector<std::int32_t> slots;
  std::vector<std::uint64_t> sizes;
  std::vector<std::size_t> bound;  // positions in `slots` of the constrained slots, in order
  std::vector<std::size_t> free;   // and of the others
  std::vector<std::vector<std::uint64_t>> assignments;  // digits of `bound`, sorted
};

inline std::uint64_t slot_size(const ObservationLayout& layout, std::int32_t slot) {
  if (slot < 0 || std::size_t(slot) >= layout.size()) {
    throw std::invalid_argument("a residual region names observation slot " + std::to_string(slot) +
                                "; the layout has " + std::to_string(layout.size()));
  }
  return std::uint64_t(layout[std::size_t(slot)].values);
}

inline UnionShape union_shape(const ObservationLayout& layout, const ResidualRegion& r) {
  UnionShape u;
  u.slots.assign(r.first_sensors.begin(), r.first_sensors.end());
  u.slots.insert(u.slots.end(), r.second_sensors.begin(), r.second_sensors.end());
  std::sort(u.slots.begin(), u.slots.end());
  u.slots.erase(std::unique(u.slots.begin(), u.slots.end()), u.slots.end());
  for (std::int32_t s : u.slots) {
    u.sizes.push_back(slot_size(layout, s));
  }
  if (!std::is_sorted(r.slots.begin(), r.slots.end()) ||
      std::adjacent_find(r.slots.begin(), r.slots.end()) != r.slots.end()) {
    throw std::invalid_argument("a residual region's slots are not sorted and distinct");
  }
  std::uint64_t domain = 1;
  std::vector<std::uint64_t> slot_sizes;
  std::vector<std::int64_t> position;  // per slot of r.slots: in u.slots, or -1
  for (std::int32_t s : r.slots) {
    slot_sizes.push_back(slot_size(layout, s));
    domain = saturating_product(domain, slot_sizes.back());
    const auto at = std::lower_bound(u.slots.begin(), u.slots.end(), s);
    position.push_back(at != u.slots.end() && *at == s ? at - u.slots.begin() : -1);
    if (position.back() >= 0) {
      u.bound.push_back(std::size_t(position.back()));
    }
  }
  for (std::size_t p = 0; p < u.slots.size(); ++p) {
    if (std::find(u.bound.begin(), u.bound.end(), p) == u.bound.end()) {
      u.free.push_back(p);
    }
  }
  if (!std::is_sorted(r.region.begin(), r.region.end()) ||
      std::adjacent_find(r.region.begin(), r.region.end()) != r.region.end()) {
    throw std::invalid_argument("a residual region's assignments are not sorted and distinct");
  }
  std::vector<std::uint64_t> digits(r.slots.size(), 0);
  for (std::uint64_t index : r.region) {
    if (domain != saturated && index >= domain) {
      throw std::invalid_argument("a residual region's assignment " + std::to_string(index) +
                                  " is past its slots' " + std::to_string(domain));
    }
    for (std::size_t d = r.slots.size(); d-- > 0;) {
      digits[d] = index % slot_sizes[d];
      index /= slot_sizes[d];
    }
    std::vector<std::uint64_t> kept;
    for (std::size_t d = 0; d < r.slots.size(); ++d) {
      if (position[d] >= 0) {
        kept.push_back(digits[d]);
      }
    }
    u.assignments.push_back(std::move(kept));
  }
  std::sort(u.assignments.begin(), u.assignments.end());
  u.assignments.erase(std::unique(u.assignments.begin(), u.assignments.end()), u.assignments.end());
  return u;
}

}  // namespace residual_detail

// How many states of the merged module the region covers: every consistent assignment of the
// union of the two modules' sensors (a sensor both see has one value) whose values of
// `slots` are in the region. Counted without enumerating; saturates at 2^64 - 1.
inline std::uint64_t residual_region_state_count(const ObservationLayout& layout,
                                                 const ResidualRegion& r) {
  const residual_detail::UnionShape u = residual_detail::union_shape(layout, r);
  std::uint64_t count = u.assignments.size();
  for (std::size_t p : u.free) {
    count = residual_detail::saturating_product(count, u.sizes[p]);
  }
  return count;
}

// Those states, each the pair of the two modules' states that the agent keys the merged
// module's row by (MergedPairState), sorted.
inline std::vector<MergedPairState> residual_region_states(const ObservationLayout& layout,
                                                           const ResidualRegion& r) {
  const residual_detail::UnionShape u = residual_detail::union_shape(layout, r);
  auto positions = [&](std::span<const std::int32_t> sensors) {
    std::vector<std::size_t> at;
    for (std::int32_t s : sensors) {
      at.push_back(
          std::size_t(std::lower_bound(u.slots.begin(), u.slots.end(), s) - u.slots.begin()));
    }
    return at;
  };
  const std::vector<std::size_t> first_at = positions(r.first_sensors);
  const std::vector<std::size_t> second_at = positions(r.second_sensors);
  auto state_of = [&](const std::vector<std::size_t>& at, const std::vector<std::uint64_t>& v) {
    std::uint64_t s = 0;
    for (std::size_t p : at) {
      s = s * u.sizes[p] + v[p];
    }
    return s;
  };
  std::vector<MergedPairState> states;
  std::vector<std::uint64_t> values(u.slots.size(), 0);
  for (const std::vector<std::uint64_t>& assignment : u.assignments) {
    for (std::size_t b = 0; b < u.bound.size(); ++b) {
      values[u.bound[b]] = assignment[b];
    }
    for (std::size_t p : u.free) {
      values[p] = 0;
    }
    // Every assignment of the free slots, the last fastest.
    while (true) {
      states.push_back({state_of(first_at, values), state_of(second_at, values)});
      std::size_t f = u.free.size();
      while (f > 0 && ++values[u.free[f - 1]] == u.sizes[u.free[f - 1]]) {
        values[u.free[f - 1]] = 0;
        --f;
      }
      if (f == 0) {
        break;
      }
    }
  }
  std::sort(states.begin(), states.end());
  return states;
}

// What pre-activating one region did.
struct PreactivationOutcome {
  std::uint64_t states = 0;  // the region's states (residual_region_state_count)
  bool applied = false;      // false: they did not fit in `room`
  std::uint64_t room = 0;    // merged states the bound still allowed when it was judged
  std::uint64_t added = 0;   // states newly marked (fewer than `states` where some were)
};

// Pre-activates each region in order (ModularAgent::preactivate), skipping one whose states
// do not fit in what the bound on merged states leaves after the agent's marks and the
// regions before it; the same agent and regions give the same merged modules and rows.
template <class Agent>
std::vector<PreactivationOutcome> preactivate_residuals(Agent& agent,
                                                        std::span<const ResidualRegion> regions) {
  auto marked = [&] {
    std::uint64_t total = 0;
    for (const MergedModule& m : agent.merged_modules()) {
      total += m.marks;
    }
    return total;
  };
  const std::uint64_t bound = agent.config().merge.max_merged_states;
  std::vector<PreactivationOutcome> outcomes;
  for (const ResidualRegion& r : regions) {
    PreactivationOutcome o;
    const std::uint64_t before = marked();
    o.room = bound - std::min(bound, before);
    o.states = residual_region_state_count(agent.layout(), r);
    if (o.states <= o.room) {
      const std::vector<MergedPairState> states = residual_region_states(agent.layout(), r);
      agent.preactivate(r.first, r.second, states, r.max_abs);
      o.applied = true;
      o.added = marked() - before;
    }
    outcomes.push_back(o);
  }
  return outcomes;
}

}  // namespace rewardc
