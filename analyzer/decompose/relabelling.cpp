// Which modules may learn from every transition as if their static sensor had each of its
// other values (Hybrid Reward Architecture's heads, made sound), and why the others may not.
//
// A transition (o, a, o') is also one the environment could have produced from o with a
// static slot p changed to v (and o' with p = v) when nothing the module sees evolves with p:
// each other slot the module sees depends, by its clause or by the default rule, on slots
// other than p, so its next value is what it was; p itself is constant within the episode.
// The module's reward is then its reward at the relabelled o', which the agent computes.
#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

namespace {
// Each relabelled value is one more update per step; a wide domain would make a step slow.
constexpr std::int64_t max_relabel_values = 64;
}  // namespace

void Decomposer::find_relabelling() {
  auto sensor_of = [&](SlotId s) -> const Sensor& {
    return model_
        .sensors[static_cast<std::size_t>(model_.slots[static_cast<std::size_t>(s)].sensor)];
  };
  auto name = [&](SlotId s) { return model_.slots[static_cast<std::size_t>(s)].name; };
  for (Module& m : result_.modules) {
    std::vector<SlotId> fixed;
    for (const SensorUse& use : m.sensors) {
      if (sensor_of(use.slot).is_static) {
        fixed.push_back(use.slot);
      }
    }
    if (fixed.empty()) {
      continue;
    }
    if (fixed.size() > 1) {
      std::string names;
      for (SlotId s : fixed) {
        names += (names.empty() ? "" : ", ") + name(s);
      }
      m.relabel_refusal =
          fmt::format("it sees {} static sensors ({}); only a module with one is relabelled",
                      fixed.size(), names);
      continue;
    }
    const SlotId p = fixed[0];
    const std::int64_t values = model_.slots[static_cast<std::size_t>(p)].domain.size();
    if (values > max_relabel_values) {
      m.relabel_refusal = fmt::format("{} has {} values; at most {} are relabelled", name(p),
                                      values, max_relabel_values);
      continue;
    }
    for (const SensorUse& use : m.sensors) {
      if (use.slot == p) {
        continue;
      }
      const Slot& slot = model_.slots[static_cast<std::size_t>(use.slot)];
      const bool clause = sensor_of(use.slot).has_depends;
      // The default rule, relative to this module: every slot no other module rewards, which
      // is the slots no module rewards and this module's own reward slots.
      const bool depends =
          clause ? std::binary_search(slot.depends_on.begin(), slot.depends_on.end(), p)
                 : std::binary_search(unrewarded_.begin(), unrewarded_.end(), p) ||
                       std::find(m.reward_slots.begin(), m.reward_slots.end(), p) !=
                           m.reward_slots.end();
      if (depends) {
        m.relabel_refusal =
            clause ? fmt::format("{} depends on {}", slot.name, name(p))
                   : fmt::format("{} has no 'depends on' clause, so it is taken to depend on {}",
                                 slot.name, name(p));
        break;
      }
    }
    if (m.relabel_refusal.empty()) {
      m.relabel_slot = p;
    }
  }
  // A family's members are generated from one pattern: each relabels the static sensor in
  // the same place of its state, or none does.
  for (const Family& family : result_.families) {
    const Module& first = result_.modules[static_cast<std::size_t>(family.first_module)];
    auto position = [](const Module& m) -> std::ptrdiff_t {
      for (std::size_t k = 0; k < m.sensors.size(); ++k) {
        if (m.sensors[k].slot == m.relabel_slot) {
          return static_cast<std::ptrdiff_t>(k);
        }
      }
      return -1;
    };
    const std::ptrdiff_t k = position(first);
    bool uniform = true;
    for (std::int32_t i = 1; i < family.size; ++i) {
      if (position(result_.modules[static_cast<std::size_t>(family.first_module + i)]) != k) {
        uniform = false;
      }
    }
    if (uniform) {
      continue;
    }
    for (std::int32_t i = 0; i < family.size; ++i) {
      Module& m = result_.modules[static_cast<std::size_t>(family.first_module + i)];
      if (m.relabel_slot >= 0) {
        m.relabel_slot = -1;
        m.relabel_refusal = "the other members of its family cannot relabel theirs";
      }
    }
  }
}

}  // namespace rewardc::analyzer::decompose_internal
