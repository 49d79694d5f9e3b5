#include "analyzer/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <numeric>
#include <unordered_map>

#include <fmt/format.h>

#include "analyzer/interval.hpp"
#include "analyzer/normalize.hpp"
#include "analyzer/separability.hpp"
#include "analyzer/term_evaluator.hpp"
#include "analyzer/union_find.hpp"
#include "analyzer/verification.hpp"

namespace rewardc::analyzer {

const char* arbiter_name(Arbiter arbiter) {
  switch (arbiter) {
    case Arbiter::nearest_neighbor:
      return "nearest_neighbor";
    case Arbiter::greatest_mass:
      return "greatest_mass";
    case Arbiter::min_worst_loss:
      return "min_worst_loss";
  }
  return "nearest_neighbor";
}

std::optional<Arbiter> parse_arbiter(std::string_view name) {
  for (Arbiter a : {Arbiter::nearest_neighbor, Arbiter::greatest_mass, Arbiter::min_worst_loss}) {
    if (name == arbiter_name(a)) {
      return a;
    }
  }
  return std::nullopt;
}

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

// Terms that share a slot, directly or through other terms: the syntactic grouping.
struct Group {
  std::vector<std::int32_t> terms;
  std::vector<SlotId> slots;  // sorted
  bool reads_action = false;
  std::int32_t family = -1;  // candidate family (index into Candidate list)
  std::int32_t member = 0;
};

struct Candidate {
  std::int32_t binder = 0;
  std::int32_t low = 0;
  std::vector<std::int32_t> groups;  // member m is groups[m], binder value low + m
};

class Decomposer {
 public:
  Decomposer(const Model& model, const DecomposeOptions& options, grammar::Diagnostics& diagnostics)
      : model_(model), options_(options), diagnostics_(diagnostics) {}

  std::optional<Decomposition> run() {
    result_.terms = normalize(model_);
    result_.analysis_seed = options_.seed;
    evaluator_.emplace(model_, result_.terms);
    for (const Slot& slot : model_.slots) {
      lowest_.push_back(slot.domain.low);
    }
    result_.uses_depends = std::any_of(model_.sensors.begin(), model_.sensors.end(),
                                       [](const Sensor& s) { return s.has_depends; });
    group_terms();
    find_family_candidates();
    build_modules();
    for (std::size_t m = 0; m < result_.modules.size(); ++m) {
      find_sensors(result_.modules[m], static_cast<std::int32_t>(m));
    }
    validate_families();
    if (!check_sizes()) {
      return std::nullopt;
    }
    for (Module& m : result_.modules) {
      find_range(m);
      find_achievement(m);
    }
    name_modules();
    warn();
    result_.monolithic_states = StateCount{};
    for (const Slot& slot : model_.slots) {
      result_.monolithic_states *= static_cast<std::uint64_t>(slot.domain.size());
    }
    recommend_arbiter();
    if (!verify_decomposition(model_, result_, diagnostics_)) {
      return std::nullopt;
    }
    return std::move(result_);
  }

 private:
  const Term& term(std::int32_t t) const { return result_.terms[static_cast<std::size_t>(t)]; }

  void group_terms() {
    UnionFind slots(model_.slots.size());
    for (const Term& t : result_.terms) {
      for (std::size_t k = 1; k < t.reads.size(); ++k) {
        slots.unite(static_cast<std::size_t>(t.reads[0]), static_cast<std::size_t>(t.reads[k]));
      }
    }
    std::vector<std::int32_t> group_of_root(model_.slots.size(), -1);
    std::map<ExprId, std::int32_t> constant_count;
    for (std::size_t i = 0; i < result_.terms.size(); ++i) {
      auto id = static_cast<std::int32_t>(i);
      const Term& t = result_.terms[i];
      if (t.reads.empty() && !t.reads_action) {
        result_.constant_terms.push_back(id);
        double value = evaluator_->term(id, lowest_, 0);
        result_.constant_offset += value;
        if (constant_count[t.expr]++ == 0) {
          warning(t.span, fmt::format("constant term dropped: its value {} depends on neither "
                                      "the state nor the action",
                                      value + 0.0));
        }
        continue;
      }
      if (t.reads.empty()) {
        action_terms_.push_back(id);
        continue;
      }
      std::size_t root = slots.find(static_cast<std::size_t>(t.reads[0]));
      if (group_of_root[root] < 0) {
        group_of_root[root] = static_cast<std::int32_t>(groups_.size());
        groups_.emplace_back();
      }
      Group& g = groups_[static_cast<std::size_t>(group_of_root[root])];
      g.terms.push_back(id);
      g.slots.insert(g.slots.end(), t.reads.begin(), t.reads.end());
      g.reads_action = g.reads_action || t.reads_action;
    }
    for (Group& g : groups_) {
      std::sort(g.slots.begin(), g.slots.end());
      g.slots.erase(std::unique(g.slots.begin(), g.slots.end()), g.slots.end());
    }
  }

  // Groups whose terms are the same expressions under the same bindings except for one
  // binder's value are candidate members of one family; the candidates are confirmed once
  // their modules are known (validate_families).
  void find_family_candidates() {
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
            std::int64_t bits = 0;
            static_assert(sizeof(bits) == sizeof(s.value));
            std::memcpy(&bits, &s.value, sizeof(bits));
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

  // Turns one group into its modules, one per independent component, plus the pieces that
  // belong to no component (constants and action-only parts).
  std::vector<Module> split_group(const Group& g) {
    GroupFunction f{g.terms, g.slots, g.reads_action};
    Separation s = separate(model_, *evaluator_, f, lowest_, options_.seed, budget_);
    std::vector<Module> modules;
    // A group over one slot has nothing to split; the enumeration still found its support.
    SplitMethod method = g.slots.size() == 1 ? SplitMethod::syntactic : s.method;
    for (const auto& component : s.components) {
      Module& m = modules.emplace_back();
      m.reward_slots = component;
      m.split = method;
      m.split_samples = s.samples;
      m.split_parts = static_cast<std::int32_t>(s.components.size());
    }
    for (std::int32_t t : g.terms) {
      const Term& tm = term(t);
      std::int32_t touches = 0;
      for (std::size_t k = 0; k < s.components.size(); ++k) {
        const auto& component = s.components[k];
        bool touched = std::any_of(tm.reads.begin(), tm.reads.end(), [&](SlotId r) {
          return std::binary_search(component.begin(), component.end(), r);
        });
        if (!touched) {
          continue;
        }
        ++touches;
        Piece p;
        p.term = t;
        for (SlotId r : tm.reads) {
          if (!std::binary_search(component.begin(), component.end(), r)) {
            p.pinned.push_back(r);
          }
        }
        modules[k].pieces.push_back(std::move(p));
        modules[k].terms.push_back(t);
        modules[k].reads_action = modules[k].reads_action || tm.reads_action;
      }
      if (touches != 1) {
        // f(x) = sum_k f(x_k, rest lowest) - (n-1) f(lowest) leaves (1 - touches) times the
        // term at the lowest point outside every module.
        Piece p;
        p.term = t;
        p.multiplier = 1.0 - touches;
        p.pinned = tm.reads;
        if (tm.reads_action) {
          action_pieces_.push_back(std::move(p));
        } else {
          double value = evaluator_->piece(p, lowest_, 0);
          result_.constant_offset += value;
          result_.constant_pieces.push_back(p);
          if (touches == 0) {
            // + 0.0: print -0 as 0
            std::string why =
                g.terms.size() == 1
                    ? fmt::format("it reads sensors but its value {} does not depend on them",
                                  value + 0.0)
                    : "it reads sensors, but added to the terms that share them it no longer "
                      "depends on them";
            warning(tm.span, "constant term dropped: " + why);
          }
        }
      }
    }
    return modules;
  }

  void build_modules() {
    // Order: by each group's first term; a family's members follow its first member.
    std::vector<std::vector<Module>> split(groups_.size());
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      split[g] = split_group(groups_[g]);
    }
    // A candidate whose members split differently is no family.
    for (Candidate& c : candidates_) {
      std::size_t parts = split[static_cast<std::size_t>(c.groups[0])].size();
      bool same = std::all_of(c.groups.begin(), c.groups.end(), [&](std::int32_t g) {
        return split[static_cast<std::size_t>(g)].size() == parts;
      });
      if (!same || parts == 0) {
        for (std::int32_t g : c.groups) {
          groups_[static_cast<std::size_t>(g)].family = -1;
        }
      }
    }
    for (std::size_t g = 0; g < groups_.size(); ++g) {
      const Group& group = groups_[g];
      if (group.family < 0) {
        for (Module& m : split[g]) {
          result_.modules.push_back(std::move(m));
        }
        continue;
      }
      if (group.member != 0) {
        continue;
      }
      const Candidate& c = candidates_[static_cast<std::size_t>(group.family)];
      std::size_t parts = split[g].size();
      for (std::size_t k = 0; k < parts; ++k) {
        Family f;
        f.binder = c.binder;
        f.low = c.low;
        f.high = c.low + static_cast<std::int32_t>(c.groups.size()) - 1;
        f.first_module = static_cast<std::int32_t>(result_.modules.size());
        f.size = static_cast<std::int32_t>(c.groups.size());
        auto family_id = static_cast<std::int32_t>(result_.families.size());
        for (std::size_t m = 0; m < c.groups.size(); ++m) {
          Module& module = split[static_cast<std::size_t>(c.groups[m])][k];
          module.family = family_id;
          module.member = static_cast<std::int32_t>(m);
          result_.modules.push_back(std::move(module));
        }
        result_.families.push_back(std::move(f));
      }
    }
    // Terms that read only the action, and the action-dependent remainders of split terms,
    // form one module of a single state.
    if (!action_terms_.empty() || !action_pieces_.empty()) {
      Module& m = result_.modules.emplace_back();
      m.name = "action";
      m.reads_action = true;
      for (std::int32_t t : action_terms_) {
        m.pieces.push_back(Piece{t, 1, {}});
        m.terms.push_back(t);
      }
      for (Piece& p : action_pieces_) {
        m.terms.push_back(p.term);
        m.pieces.push_back(std::move(p));
      }
    }
  }

  // The sensors a module sees: its reward's, plus the `depends on` closure or the paper's
  // shared context.
  void find_sensors(Module& m, std::int32_t id) {
    if (stamp_.empty()) {
      stamp_.assign(model_.slots.size(), -1);
      parent_.assign(model_.slots.size(), -1);
      std::vector<bool> read(model_.slots.size(), false);
      for (const Term& t : result_.terms) {
        for (SlotId s : t.reads) {
          read[static_cast<std::size_t>(s)] = true;
        }
      }
      for (std::size_t s = 0; s < read.size(); ++s) {
        if (!read[s]) {
          context_.push_back(static_cast<SlotId>(s));
        }
      }
    }
    std::vector<SlotId> seen;
    for (SlotId s : m.reward_slots) {
      stamp_[static_cast<std::size_t>(s)] = id;
      parent_[static_cast<std::size_t>(s)] = -1;
      seen.push_back(s);
    }
    if (result_.uses_depends) {
      for (std::size_t next = 0; next < seen.size(); ++next) {
        SlotId u = seen[next];
        const Slot& slot = model_.slots[static_cast<std::size_t>(u)];
        if (!model_.sensors[static_cast<std::size_t>(slot.sensor)].has_depends) {
          continue;  // depends on itself and the action only
        }
        for (SlotId v : slot.depends_on) {
          if (stamp_[static_cast<std::size_t>(v)] != id) {
            stamp_[static_cast<std::size_t>(v)] = id;
            parent_[static_cast<std::size_t>(v)] = u;
            seen.push_back(v);
          }
        }
      }
    } else {
      for (SlotId s : context_) {
        stamp_[static_cast<std::size_t>(s)] = id;
        parent_[static_cast<std::size_t>(s)] = -1;
        seen.push_back(s);
      }
    }
    std::sort(seen.begin(), seen.end());
    for (SlotId s : seen) {
      SensorUse use;
      use.slot = s;
      if (std::binary_search(m.reward_slots.begin(), m.reward_slots.end(), s)) {
        use.why = Why::reward;
      } else if (result_.uses_depends) {
        use.why = Why::depends;
        for (SlotId at = s; at >= 0; at = parent_[static_cast<std::size_t>(at)]) {
          use.chain.push_back(at);
        }
        std::reverse(use.chain.begin(), use.chain.end());
      } else {
        use.why = Why::context;
      }
      m.sensors.push_back(std::move(use));
    }
  }

  // A family needs every member to see the same sensors up to a constant slot stride, and
  // each sensor's index to move with the binder the same way in every dimension, so that one
  // piece of generated code serves all members.
  void validate_families() {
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
  bool affine(SlotId first, SlotId second, SlotId slot, std::int32_t m) const {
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

  bool check_sizes() {
    bool ok = true;
    for (std::size_t i = 0; i < result_.modules.size(); ++i) {
      Module& m = result_.modules[i];
      std::uint64_t states = 1;
      bool overflow = false;
      for (const SensorUse& use : m.sensors) {
        auto size = static_cast<std::uint64_t>(
            model_.slots[static_cast<std::size_t>(use.slot)].domain.size());
        overflow = overflow || __builtin_mul_overflow(states, size, &states);
      }
      m.states = overflow ? 0 : states;
      if (m.family >= 0 && m.member > 0) {
        continue;  // a family's members have its first member's size
      }
      if (!overflow && states <= options_.max_states) {
        continue;
      }
      ok = false;
      Span where = m.terms.empty() ? model_.task_span : term(m.terms[0]).span;
      std::string what =
          overflow ? "more than 2^64 states: its state index would not fit 64 bits"
                   : fmt::format("{} states, more than --max-states {} allows",
                                 with_separators(states), with_separators(options_.max_states));
      grammar::Diagnostic& d =
          diagnostics_.error(where, fmt::format("the module of this term has {}", what));
      d.notes.push_back({std::nullopt, "its state is " + describe_state(m)});
      d.notes.push_back(
          {std::nullopt, overflow ? "split the term, or give its sensors smaller domains"
                                  : "raise --max-states, or give these sensors smaller domains"});
    }
    return ok;
  }

  // `obst (9 elements, 3 values each)`, per sensor, the largest contribution first.
  std::string describe_state(const Module& m) const {
    std::map<std::int32_t, std::pair<std::int64_t, double>> per_sensor;
    for (const SensorUse& use : m.sensors) {
      const Slot& slot = model_.slots[static_cast<std::size_t>(use.slot)];
      auto& [count, log2] = per_sensor[slot.sensor];
      ++count;
      log2 += std::log2(static_cast<double>(slot.domain.size()));
    }
    std::vector<std::pair<double, std::string>> parts;
    for (const auto& [sensor, info] : per_sensor) {
      const Sensor& s = model_.sensors[static_cast<std::size_t>(sensor)];
      std::string text = info.first == 1 ? fmt::format("{} ({} values)", s.name, s.domain.size())
                                         : fmt::format("{} ({} elements, {} values each)", s.name,
                                                       info.first, s.domain.size());
      parts.emplace_back(info.second, std::move(text));
    }
    std::stable_sort(parts.begin(), parts.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::string text;
    for (const auto& [log2, part] : parts) {
      text += (text.empty() ? "" : ", ") + part;
    }
    return text;
  }

  void find_range(Module& m) {
    std::int64_t actions = m.reads_action ? static_cast<std::int64_t>(model_.actions.size()) : 1;
    std::int64_t points = actions;
    for (SlotId s : m.reward_slots) {
      points *= model_.slots[static_cast<std::size_t>(s)].domain.size();
      if (points > exact_points_limit) {
        break;
      }
    }
    std::int64_t cost = 1;
    for (const Piece& p : m.pieces) {
      cost =
          std::min(cost + expression_cost(model_, term(p.term).expr, costs_), exact_work_limit + 1);
    }
    // Enumerating costs every piece per point: bounded like the separability proofs.
    if (points <= exact_points_limit && cost <= exact_work_limit / points &&
        budget_.try_spend(cost * points)) {
      m.range_method = RangeMethod::enumeration;
      std::vector<std::int32_t>& obs = lowest_;
      bool first = true;
      for (std::int64_t p = 0; p < points; ++p) {
        std::int64_t rest = p / actions;
        for (std::size_t k = m.reward_slots.size(); k-- > 0;) {
          const Domain& d = model_.slots[static_cast<std::size_t>(m.reward_slots[k])].domain;
          obs[static_cast<std::size_t>(m.reward_slots[k])] =
              d.low + static_cast<std::int32_t>(rest % d.size());
          rest /= d.size();
        }
        double v = evaluator_->module(m, obs, static_cast<std::int32_t>(p % actions));
        m.reward_low = first ? v : std::min(m.reward_low, v);
        m.reward_high = first ? v : std::max(m.reward_high, v);
        first = false;
      }
      for (SlotId s : m.reward_slots) {
        obs[static_cast<std::size_t>(s)] = model_.slots[static_cast<std::size_t>(s)].domain.low;
      }
    } else {
      m.range_method = RangeMethod::interval;
      Interval total{0, 0};
      for (const Piece& p : m.pieces) {
        Interval i = term_interval(model_, term(p.term), p.pinned);
        double a = p.multiplier * i.low;
        double b = p.multiplier * i.high;
        total = {total.low + std::min(a, b), total.high + std::max(a, b)};
      }
      m.reward_low = total.low;
      m.reward_high = total.high;
    }
    m.sign = m.reward_low >= 0    ? SignClass::non_negative
             : m.reward_high <= 0 ? SignClass::non_positive
                                  : SignClass::mixed;
  }

  // c * [s], c > 0, over a latched bool s: zero while s is false, c once it is true, whatever
  // the action.
  void find_achievement(Module& m) {
    if (m.reward_slots.size() != 1) {
      return;
    }
    SlotId s = m.reward_slots[0];
    const Slot& slot = model_.slots[static_cast<std::size_t>(s)];
    const Sensor& sensor = model_.sensors[static_cast<std::size_t>(slot.sensor)];
    if (!sensor.latched || slot.domain.kind != DomainKind::boolean) {
      return;
    }
    std::int32_t actions = m.reads_action ? static_cast<std::int32_t>(model_.actions.size()) : 1;
    std::optional<double> c;
    auto i = static_cast<std::size_t>(s);
    for (std::int32_t a = 0; a < actions; ++a) {
      lowest_[i] = 0;
      double off = evaluator_->module(m, lowest_, a);
      lowest_[i] = 1;
      double on = evaluator_->module(m, lowest_, a);
      lowest_[i] = 0;
      if (off != 0 || !(on > 0) || (c && *c != on)) {
        return;
      }
      c = on;
    }
    m.achievement = true;
    m.achievement_slot = s;
  }

  std::string slot_list_name(const std::vector<SlotId>& slots,
                             const std::function<std::string(std::size_t)>& element) const {
    // Whole sensors by their name, other elements one by one, at most three items.
    std::vector<std::string> items;
    for (std::size_t k = 0; k < slots.size();) {
      const Slot& slot = model_.slots[static_cast<std::size_t>(slots[k])];
      const Sensor& sensor = model_.sensors[static_cast<std::size_t>(slot.sensor)];
      std::size_t n = static_cast<std::size_t>(sensor.slot_count);
      if (sensor.slot_count > 1 && slots[k] == sensor.first_slot && k + n <= slots.size() &&
          slots[k + n - 1] == sensor.first_slot + sensor.slot_count - 1) {
        items.push_back(sensor.name);
        k += n;
      } else {
        items.push_back(element(k));
        ++k;
      }
    }
    std::string text;
    for (std::size_t k = 0; k < items.size() && k < 3; ++k) {
      text += (k > 0 ? ", " : "") + items[k];
    }
    if (items.size() > 3) {
      text += fmt::format(" and {} more", items.size() - 3);
    }
    return text;
  }

  void name_modules() {
    std::vector<std::string> family_names(result_.families.size());
    for (std::size_t f = 0; f < result_.families.size(); ++f) {
      Family& family = result_.families[f];
      const Module& first = result_.modules[static_cast<std::size_t>(family.first_module)];
      const Module& second = result_.modules[static_cast<std::size_t>(family.first_module + 1)];
      const Binder& binder = model_.binders[static_cast<std::size_t>(family.binder)];
      family.name = base_name(first, [&](std::size_t k) {
        return family_slot_name(model_, first.reward_slots[k], second.reward_slots[k], binder.name,
                                family.low);
      });
    }
    std::map<std::string, int> used;
    for (Module& m : result_.modules) {
      if (m.name.empty()) {
        m.name = base_name(m, [&](std::size_t k) {
          return model_.slots[static_cast<std::size_t>(m.reward_slots[k])].name;
        });
      }
    }
    // Two modules never share a name: later ones get a number.
    for (Module& m : result_.modules) {
      int n = ++used[m.name];
      if (n > 1 && m.family < 0) {
        m.name += fmt::format(" ({})", n);
      }
    }
    for (Family& f : result_.families) {
      int n = ++used[f.name];
      if (n > 1) {
        f.name += fmt::format(" ({})", n);
      }
    }
  }

  std::string base_name(const Module& m,
                        const std::function<std::string(std::size_t)>& element) const {
    if (!m.terms.empty() && std::all_of(m.terms.begin(), m.terms.end(), [&](std::int32_t t) {
          return term(t).let >= 0 && term(t).let == term(m.terms[0]).let;
        })) {
      return model_.lets[static_cast<std::size_t>(term(m.terms[0]).let)].name;
    }
    if (m.reward_slots.empty()) {
      return "action";
    }
    return slot_list_name(m.reward_slots, element);
  }

  void warn() {
    std::vector<bool> seen(model_.sensors.size(), false);
    std::vector<bool> read(model_.sensors.size(), false);
    for (const Module& m : result_.modules) {
      for (const SensorUse& use : m.sensors) {
        seen[static_cast<std::size_t>(model_.slots[static_cast<std::size_t>(use.slot)].sensor)] =
            true;
      }
    }
    for (const Term& t : result_.terms) {
      for (SlotId s : t.reads) {
        read[static_cast<std::size_t>(model_.slots[static_cast<std::size_t>(s)].sensor)] = true;
      }
    }
    for (std::size_t s = 0; s < model_.sensors.size(); ++s) {
      const Sensor& sensor = model_.sensors[s];
      if (!seen[s] && !read[s]) {
        warning(sensor.span,
                fmt::format("sensor '{}' is unused: no reward term reads it and no module "
                            "depends on it",
                            sensor.name));
      }
      if (sensor.latched && !read[s]) {
        warning(sensor.span, fmt::format("latched sensor '{}' is read by no reward term, so it "
                                         "marks no achievement",
                                         sensor.name));
      }
    }
    for (const Module& m : result_.modules) {
      if (m.family >= 0 && m.member > 0) {
        continue;
      }
      if (!model_.slots.empty() && m.sensors.size() == model_.slots.size()) {
        std::string name =
            m.family >= 0 ? result_.families[static_cast<std::size_t>(m.family)].name : m.name;
        Span where = m.terms.empty() ? model_.task_span : term(m.terms[0]).span;
        warning(where, fmt::format("module '{}' sees every sensor: its table is as large as a "
                                   "monolithic one, so decomposing gains nothing for it",
                                   name));
      }
    }
  }

  void recommend_arbiter() {
    const Module* negative = nullptr;
    for (const Module& m : result_.modules) {
      if (m.reward_low < 0 && (negative == nullptr || m.reward_low < negative->reward_low)) {
        negative = &m;
      }
    }
    if (negative == nullptr) {
      result_.recommended = Arbiter::nearest_neighbor;
      result_.arbiter_reason =
          "every module's reward is non-negative, so the module with the most to gain should "
          "decide: nearest neighbor takes the maximum of the modules' values (the paper's "
          "section 5.4)";
    } else {
      std::string name = negative->family >= 0
                             ? result_.families[static_cast<std::size_t>(negative->family)].name
                             : negative->name;
      result_.recommended = Arbiter::greatest_mass;
      result_.arbiter_reason = fmt::format(
          "module '{}' has negative rewards (down to {}): under a maximum over modules its "
          "penalties never win, so greatest mass, which sums the modules' values, is "
          "recommended (the paper's section 5.4)",
          name, negative->reward_low);
    }
    result_.arbiter = options_.arbiter.value_or(result_.recommended);
    result_.arbiter_overridden = options_.arbiter.has_value();
  }

  void warning(Span span, std::string message) {
    diagnostics_.warning(span, message);
    result_.warnings.push_back({span, std::move(message)});
  }

  const Model& model_;
  const DecomposeOptions& options_;
  grammar::Diagnostics& diagnostics_;
  Decomposition result_;
  std::optional<TermEvaluator> evaluator_;
  std::vector<std::int32_t> lowest_;  // every slot at its lowest value; scratch, restored
  std::vector<Group> groups_;
  std::vector<Candidate> candidates_;
  std::vector<std::int32_t> action_terms_;
  std::vector<Piece> action_pieces_;
  std::unordered_map<ExprId, std::int64_t> costs_;
  // Shared by every group's separability tests and every module's value range.
  WorkBudget budget_;
  std::vector<std::int32_t> stamp_;
  std::vector<SlotId> parent_;
  std::vector<SlotId> context_;
};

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

std::optional<Decomposition> decompose(const Model& model, const DecomposeOptions& options,
                                       grammar::Diagnostics& diagnostics) {
  return Decomposer(model, options, diagnostics).run();
}

}  // namespace rewardc::analyzer
