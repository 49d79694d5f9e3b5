// A division whose divisor can be zero where it is evaluated is an error: proved by trying
// every value of what the divisor and its guards read, within a bounded amount of work.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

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
    check_divisor(n, conditions);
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
  if (n.op == Op::sum) {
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

// A divisor that can be zero where the division is evaluated is an error. Decided by trying
// every value of what the divisor and its guards read (binders, sensors, the action).
void Resolver::check_divisor(const Node& division,
                             std::vector<std::pair<ExprId, bool>>& conditions) {
  ExprId divisor = division.operands[1];
  const Span where = model_.node(divisor).span;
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
    diagnostics_.warning(where,
                         "could not check that this divisor is never zero: the check would "
                         "take too long; guard it with 'if'");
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
  std::vector<std::int32_t> observation(model_.slots.size());
  for (std::size_t s = 0; s < model_.slots.size(); ++s) {
    observation[s] = model_.slots[s].domain.low;
  }
  Evaluator evaluator(model_);
  std::int64_t budget = max_division_checks;
  for (std::int64_t b = 0; b < binder_combinations; ++b) {
    for (std::size_t i = 0; i < binders.size(); ++i) {
      evaluator.set_binder(binders[i], binder_values[i]);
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
    std::int64_t points = uses_action ? static_cast<std::int64_t>(model_.actions.size()) : 1;
    for (SlotId s : slots) {
      points *= model_.slots[static_cast<std::size_t>(s)].domain.size();
      if (points > budget) {
        break;
      }
    }
    if (points > budget) {
      diagnostics_.warning(where,
                           "could not check that this divisor is never zero: it reads "
                           "too many sensor values; guard it with 'if'");
      return;
    }
    budget -= points;
    if (out_of_work(points > division_work_left_ / cost ? division_work_left_ + 1
                                                        : points * cost)) {
      return;
    }
    for (SlotId s : slots) {
      observation[static_cast<std::size_t>(s)] =
          model_.slots[static_cast<std::size_t>(s)].domain.low;
    }
    std::int32_t action = 0;
    for (std::int64_t p = 0; p < points; ++p) {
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
          d.notes.push_back({std::nullopt,
                             "guard the division, as in 'if d != 0 then x / d "
                             "else 0'"});
        }
        return;
      }
      // Next point: the action varies fastest, then slots in order.
      if (uses_action && ++action < static_cast<std::int32_t>(model_.actions.size())) {
        continue;
      }
      action = 0;
      // The first slot is the fastest digit.
      auto slot_at = [&](std::size_t i) {
        return static_cast<std::size_t>(slots[slots.size() - 1 - i]);
      };
      step_counter(
          slots.size(), [&](std::size_t i) -> std::int32_t& { return observation[slot_at(i)]; },
          [&](std::size_t i) {
            const Domain& domain = model_.slots[slot_at(i)].domain;
            return std::pair{domain.low, domain.high};
          });
    }
    for (SlotId s : slots) {
      observation[static_cast<std::size_t>(s)] =
          model_.slots[static_cast<std::size_t>(s)].domain.low;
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
