#include "analyzer/decompose/interval.hpp"

#include <algorithm>

namespace rewardc::analyzer {

Interval term_interval(const Model& model, const Term& term, const std::vector<SlotId>& pinned,
                       const std::vector<std::int32_t>& pin_values, bool strict) {
  auto slot_range = [&](SlotId s) {
    auto i = static_cast<std::size_t>(s);
    if (std::binary_search(pinned.begin(), pinned.end(), s)) {
      return ValueRange{pin_values[i], pin_values[i]};
    }
    const Domain& d = model.slots[i].domain;
    return ValueRange{d.low, d.high};
  };
  IntervalEvaluator evaluator(model, slot_range,
                              ValueRange{0, static_cast<std::int32_t>(model.actions.size()) - 1},
                              strict);
  for (const Binding& b : term.bindings) {
    evaluator.set_binder(b.binder, b.value);
  }
  Interval value = evaluator.eval(term.expr);
  for (const ScaleStep& step : term.scale) {
    value = step.divide ? interval_detail::divide(value, {step.value, step.value})
                        : interval_detail::multiply(value, {step.value, step.value}, strict);
  }
  return value;
}

}  // namespace rewardc::analyzer
