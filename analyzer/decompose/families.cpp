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

// `step_0 * binder_0 + ... + offset`, the binders with step 0 left out: `i`, `-i+3`, `r`, `2*c+1`.
std::string affine_index(std::int64_t offset, const std::vector<std::int64_t>& steps,
                         const std::vector<std::string>& binders) {
  std::string text;
  for (std::size_t a = 0; a < steps.size(); ++a) {
    if (steps[a] == 0) {
      continue;
    }
    std::string term = steps[a] == 1    ? binders[a]
                       : steps[a] == -1 ? "-" + binders[a]
                                        : fmt::format("{}*{}", steps[a], binders[a]);
    text += text.empty() || term[0] == '-' ? term : "+" + term;
  }
  if (text.empty()) {
    return std::to_string(offset);
  }
  if (offset > 0) {
    text += fmt::format("+{}", offset);
  } else if (offset < 0) {
    text += fmt::format("-{}", -offset);
  }
  return text;
}

}  // namespace

std::string family_slot_name(const Model& model, const Family& family,
                             const std::function<SlotId(std::int64_t)>& slot_of) {
  const Slot& a = model.slots[static_cast<std::size_t>(slot_of(0))];
  std::vector<const Slot*> next;
  std::vector<std::string> binders;
  for (std::size_t x = 0; x < family.axes.size(); ++x) {
    next.push_back(&model.slots[static_cast<std::size_t>(slot_of(family.weight(x)))]);
    binders.push_back(model.binders[static_cast<std::size_t>(family.axes[x].binder)].name);
  }
  std::string text = model.sensors[static_cast<std::size_t>(a.sensor)].name;
  for (std::size_t d = 0; d < a.index.size(); ++d) {
    // index = first + sum of step_x * (v_x - low_x) = sum of step_x * v_x + offset
    std::int64_t offset = a.index[d];
    std::vector<std::int64_t> steps;
    for (std::size_t x = 0; x < family.axes.size(); ++x) {
      steps.push_back(std::int64_t{next[x]->index[d]} - a.index[d]);
      offset -= steps.back() * family.axes[x].low;
    }
    text += "[" + affine_index(offset, steps, binders) + "]";
  }
  return text;
}

}  // namespace rewardc::analyzer

namespace rewardc::analyzer::decompose_internal {

namespace {

// Terms with more binders than this are offered one-binder families and the family of all
// their binders; up to it, every set of their binders (a 3-D sum has 7).
constexpr std::size_t subset_binders = 4;

// The sets of binder positions (into the first term's bindings) a group may vary along.
std::vector<std::vector<std::size_t>> binder_sets(std::size_t binders) {
  std::vector<std::vector<std::size_t>> sets;
  if (binders <= subset_binders) {
    for (std::uint32_t mask = 1; mask < (1U << binders); ++mask) {
      std::vector<std::size_t> set;
      for (std::size_t b = 0; b < binders; ++b) {
        if ((mask >> b & 1U) != 0) {
          set.push_back(b);
        }
      }
      sets.push_back(std::move(set));
    }
    return sets;
  }
  for (std::size_t b = 0; b < binders; ++b) {
    sets.push_back({b});
  }
  std::vector<std::size_t> all(binders);
  for (std::size_t b = 0; b < binders; ++b) {
    all[b] = b;
  }
  sets.push_back(std::move(all));
  return sets;
}

}  // namespace

// Groups whose terms are the same expressions under the same bindings except for the values of
// a set of binders are candidate members of one family; a family over several binders needs
// its members' values to fill a box (every combination once), else its groups fall back to
// families over fewer binders. The candidates are confirmed once their modules are known
// (validate_families).
void Decomposer::find_family_candidates() {
  using Key = std::vector<std::int64_t>;  // the binders varied, then the terms' shapes
  using Values = std::vector<std::int32_t>;
  std::map<Key, std::vector<std::pair<Values, std::int32_t>>> classes;
  std::vector<std::vector<std::pair<Key, Values>>> keys_of(groups_.size());
  for (std::size_t g = 0; g < groups_.size(); ++g) {
    const Group& group = groups_[g];
    // A group whose every term is multiplied by 0 (`-i * v[i]` at i = 0) makes no module: as a
    // member it would refuse the whole family (build_modules), so it is none.
    if (std::all_of(group.terms.begin(), group.terms.end(), [&](std::int32_t t) {
          const std::vector<ScaleStep>& scale = term(t).scale;
          return std::any_of(scale.begin(), scale.end(),
                             [](const ScaleStep& s) { return !s.divide && s.value == 0; });
        })) {
      continue;
    }
    const std::vector<Binding>& lead = term(group.terms[0]).bindings;
    for (const std::vector<std::size_t>& set : binder_sets(lead.size())) {
      Key key{static_cast<std::int64_t>(set.size())};
      Values values;
      for (std::size_t b : set) {
        key.push_back(lead[b].binder);
        values.push_back(lead[b].value);
      }
      auto varied = [&](std::int32_t binder) {
        return std::any_of(set.begin(), set.end(),
                           [&](std::size_t b) { return lead[b].binder == binder; });
      };
      bool consistent = true;
      for (std::int32_t t : group.terms) {
        const Term& tm = term(t);
        for (std::size_t k = 0; k < set.size() && consistent; ++k) {
          auto it = std::find_if(tm.bindings.begin(), tm.bindings.end(),
                                 [&](const Binding& b) { return b.binder == lead[set[k]].binder; });
          consistent = it != tm.bindings.end() && it->value == values[k];
        }
        if (!consistent) {
          break;
        }
        key.push_back(tm.expr);
        key.push_back(static_cast<std::int64_t>(tm.scale.size()));
        for (const ScaleStep& s : tm.scale) {
          key.push_back(s.divide ? 1 : 0);
          // A factor that depends on a binder is its expression, which the code generator
          // writes with the member's values; any other factor is its value, bit for bit.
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
          key.push_back(varied(b.binder) ? 0 : b.value);
        }
      }
      if (consistent) {
        classes[key].emplace_back(values, static_cast<std::int32_t>(g));
        keys_of[g].emplace_back(std::move(key), std::move(values));
      }
    }
  }
  // Each group joins the class where it has the most company (on a tie, the one over fewer
  // binders, then the outermost); a class over several binders whose members do not fill a box
  // is refused and its groups choose again.
  std::vector<std::uint8_t> refused_class;  // by rank in `classes`
  std::map<const Key*, std::size_t> rank;
  for (const auto& [key, members] : classes) {
    rank.emplace(&key, rank.size());
  }
  refused_class.assign(rank.size(), 0);
  std::map<Key, std::vector<std::pair<Values, std::int32_t>>> chosen;
  for (bool again = true; again;) {
    again = false;
    chosen.clear();
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const Key* best = nullptr;
      const Values* values = nullptr;
      std::size_t best_size = 1;
      for (const auto& [key, v] : keys_of[g]) {
        auto found = classes.find(key);
        if (refused_class[rank.at(&found->first)] != 0) {
          continue;
        }
        std::size_t size = found->second.size();
        if (size > best_size || (size == best_size && best != nullptr && key[0] < (*best)[0])) {
          best = &found->first;
          best_size = size;
          values = &v;
        }
      }
      if (best != nullptr) {
        chosen[*best].emplace_back(*values, static_cast<std::int32_t>(g));
      }
    }
    for (auto& [key, members] : chosen) {
      std::sort(members.begin(), members.end());
      if (key[0] < 2) {
        continue;
      }
      // A box: every combination of the axes' values once.
      std::size_t axes = static_cast<std::size_t>(key[0]);
      std::int64_t box = 1;
      for (std::size_t a = 0; a < axes; ++a) {
        auto [lo, hi] = std::minmax_element(
            members.begin(), members.end(),
            [&](const auto& x, const auto& y) { return x.first[a] < y.first[a]; });
        std::int64_t extent = std::int64_t{hi->first[a]} - lo->first[a] + 1;
        box = extent < 2 ? 0 : box * extent;  // an axis of one value is a smaller family
      }
      bool unique =
          std::adjacent_find(members.begin(), members.end(), [](const auto& x, const auto& y) {
            return x.first == y.first;
          }) == members.end();
      if (!unique || box != static_cast<std::int64_t>(members.size())) {
        refused_class[rank.at(&classes.find(key)->first)] = 1;
        again = true;
      }
    }
  }
  for (auto& [key, members] : chosen) {
    auto axes = static_cast<std::size_t>(key[0]);
    if (axes >= 2) {
      // Sorted by values, outermost first: member order, the last axis fastest.
      Candidate c;
      for (std::size_t a = 0; a < axes; ++a) {
        c.axes.push_back({static_cast<std::int32_t>(key[1 + a]), members.front().first[a],
                          members.back().first[a]});
      }
      for (std::size_t k = 0; k < members.size(); ++k) {
        Group& g = groups_[static_cast<std::size_t>(members[k].second)];
        g.family = static_cast<std::int32_t>(candidates_.size());
        g.member = static_cast<std::int32_t>(k);
        c.groups.push_back(members[k].second);
      }
      candidates_.push_back(std::move(c));
      continue;
    }
    // One binder: runs of consecutive values are the candidates.
    std::size_t start = 0;
    for (std::size_t i = 1; i <= members.size(); ++i) {
      if (i == members.size() || members[i].first[0] != members[i - 1].first[0] + 1 ||
          members[i].second == members[i - 1].second) {
        if (i - start >= 2) {
          Candidate c;
          c.axes.push_back({static_cast<std::int32_t>(key[1]), members[start].first[0],
                            members[i - 1].first[0]});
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

// A family needs every member to see the same sensors up to a constant slot stride per axis,
// and each sensor's index to move with the binders the same way in every dimension, so that
// one piece of generated code serves all members.
void Decomposer::validate_families() {
  for (std::size_t f = 0; f < result_.families.size(); ++f) {
    Family& family = result_.families[f];
    const Module& first = result_.modules[static_cast<std::size_t>(family.first_module)];
    // The member one step along each axis.
    std::vector<const Module*> next;
    for (std::size_t a = 0; a < family.axes.size(); ++a) {
      next.push_back(
          &result_.modules[static_cast<std::size_t>(family.first_module + family.weight(a))]);
    }
    bool valid = std::all_of(next.begin(), next.end(), [&](const Module* n) {
      return n->sensors.size() == first.sensors.size() &&
             n->reward_slots.size() == first.reward_slots.size();
    });
    if (valid) {
      for (std::size_t k = 0; k < first.sensors.size(); ++k) {
        std::vector<std::int64_t>& strides = family.stride.emplace_back();
        for (const Module* n : next) {
          strides.push_back(std::int64_t{n->sensors[k].slot} - first.sensors[k].slot);
        }
      }
    }
    std::vector<SlotId> seconds(family.axes.size());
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
        for (std::size_t a = 0; a < next.size(); ++a) {
          seconds[a] = next[a]->sensors[k].slot;
        }
        // A sensor may be one member's reward and the others' dependency (`lamp[i]` over
        // `sensor lamp[N] : bool depends on lamp`): its slot is the same for all, and each
        // member's reward slots are checked below. Otherwise the reason must be the same.
        const Why here = module.sensors[k].why;
        const Why there = first.sensors[k].why;
        valid = (here == there || here == Why::reward || there == Why::reward) &&
                affine(family, first.sensors[k].slot, seconds, module.sensors[k].slot, m);
      }
      for (std::size_t k = 0; valid && k < first.reward_slots.size(); ++k) {
        for (std::size_t a = 0; a < next.size(); ++a) {
          seconds[a] = next[a]->reward_slots[k];
        }
        valid = affine(family, first.reward_slots[k], seconds, module.reward_slots[k], m);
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

// Whether `slot` is what member m reads if member 0 reads `first` and the member one step
// along axis a reads seconds[a], in the same sensor and with every dimension's index affine
// in the binders.
bool Decomposer::affine(const Family& family, SlotId first, const std::vector<SlotId>& seconds,
                        SlotId slot, std::int32_t m) const {
  const Slot& a = model_.slots[static_cast<std::size_t>(first)];
  const Slot& s = model_.slots[static_cast<std::size_t>(slot)];
  if (a.sensor != s.sensor) {
    return false;
  }
  for (std::size_t x = 0; x < seconds.size(); ++x) {
    if (model_.slots[static_cast<std::size_t>(seconds[x])].sensor != s.sensor) {
      return false;
    }
  }
  for (std::size_t d = 0; d < s.index.size(); ++d) {
    std::int64_t expected = a.index[d];
    for (std::size_t x = 0; x < seconds.size(); ++x) {
      const Slot& b = model_.slots[static_cast<std::size_t>(seconds[x])];
      expected +=
          (std::int64_t{b.index[d]} - a.index[d]) * (family.value(m, x) - family.axes[x].low);
    }
    if (s.index[d] != expected) {
      return false;
    }
  }
  return true;
}

}  // namespace rewardc::analyzer::decompose_internal
