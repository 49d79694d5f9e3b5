#include "analyzer/model/evaluator.hpp"

#include <algorithm>
#include <cmath>

namespace rewardc::analyzer {

Evaluator::Evaluator(const Model& model)
    : model_(&model), binder_values_(model.binders.size(), 0), program_(model) {}

Bounded Evaluator::evaluate_bounded(ExprId expr, std::span<const std::int32_t> observation,
                                    std::int32_t action, std::span<const std::int32_t> previous) {
  observation_ = observation;
  previous_ = previous.empty() ? observation : previous;
  action_ = action;
  return eval_bounded(expr);
}

// The tree walked with bounds: every value is computed as the compiled program computes it
// (evaluator_program.cpp), in the same order, so the two agree bit for bit; the bound follows
// each operation (rounding.hpp).
Bounded Evaluator::eval_bounded(ExprId expr) {
  const Node& n = model_->node(expr);
  auto operand = [&](std::size_t i) { return eval_bounded(n.operands[i]); };
  // A comparison's result is the one the doubles give, with no error: the bound is the
  // distance from real arithmetic along the branches this computation takes, which is what
  // two computations of the same sum (the reward, the modules) share. A decision the rounding
  // may have flipped is thus the spec's, as the generated code takes it too.
  auto truth = [](bool value) { return Bounded{value ? 1.0 : 0.0, 0}; };
  auto compare = [&](auto relation) {
    const Bounded a = operand(0);
    const Bounded b = operand(1);
    return truth(relation(a.value, b.value));
  };
  switch (n.op) {
    case Op::constant:
      return {n.value, 0};
    case Op::slot:
      return {double(observation_[static_cast<std::size_t>(n.index)]), 0};
    case Op::indexed_slot: {
      const Sensor& sensor = model_->sensors[static_cast<std::size_t>(n.index)];
      std::int64_t offset = 0;
      for (std::size_t d = 0; d < n.operands.size(); ++d) {
        const Dimension& dim = sensor.dimensions[d];
        // An index, like a comparison, is the one the doubles give (proved an integer).
        const Bounded index = operand(d);
        offset = offset * dim.size() + (static_cast<std::int64_t>(index.value) - dim.low);
      }
      return {double(observation_[static_cast<std::size_t>(sensor.first_slot + offset)]), 0};
    }
    case Op::binder:
      return {double(binder_values_[static_cast<std::size_t>(n.index)]), 0};
    case Op::action:
      return {double(action_), 0};
    case Op::negate:
      return rounding::negate(operand(0));
    case Op::logical_not:
      return truth(operand(0).value == 0);
    case Op::add: {
      const Bounded a = operand(0);
      return rounding::add(a, operand(1));
    }
    case Op::subtract: {
      const Bounded a = operand(0);
      return rounding::subtract(a, operand(1));
    }
    case Op::multiply: {
      const Bounded a = operand(0);
      return rounding::multiply(a, operand(1));
    }
    case Op::divide: {
      const Bounded a = operand(0);
      return rounding::divide(a, operand(1));
    }
    case Op::equal:
      return compare([](double a, double b) { return a == b; });
    case Op::not_equal:
      return compare([](double a, double b) { return a != b; });
    case Op::less:
      return compare([](double a, double b) { return a < b; });
    case Op::less_equal:
      return compare([](double a, double b) { return a <= b; });
    case Op::greater:
      return compare([](double a, double b) { return a > b; });
    case Op::greater_equal:
      return compare([](double a, double b) { return a >= b; });
    case Op::logical_and:
    case Op::logical_or: {
      const Bounded a = operand(0);
      const bool deciding = n.op == Op::logical_or;
      if ((a.value != 0) == deciding) {
        return truth(deciding);
      }
      return truth(operand(1).value != 0);
    }
    case Op::select: {
      return operand(0).value != 0 ? operand(1) : operand(2);
    }
    case Op::min:
    case Op::max: {
      // The extreme of true values is within the largest of the bounds of the computed one.
      Bounded result = operand(0);
      for (std::size_t i = 1; i < n.operands.size(); ++i) {
        const Bounded v = operand(i);
        const bool take = n.op == Op::min ? v.value < result.value : v.value > result.value;
        result = {take ? v.value : result.value, std::max(result.error, v.error)};
      }
      return result;
    }
    case Op::abs: {
      const Bounded a = operand(0);
      return {std::fabs(a.value), a.error};
    }
    case Op::sum: {
      const Binder& binder = model_->binders[static_cast<std::size_t>(n.index)];
      std::int32_t& value = binder_values_[static_cast<std::size_t>(n.index)];
      if (binder.low > binder.high) {
        return {0.0, 0};
      }
      value = binder.low;
      Bounded total = operand(0);
      for (std::int32_t v = binder.low + 1; v <= binder.high; ++v) {
        value = v;
        total = rounding::add(total, operand(0));
      }
      return total;
    }
    case Op::all:
    case Op::any: {
      const Binder& binder = model_->binders[static_cast<std::size_t>(n.index)];
      std::int32_t& value = binder_values_[static_cast<std::size_t>(n.index)];
      const bool deciding = n.op == Op::any;
      for (std::int32_t v = binder.low; v <= binder.high; ++v) {
        value = v;
        if ((operand(0).value != 0) == deciding) {
          return truth(deciding);
        }
      }
      return truth(!deciding);
    }
    case Op::previous: {
      const std::span<const std::int32_t> reached = observation_;
      observation_ = previous_;
      const Bounded value = operand(0);
      observation_ = reached;
      return value;
    }
    case Op::element: {
      const ConstArray& array = model_->const_arrays[static_cast<std::size_t>(n.index)];
      return {array.values[static_cast<std::size_t>(operand(0).value)], 0};
    }
  }
  return {0.0, 0};
}

}  // namespace rewardc::analyzer
