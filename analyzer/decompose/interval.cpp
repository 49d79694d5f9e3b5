#include "analyzer/decompose/interval.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "analyzer/model/evaluator.hpp"

namespace rewardc::analyzer {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

Interval hull(Interval a, Interval b) {
  return {std::min(a.low, b.low), std::max(a.high, b.high)};
}

// 0 * inf is taken as 0: an operand that is exactly zero makes the product zero.
double product(double a, double b) {
  return a == 0 || b == 0 ? 0.0 : a * b;
}

Interval multiply(Interval a, Interval b) {
  double p[] = {product(a.low, b.low), product(a.low, b.high), product(a.high, b.low),
                product(a.high, b.high)};
  return {*std::min_element(std::begin(p), std::end(p)),
          *std::max_element(std::begin(p), std::end(p))};
}

Interval divide(Interval a, Interval b) {
  if (b.low <= 0 && b.high >= 0) {
    return {-infinity, infinity};  // a guarded divisor: the guard is not tracked here
  }
  return multiply(a, {1 / b.high, 1 / b.low});
}

const Interval truth_unknown{0, 1};
const Interval truth_true{1, 1};
const Interval truth_false{0, 0};

Interval truth(bool value) {
  return value ? truth_true : truth_false;
}

class IntervalEvaluator {
 public:
  IntervalEvaluator(const Model& model, const Term& term, const std::vector<SlotId>& pinned)
      : model_(model), evaluator_(model), pinned_(pinned) {
    for (const Binding& b : term.bindings) {
      evaluator_.set_binder(b.binder, b.value);
    }
  }

  Interval eval(ExprId id) {
    const Node& n = model_.node(id);
    auto operand = [&](std::size_t i) { return eval(n.operands[i]); };
    switch (n.op) {
      case Op::constant:
        return {n.value, n.value};
      case Op::slot:
        return slot(n.index);
      case Op::indexed_slot: {
        const Sensor& sensor = model_.sensors[static_cast<std::size_t>(n.index)];
        std::int64_t offset = 0;
        for (std::size_t d = 0; d < n.operands.size(); ++d) {
          const Dimension& dim = sensor.dimensions[d];
          auto index = static_cast<std::int64_t>(evaluator_.evaluate(n.operands[d], {}, 0));
          offset = offset * dim.size() + (index - dim.low);
        }
        return slot(static_cast<SlotId>(sensor.first_slot + offset));
      }
      case Op::binder: {
        double v = evaluator_.evaluate(id, {}, 0);
        return {v, v};
      }
      case Op::action:
        return {0, static_cast<double>(model_.actions.size()) - 1};
      case Op::negate: {
        Interval a = operand(0);
        return {-a.high, -a.low};
      }
      case Op::logical_not: {
        Interval a = operand(0);
        return a.low == 0 && a.high == 0   ? truth_true
               : (a.low > 0 || a.high < 0) ? truth_false
                                           : truth_unknown;
      }
      case Op::add: {
        Interval a = operand(0);
        Interval b = operand(1);
        return {a.low + b.low, a.high + b.high};
      }
      case Op::subtract: {
        Interval a = operand(0);
        Interval b = operand(1);
        return {a.low - b.high, a.high - b.low};
      }
      case Op::multiply:
        return multiply(operand(0), operand(1));
      case Op::divide:
        return divide(operand(0), operand(1));
      case Op::equal:
      case Op::not_equal: {
        Interval a = operand(0);
        Interval b = operand(1);
        bool same = a.low == a.high && b.low == b.high && a.low == b.low;
        bool disjoint = a.high < b.low || b.high < a.low;
        if (!same && !disjoint) {
          return truth_unknown;
        }
        return truth(same == (n.op == Op::equal));
      }
      case Op::less:
      case Op::greater_equal: {
        Interval a = operand(0);
        Interval b = operand(1);
        bool always = a.high < b.low;
        bool never = a.low >= b.high;
        if (!always && !never) {
          return truth_unknown;
        }
        return truth(always == (n.op == Op::less));
      }
      case Op::less_equal:
      case Op::greater: {
        Interval a = operand(0);
        Interval b = operand(1);
        bool always = a.high <= b.low;
        bool never = a.low > b.high;
        if (!always && !never) {
          return truth_unknown;
        }
        return truth(always == (n.op == Op::less_equal));
      }
      case Op::logical_and: {
        Interval a = operand(0);
        if (a.low == 0 && a.high == 0) {
          return truth_false;
        }
        Interval b = operand(1);
        if (b.low == 0 && b.high == 0) {
          return truth_false;
        }
        bool a_true = a.low > 0 || a.high < 0;
        bool b_true = b.low > 0 || b.high < 0;
        return a_true && b_true ? truth_true : truth_unknown;
      }
      case Op::logical_or: {
        Interval a = operand(0);
        bool a_true = a.low > 0 || a.high < 0;
        if (a_true) {
          return truth_true;
        }
        Interval b = operand(1);
        bool b_true = b.low > 0 || b.high < 0;
        if (b_true) {
          return truth_true;
        }
        return a.high == 0 && a.low == 0 && b.low == 0 && b.high == 0 ? truth_false : truth_unknown;
      }
      case Op::select: {
        Interval c = operand(0);
        if (c.low == 0 && c.high == 0) {
          return operand(2);
        }
        if (c.low > 0 || c.high < 0) {
          return operand(1);
        }
        return hull(operand(1), operand(2));
      }
      case Op::min:
      case Op::max: {
        Interval result = operand(0);
        for (std::size_t i = 1; i < n.operands.size(); ++i) {
          Interval v = operand(i);
          if (n.op == Op::min) {
            result = {std::min(result.low, v.low), std::min(result.high, v.high)};
          } else {
            result = {std::max(result.low, v.low), std::max(result.high, v.high)};
          }
        }
        return result;
      }
      case Op::abs: {
        Interval a = operand(0);
        if (a.low >= 0) {
          return a;
        }
        if (a.high <= 0) {
          return {-a.high, -a.low};
        }
        return {0, std::max(-a.low, a.high)};
      }
      case Op::sum: {
        const Binder& binder = model_.binders[static_cast<std::size_t>(n.index)];
        Interval total{0, 0};
        for (std::int32_t v = binder.low; v <= binder.high; ++v) {
          evaluator_.set_binder(n.index, v);
          Interval body = operand(0);
          total = {total.low + body.low, total.high + body.high};
        }
        return total;
      }
    }
    return {-infinity, infinity};
  }

 private:
  Interval slot(SlotId s) {
    const Domain& d = model_.slots[static_cast<std::size_t>(s)].domain;
    if (std::binary_search(pinned_.begin(), pinned_.end(), s)) {
      return {static_cast<double>(d.low), static_cast<double>(d.low)};
    }
    return {static_cast<double>(d.low), static_cast<double>(d.high)};
  }

  const Model& model_;
  Evaluator evaluator_;
  const std::vector<SlotId>& pinned_;
};

}  // namespace

Interval term_interval(const Model& model, const Term& term, const std::vector<SlotId>& pinned) {
  Interval value = IntervalEvaluator(model, term, pinned).eval(term.expr);
  for (const ScaleStep& step : term.scale) {
    value = step.divide ? divide(value, {step.value, step.value})
                        : multiply(value, {step.value, step.value});
  }
  return value;
}

}  // namespace rewardc::analyzer
