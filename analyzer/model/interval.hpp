// Interval arithmetic over the expression IR: a sound enclosure of an expression's values
// when every slot ranges over an interval of its domain (a box) and the action over a range
// of ordinals. The division check proves divisors non-zero with it without enumerating; the
// decomposition bounds value ranges too large to enumerate with it.
//
// Sound under round-to-nearest: each bound is computed by the operation the evaluator
// performs, on the operands' bounds, and every operation here is monotone in each operand
// (division takes all four quotients), so the evaluator's rounded value at any point of the
// box lies within the rounded bounds. One exception, unless `strict`: a product with an
// operand that is exactly zero is zero, although 0 * inf is NaN; an infinite operand comes only
// from a division whose divisor may be zero, which the division check decides on its own.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

struct Interval {
  double low = 0;
  double high = 0;

  bool is_point() const { return low == high; }
  // NaN bounds (from inf - inf) enclose nothing, so they are read as "anything".
  bool excludes_zero() const { return low > 0 || high < 0; }
  bool is_finite() const { return std::isfinite(low) && std::isfinite(high); }
};

// An integer range of one slot's values or of the action's ordinals, inclusive.
struct ValueRange {
  std::int32_t low = 0;
  std::int32_t high = 0;

  std::int64_t size() const { return std::int64_t{high} - std::int64_t{low} + 1; }
};

namespace interval_detail {

inline constexpr double infinity = std::numeric_limits<double>::infinity();
inline constexpr Interval everything{-infinity, infinity};
inline constexpr Interval truth_unknown{0, 1};
inline constexpr Interval truth_true{1, 1};
inline constexpr Interval truth_false{0, 0};

inline bool has_nan(Interval a) {
  return std::isnan(a.low) || std::isnan(a.high);
}

inline Interval sane(Interval a) {
  return has_nan(a) ? everything : a;
}

inline Interval hull(Interval a, Interval b) {
  return {std::min(a.low, b.low), std::max(a.high, b.high)};
}

// 0 * inf is taken as 0 unless `strict`: an operand that is exactly zero makes the product
// zero. Strict, it is NaN as the evaluator computes it, and the product encloses everything.
inline double product(double a, double b, bool strict) {
  return !strict && (a == 0 || b == 0) ? 0.0 : a * b;
}

inline Interval multiply(Interval a, Interval b, bool strict = false) {
  double p[] = {product(a.low, b.low, strict), product(a.low, b.high, strict),
                product(a.high, b.low, strict), product(a.high, b.high, strict)};
  for (double v : p) {
    if (std::isnan(v)) {
      return everything;
    }
  }
  return sane({*std::min_element(std::begin(p), std::end(p)),
               *std::max_element(std::begin(p), std::end(p))});
}

inline Interval divide(Interval a, Interval b) {
  if (!b.excludes_zero()) {
    return everything;  // a guarded divisor: the guard is not tracked here
  }
  // x / y is monotone in x and in y on a divisor of one sign: the extremes are at corners.
  double q[] = {a.low / b.low, a.low / b.high, a.high / b.low, a.high / b.high};
  return sane({*std::min_element(std::begin(q), std::end(q)),
               *std::max_element(std::begin(q), std::end(q))});
}

inline Interval truth(bool value) {
  return value ? truth_true : truth_false;
}

inline bool surely_true(Interval a) {
  return a.excludes_zero();
}

inline bool surely_false(Interval a) {
  return a.low == 0 && a.high == 0;
}

}  // namespace interval_detail

// Evaluates expressions over a box. `SlotRangeOf` maps a SlotId to its ValueRange, so that
// callers with one pinned slot among a hundred thousand need not copy a box.
template <typename SlotRangeOf>
class IntervalEvaluator {
 public:
  // `strict`: 0 * inf is NaN, as the evaluator computes it (see product()), so that a finite
  // enclosure proves the expression finite.
  IntervalEvaluator(const Model& model, SlotRangeOf slot_range, ValueRange action,
                    bool strict = false)
      : model_(model),
        evaluator_(model),
        slot_range_(slot_range),
        action_(action),
        strict_(strict) {}

  void set_binder(std::int32_t binder, std::int32_t value) { evaluator_.set_binder(binder, value); }
  void set_action(ValueRange action) { action_ = action; }

  Interval eval(ExprId id) {
    using namespace interval_detail;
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
          // Indices read only binders (the resolver checked them).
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
        return {static_cast<double>(action_.low), static_cast<double>(action_.high)};
      case Op::negate: {
        Interval a = operand(0);
        return {-a.high, -a.low};
      }
      case Op::logical_not: {
        Interval a = operand(0);
        return surely_false(a) ? truth_true : surely_true(a) ? truth_false : truth_unknown;
      }
      case Op::add: {
        Interval a = operand(0);
        Interval b = operand(1);
        return sane({a.low + b.low, a.high + b.high});
      }
      case Op::subtract: {
        Interval a = operand(0);
        Interval b = operand(1);
        return sane({a.low - b.high, a.high - b.low});
      }
      case Op::multiply: {
        Interval a = operand(0);
        // e * e for one expression e (as written twice, or through a let): its two factors
        // take one value at every point, so the product is a square, never below 0, where the
        // product of two independent intervals would reach -max(|a|)^2 (`(z - w) * (z - w)`).
        if (same_value(n.operands[0], n.operands[1]) && std::isfinite(a.low) &&
            std::isfinite(a.high)) {
          const double low = a.low * a.low;
          const double high = a.high * a.high;
          return a.low >= 0    ? Interval{low, high}
                 : a.high <= 0 ? Interval{high, low}
                               : Interval{0, std::max(low, high)};
        }
        return multiply(a, operand(1), strict_);
      }
      case Op::divide:
        return divide(operand(0), operand(1));
      case Op::equal:
      case Op::not_equal: {
        Interval a = operand(0);
        Interval b = operand(1);
        bool same = a.is_point() && b.is_point() && a.low == b.low;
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
        if (surely_false(a)) {
          return truth_false;
        }
        Interval b = operand(1);
        if (surely_false(b)) {
          return truth_false;
        }
        return surely_true(a) && surely_true(b) ? truth_true : truth_unknown;
      }
      case Op::logical_or: {
        Interval a = operand(0);
        if (surely_true(a)) {
          return truth_true;
        }
        Interval b = operand(1);
        if (surely_true(b)) {
          return truth_true;
        }
        return surely_false(a) && surely_false(b) ? truth_false : truth_unknown;
      }
      case Op::select: {
        Interval c = operand(0);
        if (surely_false(c)) {
          return operand(2);
        }
        if (surely_true(c)) {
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
          total = sane({total.low + body.low, total.high + body.high});
        }
        return total;
      }
      case Op::all:
      case Op::any: {
        // Decided as soon as one value decides surely; exact when the body is constant.
        const Binder& binder = model_.binders[static_cast<std::size_t>(n.index)];
        const bool is_any = n.op == Op::any;
        bool unknown = false;
        for (std::int32_t v = binder.low; v <= binder.high; ++v) {
          evaluator_.set_binder(n.index, v);
          Interval body = operand(0);
          if (is_any ? surely_true(body) : surely_false(body)) {
            return truth(is_any);
          }
          unknown = unknown || !(is_any ? surely_false(body) : surely_true(body));
        }
        return unknown ? truth_unknown : truth(!is_any);
      }
      case Op::previous:
        // The previous observation's values lie in the same domains; callers that narrow a
        // slot's range (the division check's boxes) do not pass expressions that read prev.
        return operand(0);
      case Op::element: {
        // The index reads binders only, whose values are set: the element is exact.
        double v = evaluator_.evaluate(id, {}, 0);
        return {v, v};
      }
    }
    return everything;
  }

 private:
  // Whether two expressions are the same tree, so that they take one value at every point
  // (expressions are pure: a slot, binder, action or prev reads the same thing in both).
  bool same_value(ExprId a, ExprId b) const {
    if (a == b) {
      return true;
    }
    const Node& x = model_.node(a);
    const Node& y = model_.node(b);
    if (x.op != y.op || x.index != y.index || x.operands.size() != y.operands.size() ||
        !(x.value == y.value)) {
      return false;
    }
    for (std::size_t k = 0; k < x.operands.size(); ++k) {
      if (!same_value(x.operands[k], y.operands[k])) {
        return false;
      }
    }
    return true;
  }
  Interval slot(SlotId s) {
    ValueRange r = slot_range_(s);
    return {static_cast<double>(r.low), static_cast<double>(r.high)};
  }

  const Model& model_;
  Evaluator evaluator_;
  SlotRangeOf slot_range_;
  ValueRange action_;
  bool strict_;
};

}  // namespace rewardc::analyzer
