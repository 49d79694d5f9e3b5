// A division whose divisor can be zero where it is evaluated is an error: an infinite or NaN
// reward would reach the agent. Decided by a branch-and-bound search over what the divisor
// and its guards read: a box of values on which interval arithmetic proves the divisor
// non-zero, or a guard false, holds no zero; a box of one point is evaluated exactly. What the
// search cannot finish within its bounds is a warning that says so.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/interval.hpp"
#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

namespace {

std::string with_separators(std::int64_t value) {
  std::string digits = fmt::format("{}", value);
  std::string out;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i != 0 && (digits.size() - i) % 3 == 0) {
      out += ',';
    }
    out += digits[i];
  }
  return out;
}

}  // namespace

bool Resolver::check_divisions(ExprId root) {
  std::size_t errors = diagnostics_.error_count();
  std::vector<std::pair<ExprId, bool>> conditions;
  check_divisions_in(root, conditions);
  return diagnostics_.error_count() == errors;
}

// Walks the expression with the conditions that hold on the way down (the branch of each
// `if`, the left side of `and`/`or`), so that a guarded division is accepted.
void Resolver::check_divisions_in(ExprId id, std::vector<std::pair<ExprId, bool>>& conditions) {
  if ((reads(id) & has_division) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  switch (n.op) {
    case Op::select: {
      check_divisions_in(n.operands[0], conditions);
      conditions.emplace_back(n.operands[0], true);
      check_divisions_in(n.operands[1], conditions);
      conditions.back().second = false;
      check_divisions_in(n.operands[2], conditions);
      conditions.pop_back();
      return;
    }
    case Op::logical_and:
    case Op::logical_or: {
      check_divisions_in(n.operands[0], conditions);
      conditions.emplace_back(n.operands[0], n.op == Op::logical_and);
      check_divisions_in(n.operands[1], conditions);
      conditions.pop_back();
      return;
    }
    default:
      break;
  }
  for (ExprId operand : n.operands) {
    check_divisions_in(operand, conditions);
  }
  // A let used many times is one node: check it once for each set of guards.
  if (n.op == Op::divide && checked_divisions_.emplace(id, conditions).second) {
    check_divisor(id, conditions);
  }
}

void Resolver::collect_slots(ExprId id, Evaluator& evaluator, std::vector<SlotId>& slots,
                             bool& uses_action) {
  std::uint8_t flags = reads(id);
  if ((flags & (reads_sensor | reads_action)) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  if (n.op == Op::action) {
    uses_action = true;
    return;
  }
  if (n.op == Op::slot || n.op == Op::indexed_slot) {
    SlotId slot = n.index;
    if (n.op == Op::indexed_slot) {
      std::vector<std::int32_t> index;
      for (ExprId e : n.operands) {
        index.push_back(static_cast<std::int32_t>(evaluator.evaluate(e, {}, 0)));
      }
      slot = *model_.find_slot(n.index, index);
    }
    if (std::find(slots.begin(), slots.end(), slot) == slots.end()) {
      slots.push_back(slot);
    }
    return;
  }
  if (binds_binder(n.op)) {
    // A sum reads its body's slots for every value of its binder.
    const Binder& binder = model_.binders[static_cast<std::size_t>(n.index)];
    for (std::int32_t v = binder.low; v <= binder.high; ++v) {
      evaluator.set_binder(n.index, v);
      collect_slots(n.operands[0], evaluator, slots, uses_action);
    }
    return;
  }
  for (ExprId operand : n.operands) {
    collect_slots(operand, evaluator, slots, uses_action);
  }
}

Span Resolver::division_span(ExprId division) const {
  auto it = division_spans_.find(division);
  return it != division_spans_.end() ? it->second : model_.node(division).span;
}

// What a divisor and its guards read, for a warning: a few names, then how many in all.
std::string Resolver::describe_reads(const std::vector<SlotId>& slots, bool uses_action) const {
  std::vector<std::string> names;
  constexpr std::size_t shown = 3;
  for (std::size_t i = 0; i < slots.size() && i < shown; ++i) {
    names.push_back(model_.slots[static_cast<std::size_t>(slots[i])].name);
  }
  std::string text = fmt::format("{}", fmt::join(names, ", "));
  if (slots.size() > shown) {
    text += fmt::format(" and {} more sensor values", slots.size() - shown);
  }
  if (uses_action) {
    text += slots.empty() ? "the action" : " and the action";
  }
  return text;
}

void Resolver::check_divisor(ExprId division_id, std::vector<std::pair<ExprId, bool>> conditions) {
  const Node& division = model_.node(division_id);
  ExprId divisor = division.operands[1];
  // At the operator, through the divisor as written here (a let's value is written elsewhere).
  const Span where = division_span(division_id);
  // The search below reads each slot once, as one observation; a divisor over two (prev) has
  // twice the values, and a guard over two could hold on pairs it never tries: such a divisor
  // is refused and such a guard counts for nothing (which can only refuse more).
  if ((reads(divisor) & reads_previous) != 0) {
    diagnostics_.error(where,
                       "a divisor may not read 'prev' or 'became': the check that it is "
                       "never zero covers one observation; divide by a value of the "
                       "observation reached, or multiply instead");
    return;
  }
  std::erase_if(conditions, [&](const std::pair<ExprId, bool>& condition) {
    return (reads(condition.first) & reads_previous) != 0;
  });
  const std::string guarded = conditions.empty() ? "" : " where its guards hold";
  // Evaluating the divisor and its guards once, and collecting what they read, costs at most
  // their expanded size.
  std::int64_t cost = 1 + work(divisor);
  for (const auto& condition : conditions) {
    cost = std::min(cost + work(condition.first), work_ceiling);
  }
  auto out_of_work = [&](std::int64_t work) {
    if (work <= division_work_left_) {
      division_work_left_ -= work;
      return false;
    }
    diagnostics_.warning(
        where, fmt::format("could not decide whether this divisor can be zero{}: the division "
                           "checks of this spec used up their {} operations before this one "
                           "was done; where it is zero the reward is infinite or NaN, so "
                           "guard it with 'if'",
                           guarded, with_separators(max_division_work)));
    return true;
  };
  if (out_of_work(static_cast<std::int64_t>(model_.slots.size()))) {
    return;
  }
  std::vector<std::int32_t> binders;
  collect_binders(divisor, binders);
  for (const auto& condition : conditions) {
    collect_binders(condition.first, binders);
  }
  std::int64_t binder_combinations = 1;
  for (std::int32_t b : binders) {
    const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
    binder_combinations *= std::max<std::int64_t>(0, std::int64_t{binder.high} - binder.low + 1);
    if (binder_combinations > max_division_checks) {
      break;
    }
  }
  std::vector<std::int32_t> binder_values(binders.size());
  for (std::size_t i = 0; i < binders.size(); ++i) {
    binder_values[i] = model_.binders[static_cast<std::size_t>(binders[i])].low;
  }
  // The exact point of a box of one value per slot, and each slot's range in the box.
  std::vector<std::int32_t> observation(model_.slots.size());
  std::vector<ValueRange> box(model_.slots.size());
  for (std::size_t s = 0; s < model_.slots.size(); ++s) {
    observation[s] = model_.slots[s].domain.low;
    box[s] = {model_.slots[s].domain.low, model_.slots[s].domain.high};
  }
  const ValueRange all_actions{0, static_cast<std::int32_t>(model_.actions.size()) - 1};
  Evaluator evaluator(model_);
  IntervalEvaluator intervals(
      model_, [&](SlotId s) { return box[static_cast<std::size_t>(s)]; }, all_actions);
  std::int64_t tries_left = max_division_checks;
  for (std::int64_t b = 0; b < binder_combinations; ++b) {
    for (std::size_t i = 0; i < binders.size(); ++i) {
      evaluator.set_binder(binders[i], binder_values[i]);
      intervals.set_binder(binders[i], binder_values[i]);
    }
    if (out_of_work(cost)) {
      return;
    }
    std::vector<SlotId> slots;
    bool uses_action = false;
    collect_slots(divisor, evaluator, slots, uses_action);
    for (const auto& condition : conditions) {
      collect_slots(condition.first, evaluator, slots, uses_action);
    }
    // A box: one range per slot read, then the action's when it is read.
    std::size_t dims = slots.size() + (uses_action ? 1 : 0);
    auto full_range = [&](std::size_t i) {
      if (i == slots.size()) {
        return all_actions;
      }
      const Domain& d = model_.slots[static_cast<std::size_t>(slots[i])].domain;
      return ValueRange{d.low, d.high};
    };
    std::vector<std::vector<ValueRange>> stack(1);
    for (std::size_t i = 0; i < dims; ++i) {
      stack[0].push_back(full_range(i));
    }
    while (!stack.empty()) {
      std::vector<ValueRange> current = std::move(stack.back());
      stack.pop_back();
      if (tries_left-- == 0) {
        diagnostics_.warning(
            where, fmt::format("could not decide whether this divisor can be zero{}: of the "
                               "values of {} that it reads, {} tries found no zero and did not "
                               "prove there is none; where it is zero the reward is infinite "
                               "or NaN, so guard it with 'if'",
                               guarded, describe_reads(slots, uses_action),
                               with_separators(max_division_checks)));
        return;
      }
      if (out_of_work(cost)) {
        return;
      }
      bool point = true;
      std::size_t widest = 0;
      for (std::size_t i = 0; i < dims; ++i) {
        point = point && current[i].size() == 1;
        widest = current[i].size() > current[widest].size() ? i : widest;
      }
      for (std::size_t i = 0; i < slots.size(); ++i) {
        box[static_cast<std::size_t>(slots[i])] = current[i];
        observation[static_cast<std::size_t>(slots[i])] = current[i].low;
      }
      ValueRange actions = uses_action ? current[slots.size()] : all_actions;
      std::int32_t action = uses_action ? actions.low : 0;
      if (point) {
        // The exact evaluator decides a point, guards in the order they are evaluated.
        bool reached = true;
        for (const auto& [condition, holds] : conditions) {
          if ((evaluator.evaluate(condition, observation, action) != 0) != holds) {
            reached = false;
            break;
          }
        }
        if (reached && evaluator.evaluate(divisor, observation, action) == 0) {
          std::vector<std::string> witness;
          for (std::size_t i = 0; i < binders.size(); ++i) {
            witness.push_back(fmt::format("{} = {}",
                                          model_.binders[static_cast<std::size_t>(binders[i])].name,
                                          binder_values[i]));
          }
          for (SlotId s : slots) {
            witness.push_back(
                fmt::format("{} = {}", model_.slots[static_cast<std::size_t>(s)].name,
                            model_.format_value(s, observation[static_cast<std::size_t>(s)])));
          }
          if (uses_action) {
            witness.push_back(
                fmt::format("action = {}", model_.actions[static_cast<std::size_t>(action)].name));
          }
          if (witness.empty()) {
            diagnostics_.error(where, "division by zero");
          } else {
            auto& d = diagnostics_.error(
                where, fmt::format("division by zero when {}", fmt::join(witness, ", ")));
            d.notes.push_back(
                {std::nullopt, "guard the division, as in 'if d != 0 then x / d else 0'"});
          }
          return;
        }
        continue;
      }
      // A box that a guard excludes, or on which the divisor's enclosure excludes zero,
      // holds no zero where the division is evaluated.
      intervals.set_action(actions);
      bool excluded = false;
      for (const auto& [condition, holds] : conditions) {
        Interval truth = intervals.eval(condition);
        if (holds ? interval_detail::surely_false(truth) : interval_detail::surely_true(truth)) {
          excluded = true;
          break;
        }
      }
      if (excluded || intervals.eval(divisor).excludes_zero()) {
        continue;
      }
      // Halve the widest range; the lower half is searched first, so that a zero at the
      // domains' low corner (all bools false) is found after one split per value read.
      ValueRange r = current[widest];
      auto middle = static_cast<std::int32_t>(r.low + (r.size() - 1) / 2);
      std::vector<ValueRange> upper = current;
      upper[widest] = {middle + 1, r.high};
      current[widest] = {r.low, middle};
      stack.push_back(std::move(upper));
      stack.push_back(std::move(current));
    }
    for (SlotId s : slots) {
      auto i = static_cast<std::size_t>(s);
      observation[i] = model_.slots[i].domain.low;
      box[i] = {model_.slots[i].domain.low, model_.slots[i].domain.high};
    }
    step_counter(
        binders.size(), [&](std::size_t i) -> std::int32_t& { return binder_values[i]; },
        [&](std::size_t i) {
          const Binder& binder = model_.binders[static_cast<std::size_t>(binders[i])];
          return std::pair{binder.low, binder.high};
        });
  }
}

}  // namespace rewardc::analyzer::resolver_detail
