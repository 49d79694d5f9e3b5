// Families let one piece of generated code serve every module that differs from its siblings
// only in a binder's value, so an indexed spec does not produce one module type per index.
#include <algorithm>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer {

namespace {

std::string affine_index(std::int32_t first, std::int32_t second, const std::string& binder,
                         std::int32_t low) {
  std::int64_t step = std::int64_t{second} - first;
  if (step == 0) {
    return std::to_string(first);
  }
  // index = first + step * (v - low) = step * v + offset
  std::int64_t offset = first - step * low;
  std::string text = step == 1    ? binder
                     : step == -1 ? "-" + binder
                                  : fmt::format("{}*{}", step, binder);
  if (offset > 0) {
    text += fmt::format("+{}", offset);
  } else if (offset < 0) {
    text += fmt::format("-{}", -offset);
  }
  return text;
}

}  // namespace

std::string family_slot_name(const Model& model, SlotId first, SlotId second,
                             const std::string& binder, std::int32_t low) {
  const Slot& a = model.slots[static_cast<std::size_t>(first)];
  const Slot& b = model.slots[static_cast<std::size_t>(second)];
  const Sensor& sensor = model.sensors[static_cast<std::size_t>(a.sensor)];
  std::string text = sensor.name;
  for (std::size_t d = 0; d < a.index.size(); ++d) {
    text += "[" + affine_index(a.index[d], b.index[d], binder, low) + "]";
  }
  return text;
}

}  // namespace rewardc::analyzer

namespace rewardc::analyzer::decompose_internal {

// Groups whose terms are the same expressions under the same bindings except for one
// binder's value are candidate members of one family; the candidates are confirmed once
// their modules are known (validate_families).
void Decomposer::find_family_candidates() {
  using Key = std::vector<std::int64_t>;
  std::map<Key, std::vector<std::pair<std::int32_t, std::int32_t>>> classes;
  std::vector<std::vector<std::pair<Key, std::int32_t>>> keys_of(groups_.size());
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Group& group = groups_[g];
    for (const Binding& candidate : term(group.terms[0]).bindings) {
      Key key{candidate.binder};
      bool consistent = true;
      for (std::int32_t t : group.terms) {
        const Term& tm = term(t);
        auto it = std::find_if(tm.bindings.begin(), tm.bindings.end(),
                               [&](const Binding& b) { return b.binder == candidate.binder; });
        if (it == tm.bindings.end() || it->value != candidate.value) {
          consistent = false;
          break;
        }
        key.push_back(tm.expr);
        key.push_back(static_cast<std::int64_t>(tm.scale.size()));
        for (const ScaleStep& s : tm.scale) {
          key.push_back(s.divide ? 1 : 0);
          // A factor that depends on a binder is its expression, which the code generator
          // writes with the member's value; any other factor is its value, bit for bit.
          key.push_back(s.expr != no_expr ? 1 : 0);
          std::int64_t bits = s.expr;
          if (s.expr == no_expr) {
            static_assert(sizeof(bits) == sizeof(s.value));
            std::memcpy(&bits, &s.value, sizeof(bits));
          }
          key.push_back(bits);
        }
        key.push_back(static_cast<std::int64_t>(tm.bindings.size()));
        for (const Binding& b : tm.bindings) {
          key.push_back(b.binder);
          key.push_back(b.binder == candidate.binder ? 0 : b.value);
        }
      }
      if (consistent) {
        classes[key].emplace_back(candidate.value, static_cast<std::int32_t>(g));
        keys_of[g].emplace_back(key, candidate.value);
      }
    }
  }
  // Each group joins the class where it has the most company (the outermost binder on a
  // tie); runs of consecutive binder values in a class are the candidates.
  std::map<Key, std::vector<std::pair<std::int32_t, std::int32_t>>> chosen;
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Key* best = nullptr;
    std::int32_t value = 0;
    std::size_t best_size = 1;
    for (const auto& [key, v] : keys_of[g]) {
      std::size_t size = classes[key].size();
      if (size > best_size) {
        best = &key;
        best_size = size;
        value = v;
      }
    }
    if (best != nullptr) {
      chosen[*best].emplace_back(value, static_cast<std::int32_t>(g));
    }
  }
  for (auto& [key, members] : chosen) {
    std::sort(members.begin(), members.end());
    std::size_t start = 0;
    for (std::size_t i = 1; i <= members.size(); ++i) {
      if (i == members.size() || members[i].first != members[i - 1].first + 1 ||
          members[i].second == members[i - 1].second) {
        if (i - start >= 2) {
          Candidate c;
          c.binder = static_cast<std::int32_t>(key[0]);
          c.low = members[start].first;
          for (std::size_t k = start; k < i; ++k) {
            Group& g = groups_[static_cast<std::size_t>(members[k].second)];
            g.family = static_cast<std::int32_t>(candidates_.size());
            g.member = static_cast<std::int32_t>(k - start);
            c.groups.push_back(members[k].second);
          }
          candidates_.push_back(std::move(c));
        }
        start = i;
      }
    }
  }
}

// A family needs every member to see the same sensors up to a constant slot stride, and
// each sensor's index to move with the binder the same way in every dimension, so that one
// piece of generated code serves all members.
void Decomposer::validate_families() {
  for (std::size_t f = 0; f < result_.families.size(); ++f) {
    Family& family = result_.families[f];
    const Module& first = result_.modules[static_cast<std::size_t>(family.first_module)];
    const Module& second = result_.modules[static_cast<std::size_t>(family.first_module + 1)];
    bool valid = first.sensors.size() == second.sensors.size() &&
                 first.reward_slots.size() == second.reward_slots.size();
    if (valid) {
      for (std::size_t k = 0; k < first.sensors.size(); ++k) {
        family.stride.push_back(std::int64_t{second.sensors[k].slot} - first.sensors[k].slot);
      }
    }
    for (std::int32_t m = 0; valid && m < family.size; ++m) {
      const Module& module = result_.modules[static_cast<std::size_t>(family.first_module + m)];
      if (module.sensors.size() != first.sensors.size() ||
          module.reward_slots.size() != first.reward_slots.size() ||
          module.pieces.size() != first.pieces.size() ||
          module.reads_action != first.reads_action) {
        valid = false;
        break;
      }
      for (std::size_t k = 0; valid && k < first.sensors.size(); ++k) {
        valid = module.sensors[k].why == first.sensors[k].why &&
                affine(first.sensors[k].slot, second.sensors[k].slot, module.sensors[k].slot, m);
      }
      for (std::size_t k = 0; valid && k < first.reward_slots.size(); ++k) {
        valid = affine(first.reward_slots[k], second.reward_slots[k], module.reward_slots[k], m);
      }
    }
    if (!valid) {
      for (std::int32_t m = 0; m < family.size; ++m) {
        result_.modules[static_cast<std::size_t>(family.first_module + m)].family = -1;
      }
      family.size = 0;
    }
  }
  // Drop the refused families and renumber the rest.
  std::vector<Family> kept;
  for (Family& family : result_.families) {
    if (family.size == 0) {
      continue;
    }
    auto id = static_cast<std::int32_t>(kept.size());
    for (std::int32_t m = 0; m < family.size; ++m) {
      result_.modules[static_cast<std::size_t>(family.first_module + m)].family = id;
    }
    kept.push_back(std::move(family));
  }
  result_.families = std::move(kept);
}

// Whether `slot` is what member m reads if members 0 and 1 read `first` and `second`, in
// the same sensor and with every dimension's index affine in m.
bool Decomposer::affine(SlotId first, SlotId second, SlotId slot, std::int32_t m) const {
  const Slot& a = model_.slots[static_cast<std::size_t>(first)];
  const Slot& b = model_.slots[static_cast<std::size_t>(second)];
  const Slot& s = model_.slots[static_cast<std::size_t>(slot)];
  if (a.sensor != s.sensor || b.sensor != s.sensor) {
    return false;
  }
  for (std::size_t d = 0; d < s.index.size(); ++d) {
    std::int64_t step = std::int64_t{b.index[d]} - a.index[d];
    if (s.index[d] != a.index[d] + step * m) {
      return false;
    }
  }
  return true;
}

}  // namespace rewardc::analyzer::decompose_internal
