// The phase's entry and its backbone: terms that share slots are grouped and each group is
// split into its independent parts, so that every later step works on one module at a time.
#include "analyzer/decompose/decompose.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>
#include <utility>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"
#include "analyzer/decompose/interval.hpp"
#include "analyzer/decompose/normalize.hpp"
#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/union_find.hpp"
#include "analyzer/decompose/verification.hpp"

namespace rewardc::analyzer::decompose_internal {

std::optional<Decomposition> Decomposer::run() {
  result_.terms = normalize(model_);
  result_.analysis_seed = options_.seed;
  for (const Slot& slot : model_.slots) {
    lowest_.push_back(slot.domain.low);
  }
  result_.pin_values = lowest_;
  evaluator_.emplace(model_, result_.terms, result_.pin_values);
  group_terms();
  find_family_candidates();
  build_modules();
  if (splits_ != nullptr) {
    apply_splits();
  }
  for (std::size_t m = 0; m < result_.modules.size(); ++m) {
    find_sensors(result_.modules[m], static_cast<std::int32_t>(m));
  }
  validate_families();
  if (!check_sizes()) {
    warn_constants();  // as if no module paid them: there are no modules to pay them
    return std::nullopt;
  }
  if (splits_ != nullptr) {
    count_split_states();
  }
  for (Module& m : result_.modules) {
    find_range(m);
    find_achievement(m);
  }
  unify_family_achievements();
  find_relabelling();
  name_modules();
  choose_constant_payer();
  warn_constants();
  warn();
  if (result_.modules.empty()) {
    // analyze, compile and run agree: a report of zero modules would name an arbiter for
    // nothing, and there is no agent to generate or train.
    diagnostics_.error(model_.task_span,
                       "the reward is constant: no module has anything to learn, so there is no "
                       "agent to generate or train");
    return std::nullopt;
  }
  result_.monolithic_states = StateCount{};
  for (const Slot& slot : model_.slots) {
    result_.monolithic_states *= static_cast<std::uint64_t>(slot.domain.size());
  }
  recommend_arbiter();
  find_merge_candidates();
  if (splits_ != nullptr) {
    add_residual_candidates();
    // The modules sum to the fit, not to the spec's reward: the residual is what the fit
    // checked, and each fitted module must compute its table exactly.
    check_fitted_modules();
    return std::move(result_);
  }
  if (!verify_decomposition(model_, result_, diagnostics_)) {
    return std::nullopt;
  }
  return std::move(result_);
}

void Decomposer::group_terms() {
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
        warn_constant(t.span, fmt::format("its value {} depends on neither the state nor the "
                                          "action",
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

// Turns one group into its modules, one per independent component, plus the pieces that
// belong to no component (constants and action-only parts).
std::vector<Module> Decomposer::split_group(const Group& g) {
  const bool transition = std::any_of(g.terms.begin(), g.terms.end(), [&](std::int32_t t) {
    return !term(t).previous_reads.empty();
  });
  Separation s;
  if (transition) {
    // The tests below evaluate the terms on one observation, which for prev(x) would be the
    // diagonal prev(x) = x alone (on which `x - prev(x)` is 0): such a group stays whole, with
    // every slot it reads.
    s.components = {g.slots};
  } else {
    GroupFunction f{g.terms, g.slots, g.reads_action};
    s = separate(model_, *evaluator_, f, lowest_, options_.seed, budget_);
  }
  std::vector<Module> modules;
  // A group over one slot has nothing to split; the enumeration still found its support.
  SplitMethod method = g.slots.size() == 1 ? SplitMethod::syntactic
                       : transition        ? SplitMethod::transition
                                           : s.method;
  if (!transition && !choose_pins(g, s.components)) {
    // At every pin value tried some piece could not be shown finite (pieces are real states,
    // so only an interval enclosure that cannot follow a guard gets here): the
    // group stays one module, whose reward is its terms' sum as written.
    s.components = {g.slots};
    method = SplitMethod::not_finite;
    warning(term(g.terms.front()).span,
            "these terms stay one module: a split evaluates each part with the other parts' "
            "sensors pinned, and at every pin value tried some part could not be shown finite "
            "on every state (a divisor may be zero there)");
  }
  for (const auto& component : s.components) {
    Module& m = modules.emplace_back();
    m.reward_slots = component;
    m.split = method;
    m.split_samples = s.samples;
    m.split_parts = static_cast<std::int32_t>(s.components.size());
    m.split_rounding_bound = s.rounding_bound;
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
      std::vector<SlotId>& previous = modules[k].previous_slots;
      previous.insert(previous.end(), tm.previous_reads.begin(), tm.previous_reads.end());
      std::sort(previous.begin(), previous.end());
      previous.erase(std::unique(previous.begin(), previous.end()), previous.end());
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
          warn_constant(tm.span, std::move(why));
        }
      }
    }
  }
  return modules;
}

bool Decomposer::divides(ExprId id) {
  auto [it, inserted] = divides_.emplace(id, false);
  if (!inserted) {
    return it->second;
  }
  const Node& n = model_.node(id);
  bool result = n.op == Op::divide;
  for (std::size_t k = 0; k < n.operands.size() && !result; ++k) {
    result = divides(n.operands[k]);
  }
  divides_[id] = result;
  return result;
}

bool Decomposer::piece_finite(std::int32_t t, const std::vector<SlotId>& pinned) {
  const Term& tm = term(t);
  std::vector<SlotId> free;
  std::set_difference(tm.reads.begin(), tm.reads.end(), pinned.begin(), pinned.end(),
                      std::back_inserter(free));
  std::int64_t actions = tm.reads_action ? static_cast<std::int64_t>(model_.actions.size()) : 1;
  std::int64_t points = actions;
  for (SlotId s : free) {
    points *= model_.slots[static_cast<std::size_t>(s)].domain.size();
    if (points > pin_check_points) {
      break;
    }
  }
  std::int64_t cost = expression_cost(model_, tm.expr, costs_);
  if (points <= pin_check_points && cost <= exact_work_limit / points &&
      budget_.try_spend(cost * points)) {
    Piece p{t, 1, pinned};
    bool finite = true;
    for (std::int64_t k = 0; k < points && finite; ++k) {
      std::int64_t rest = k / actions;
      for (std::size_t i = free.size(); i-- > 0;) {
        const Domain& d = model_.slots[static_cast<std::size_t>(free[i])].domain;
        lowest_[static_cast<std::size_t>(free[i])] =
            d.low + static_cast<std::int32_t>(rest % d.size());
        rest /= d.size();
      }
      finite = std::isfinite(evaluator_->piece(p, lowest_, static_cast<std::int32_t>(k % actions)));
    }
    for (SlotId s : free) {
      lowest_[static_cast<std::size_t>(s)] = model_.slots[static_cast<std::size_t>(s)].domain.low;
    }
    return finite;
  }
  // Too many points: a finite strict enclosure proves it (a guarded division encloses as
  // infinite, so this may refuse a piece that is finite).
  return term_interval(model_, tm, pinned, result_.pin_values, true).is_finite();
}

bool Decomposer::choose_pins(const Group& g, const std::vector<std::vector<SlotId>>& components) {
  // The pieces that pin a slot, each as (term, pinned slots). Only a division can make a term
  // infinite or NaN from finite operands, and a term without one needs no check.
  std::vector<std::pair<std::int32_t, std::vector<SlotId>>> pinned;
  for (std::int32_t t : g.terms) {
    const Term& tm = term(t);
    if (!divides(tm.expr)) {
      continue;
    }
    std::int32_t touches = 0;
    for (const auto& component : components) {
      std::vector<SlotId> outside;
      std::set_difference(tm.reads.begin(), tm.reads.end(), component.begin(), component.end(),
                          std::back_inserter(outside));
      if (outside.size() == tm.reads.size()) {
        continue;
      }
      ++touches;
      if (!outside.empty()) {
        pinned.emplace_back(t, std::move(outside));
      }
    }
    if (touches != 1) {
      pinned.emplace_back(t, tm.reads);  // the remainder: every slot pinned
    }
  }
  if (pinned.empty()) {
    return true;
  }
  // Candidate base points, the same rule for every slot of the group: the lowest value (the
  // default), the non-zero value nearest it (divisors are most often zero at 0), the highest
  // and the middle.
  using Rule = std::int32_t (*)(const Domain&);
  const Rule rules[] = {
      [](const Domain& d) { return d.low; },
      [](const Domain& d) { return d.low != 0    ? d.low
                                   : d.high >= 1 ? 1
                                                 : d.low; },
      [](const Domain& d) { return d.high; },
      [](const Domain& d) { return static_cast<std::int32_t>(d.low + (d.size() - 1) / 2); },
  };
  std::vector<std::vector<std::int32_t>> tried;
  for (Rule rule : rules) {
    std::vector<std::int32_t> base;
    for (SlotId s : g.slots) {
      base.push_back(rule(model_.slots[static_cast<std::size_t>(s)].domain));
    }
    if (std::find(tried.begin(), tried.end(), base) != tried.end()) {
      continue;
    }
    tried.push_back(base);
    for (std::size_t k = 0; k < g.slots.size(); ++k) {
      result_.pin_values[static_cast<std::size_t>(g.slots[k])] = base[k];
    }
    if (std::all_of(pinned.begin(), pinned.end(),
                    [&](const auto& p) { return piece_finite(p.first, p.second); })) {
      return true;
    }
  }
  for (SlotId s : g.slots) {
    result_.pin_values[static_cast<std::size_t>(s)] = lowest_[static_cast<std::size_t>(s)];
  }
  return false;
}

void Decomposer::build_modules() {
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
      f.axes = c.axes;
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
    // Remainders of split terms can cancel to zero for every action: such a module would
    // learn nothing and be reported with the range -0 .. -0, so it is dropped. Its one state
    // makes "zero for every action" a complete check.
    if (action_terms_.empty()) {
      bool zero = true;
      for (std::int32_t a = 0; zero && a < static_cast<std::int32_t>(model_.actions.size()); ++a) {
        zero = evaluator_->module(m, lowest_, a) == 0;
      }
      if (zero) {
        result_.modules.pop_back();
      }
    }
  }
}

}  // namespace rewardc::analyzer::decompose_internal

namespace rewardc::analyzer {

std::optional<Decomposition> decompose(const Model& model, const DecomposeOptions& options,
                                       grammar::Diagnostics& diagnostics) {
  return decompose_internal::Decomposer(model, options, diagnostics).run();
}

}  // namespace rewardc::analyzer
