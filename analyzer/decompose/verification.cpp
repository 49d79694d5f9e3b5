#include "analyzer/decompose/verification.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include <fmt/format.h>

#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/decompose/union_find.hpp"

namespace rewardc::analyzer {

namespace {

// Random states are checked up to this many operations in all (well under a second), and
// never fewer than `minimum_samples` states however large the spec.
constexpr std::int64_t sampling_budget = std::int64_t{1} << 26;
constexpr std::int64_t wanted_samples = 100'000;
constexpr std::int64_t minimum_samples = 64;
// Enumeration stops at this many operations (states times the cost of evaluating the reward
// and every piece once; about half a second); beyond it, sampling. At the separability
// proofs' 2^28 a spec of a few hundred thousand states took two seconds to verify.
constexpr std::int64_t enumeration_work_limit = std::int64_t{1} << 26;
// The walk's own work bound, in operations; only a spec whose groups are each very large
// reaches it before 10^5 states.
constexpr std::int64_t walk_budget = std::int64_t{1} << 26;
// Every this many states of the walk, a new action (and the groups that read it rechecked).
constexpr std::int64_t action_period = 1000;

std::string describe(const Model& model, const std::vector<std::int32_t>& observation,
                     std::int32_t action, const std::vector<std::int32_t>& previous,
                     const std::vector<SlotId>& previous_slots) {
  std::string text;
  for (std::size_t s = 0; s < model.slots.size() && s < 64; ++s) {
    text += fmt::format("{}{}={}", s > 0 ? ", " : "", model.slots[s].name,
                        model.format_value(static_cast<SlotId>(s), observation[s]));
  }
  if (model.slots.size() > 64) {
    text += fmt::format(" and {} more slots", model.slots.size() - 64);
  }
  for (std::size_t k = 0; k < previous_slots.size() && k < 64; ++k) {
    const auto s = static_cast<std::size_t>(previous_slots[k]);
    text += fmt::format(", prev({})={}", model.slots[s].name,
                        model.format_value(previous_slots[k], previous[s]));
  }
  return text + fmt::format(", action={}", model.actions[static_cast<std::size_t>(action)].name);
}

// Every slot of the observation reached at random, then the previous values read through prev.
void random_transition(const Model& model, std::vector<std::int32_t>& observation,
                       std::vector<std::int32_t>& previous,
                       const std::vector<SlotId>& previous_slots, SplitMix64& rng) {
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    const Domain& domain = model.slots[s].domain;
    observation[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
  }
  for (SlotId slot : previous_slots) {
    const auto s = static_cast<std::size_t>(slot);
    const Domain& domain = model.slots[s].domain;
    previous[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
  }
}

// A reward that is infinite or NaN on a state is the user's error, not a failed split: only a
// division whose divisor the resolver could not decide (it warned) makes one.
// Whether two computations of the same sum agree: their difference is within the bound on its
// rounding (rounding.hpp), exactly zero when both were exact. The largest difference and bound
// seen are the report's.
bool agree(Decomposition& d, Bounded difference) {
  // Equal doubles agree whatever the bound (a difference computed as zero is exactly zero).
  if (difference.value == 0) {
    if (std::isfinite(difference.error)) {
      d.verification_rounding_bound = std::max(d.verification_rounding_bound, difference.error);
    }
    return true;
  }
  if (!rounding::zero_within_bound(difference)) {
    return false;
  }
  d.verification_largest_difference =
      std::max(d.verification_largest_difference, std::fabs(difference.value));
  d.verification_rounding_bound = std::max(d.verification_rounding_bound, difference.error);
  return true;
}

void not_finite(grammar::Diagnostics& diagnostics, const Model& model, Span span, const char* what,
                double value, const std::vector<std::int32_t>& observation, std::int32_t action,
                const std::vector<std::int32_t>& previous,
                const std::vector<SlotId>& previous_slots) {
  auto& error = diagnostics.error(
      span, fmt::format("{} {} at {}: a divisor is zero there", what,
                        std::isnan(value) ? "NaN" : "infinite",
                        describe(model, observation, action, previous, previous_slots)));
  error.notes.push_back({std::nullopt, "guard the division, as in 'if d != 0 then x / d else 0'"});
}

// The random walk: R = sum of the terms holds by construction (normalization only rewrites
// the expression), and the terms fall into groups that share no slot, so the modules sum to
// R exactly when, for every group, the pieces of its terms sum to its terms. Changing one
// slot changes one group's two sides only: each state of the walk is checked in full at the
// cost of that group. This is how specs with 10^5 modules get 10^5 checked states.
// A step of the walk redraws one slot of the observation reached or, with prev, one of the
// previous values (`previous_slots`), and rechecks the group that reads it.
bool walk(const Model& model, Decomposition& d, TermEvaluator& evaluator,
          std::vector<std::int32_t>& observation, std::vector<std::int32_t>& previous,
          const std::vector<SlotId>& previous_slots, std::int64_t actions, SplitMix64& rng,
          grammar::Diagnostics& diagnostics) {
  // Groups: union-find over the slots the terms read; terms that read no slot but the action
  // make one more group; constant terms are the offset and need no check.
  UnionFind slots(model.slots.size());
  for (const Term& t : d.terms) {
    for (std::size_t k = 1; k < t.reads.size(); ++k) {
      slots.unite(static_cast<std::size_t>(t.reads[0]), static_cast<std::size_t>(t.reads[k]));
    }
  }
  struct Group {
    std::vector<std::int32_t> terms;
    std::vector<const Piece*> pieces;
    bool reads_action = false;
    std::int64_t cost = 0;  // operations of one check
  };
  std::vector<Group> groups;
  std::vector<std::int32_t> group_of_root(model.slots.size(), -1);
  std::vector<std::int32_t> group_of_term(d.terms.size(), -1);
  std::int32_t action_group = -1;
  for (std::size_t i = 0; i < d.terms.size(); ++i) {
    const Term& t = d.terms[i];
    std::int32_t* slot = nullptr;
    if (!t.reads.empty()) {
      slot = &group_of_root[slots.find(static_cast<std::size_t>(t.reads[0]))];
    } else if (t.reads_action) {
      slot = &action_group;
    } else {
      continue;
    }
    if (*slot < 0) {
      *slot = static_cast<std::int32_t>(groups.size());
      groups.emplace_back();
    }
    Group& g = groups[static_cast<std::size_t>(*slot)];
    g.terms.push_back(static_cast<std::int32_t>(i));
    g.reads_action = g.reads_action || t.reads_action;
    group_of_term[i] = *slot;
  }
  auto add_piece = [&](const Piece& p) {
    std::int32_t g = group_of_term[static_cast<std::size_t>(p.term)];
    if (g >= 0) {
      groups[static_cast<std::size_t>(g)].pieces.push_back(&p);
    }
  };
  for (const Module& m : d.modules) {
    for (const Piece& p : m.pieces) {
      add_piece(p);
    }
  }
  for (const Piece& p : d.constant_pieces) {
    add_piece(p);
  }
  std::unordered_map<ExprId, std::int64_t> costs;
  // A check evaluates every term of the group and every piece, and a piece costs its whole
  // term (it is the term with other modules' slots pinned): counting a piece as 1 let a
  // term split into many pieces run the walk for seconds (found by fuzzing).
  for (Group& g : groups) {
    for (std::int32_t t : g.terms) {
      g.cost += expression_cost(model, d.terms[static_cast<std::size_t>(t)].expr, costs);
    }
    for (const Piece* p : g.pieces) {
      g.cost += 1 + expression_cost(model, d.terms[static_cast<std::size_t>(p->term)].expr, costs);
    }
  }
  std::vector<std::int32_t> group_of_slot(model.slots.size(), -1);
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    group_of_slot[s] = group_of_root[slots.find(s)];
  }

  std::int32_t action = 0;
  std::int64_t work = 0;
  auto check_group = [&](std::size_t g) {
    const Group& group = groups[g];
    // Once a bound is known not to be zero (so "exactly" is ruled out), equal doubles need no
    // bound: the plain evaluation, about half the cost, decides them.
    if (d.verification_rounding_bound > 0) {
      double plain_terms = 0;
      double plain_pieces = 0;
      for (std::int32_t t : group.terms) {
        plain_terms += evaluator.term(t, observation, action, previous);
      }
      for (const Piece* p : group.pieces) {
        plain_pieces += evaluator.piece(*p, observation, action, previous);
      }
      if (plain_terms == plain_pieces && std::isfinite(plain_terms)) {
        work += group.cost;
        return true;
      }
    }
    Bounded terms;
    Bounded pieces;
    for (std::int32_t t : group.terms) {
      terms = rounding::add(terms, evaluator.term_bounded(t, observation, action, previous));
    }
    for (const Piece* p : group.pieces) {
      pieces = rounding::add(pieces, evaluator.piece_bounded(*p, observation, action, previous));
    }
    work += group.cost;
    if (!std::isfinite(terms.value)) {
      not_finite(diagnostics, model, d.terms[static_cast<std::size_t>(group.terms[0])].span,
                 "these terms are", terms.value, observation, action, previous, previous_slots);
      return false;
    }
    if (agree(d, rounding::subtract(terms, pieces))) {
      return true;
    }
    diagnostics.error(fmt::format(
        "internal error: the modules' pieces of a group of terms sum to {} but its terms to {} "
        "at {}; please report this with the spec",
        pieces.value, terms.value, describe(model, observation, action, previous, previous_slots)));
    return false;
  };
  auto check_all = [&](bool only_action_groups) {
    for (std::size_t g = 0; g < groups.size(); ++g) {
      if ((!only_action_groups || groups[g].reads_action) && !check_group(g)) {
        return false;
      }
    }
    return true;
  };
  random_transition(model, observation, previous, previous_slots, rng);
  action = static_cast<std::int32_t>(rng.below(actions));
  if (!check_all(false)) {
    return false;
  }
  std::int64_t states = 1;
  while (states < wanted_samples && work < walk_budget && !model.slots.empty()) {
    if (states % action_period == 0 && actions > 1) {
      action = static_cast<std::int32_t>(rng.below(actions));
      if (!check_all(true)) {
        return false;
      }
    }
    const auto slot_count = static_cast<std::int64_t>(model.slots.size());
    const auto drawn = rng.below(slot_count + static_cast<std::int64_t>(previous_slots.size()));
    auto s = static_cast<std::size_t>(drawn);
    std::vector<std::int32_t>* changed = &observation;
    if (drawn >= slot_count) {
      s = static_cast<std::size_t>(previous_slots[static_cast<std::size_t>(drawn - slot_count)]);
      changed = &previous;
    }
    const Domain& domain = model.slots[s].domain;
    (*changed)[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
    if (group_of_slot[s] >= 0 && !check_group(static_cast<std::size_t>(group_of_slot[s]))) {
      return false;
    }
    ++states;
  }
  d.verification_walk_states = states;
  return true;
}

}  // namespace

bool verify_decomposition(const Model& model, Decomposition& d, grammar::Diagnostics& diagnostics) {
  TermEvaluator evaluator(model, d.terms, d.pin_values);
  bool reads_action =
      std::any_of(d.terms.begin(), d.terms.end(), [](const Term& t) { return t.reads_action; });
  std::int64_t actions = reads_action ? static_cast<std::int64_t>(model.actions.size()) : 1;
  std::int64_t points = actions;
  for (const Slot& slot : model.slots) {
    points *= slot.domain.size();
    if (points > exact_points_limit) {
      break;
    }
  }
  std::vector<std::int32_t> observation;
  for (const Slot& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  // With prev, a reward is a function of a transition: the observation reached and the
  // previous values of the slots read through prev, which are checked as free variables of
  // their own (every pair, not only the diagonal prev(x) = x).
  std::vector<SlotId> previous_slots;
  for (const Term& t : d.terms) {
    previous_slots.insert(previous_slots.end(), t.previous_reads.begin(), t.previous_reads.end());
  }
  std::sort(previous_slots.begin(), previous_slots.end());
  previous_slots.erase(std::unique(previous_slots.begin(), previous_slots.end()),
                       previous_slots.end());
  d.verification_over_transitions = !previous_slots.empty();
  for (SlotId s : previous_slots) {
    points *= model.slots[static_cast<std::size_t>(s)].domain.size();
    if (points > exact_points_limit) {
      break;
    }
  }
  std::vector<std::int32_t> previous = observation;
  // The constant terms' sum as the decomposition computed it (an offset), with the bound of
  // computing it from the terms as written.
  Bounded constants;
  for (std::int32_t t : d.constant_terms) {
    constants = rounding::add(constants, evaluator.term_bounded(t, observation, 0));
  }
  for (const Piece& p : d.constant_pieces) {
    constants = rounding::add(constants, evaluator.piece_bounded(p, observation, 0));
  }
  const Bounded offset{
      d.constant_offset,
      rounding::widen(constants.error + std::fabs(d.constant_offset - constants.value))};
  auto check = [&](std::int32_t action) {
    if (d.verification_rounding_bound > 0) {  // as in the walk's group check
      const double plain_reward = evaluator.reward(observation, action, previous);
      double plain_total = d.constant_offset;
      for (const Module& m : d.modules) {
        for (const Piece& p : m.pieces) {
          plain_total += evaluator.piece(p, observation, action, previous);
        }
      }
      if (plain_total == plain_reward && std::isfinite(plain_reward)) {
        return true;
      }
    }
    const Bounded reward = evaluator.reward_bounded(observation, action, previous);
    Bounded total = offset;
    for (const Module& m : d.modules) {
      for (std::size_t k = 0; k < m.pieces.size(); ++k) {
        total = rounding::add(total,
                              evaluator.piece_bounded(m.pieces[k], observation, action, previous));
      }
    }
    if (!std::isfinite(reward.value)) {
      not_finite(diagnostics, model, model.node(model.reward).span, "the reward is", reward.value,
                 observation, action, previous, previous_slots);
      return false;
    }
    if (agree(d, rounding::subtract(total, reward))) {
      return true;
    }
    diagnostics.error(fmt::format(
        "internal error: the modules' rewards sum to {} but the reward is {} at {}; please "
        "report this with the spec",
        total.value, reward.value, describe(model, observation, action, previous, previous_slots)));
    return false;
  };

  std::unordered_map<ExprId, std::int64_t> costs;
  // Setting up a state touches every slot: with 400,000 unread slots and a constant reward,
  // 10^5 random states took minutes while the reward cost nothing (found by fuzzing).
  std::int64_t state_cost =
      static_cast<std::int64_t>(model.slots.size()) + expression_cost(model, model.reward, costs);
  for (const Module& m : d.modules) {
    for (const Piece& p : m.pieces) {
      state_cost =
          std::min(state_cost + expression_cost(
                                    model, d.terms[static_cast<std::size_t>(p.term)].expr, costs),
                   enumeration_work_limit + 1);
    }
  }
  if (points <= exact_points_limit && state_cost <= enumeration_work_limit / points) {
    d.verification = VerificationMethod::enumeration;
    d.verification_states = points;
    for (std::int64_t p = 0; p < points; ++p) {
      std::int64_t rest = p / actions;
      for (std::size_t k = previous_slots.size(); k-- > 0;) {
        const auto s = static_cast<std::size_t>(previous_slots[k]);
        const Domain& domain = model.slots[s].domain;
        previous[s] = domain.low + static_cast<std::int32_t>(rest % domain.size());
        rest /= domain.size();
      }
      for (std::size_t s = model.slots.size(); s-- > 0;) {
        const Domain& domain = model.slots[s].domain;
        observation[s] = domain.low + static_cast<std::int32_t>(rest % domain.size());
        rest /= domain.size();
      }
      if (!check(static_cast<std::int32_t>(p % actions))) {
        return false;
      }
    }
    return true;
  }
  // One full check costs drawing every slot, the reward and every piece once (state_cost).
  std::int64_t cost = std::max<std::int64_t>(state_cost, 1);
  std::int64_t samples = std::clamp(sampling_budget / cost, minimum_samples, wanted_samples);
  d.verification = VerificationMethod::sampling;
  d.verification_states = samples;
  SplitMix64 rng(d.analysis_seed ^ 0x5eed5eed5eed5eedULL);
  auto random_state = [&] { random_transition(model, observation, previous, previous_slots, rng); };
  for (std::int64_t k = 0; k < samples; ++k) {
    random_state();
    if (!check(static_cast<std::int32_t>(rng.below(actions)))) {
      return false;
    }
  }
  return walk(model, d, evaluator, observation, previous, previous_slots, actions, rng,
              diagnostics);
}

}  // namespace rewardc::analyzer
