// Sensor indices are checked for every value of the sum binders they use, so that an index
// out of range or not an integer is an error at compile time rather than a bad read.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

void Resolver::collect_binders(ExprId id, std::vector<std::int32_t>& binders) const {
  if ((reads(id) & reads_binder) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  if (n.op == Op::binder) {
    if (std::find(binders.begin(), binders.end(), n.index) == binders.end()) {
      binders.push_back(n.index);
    }
    return;
  }
  if (binds_binder(n.op)) {
    // The sum's own binder is bound inside it: only the others are free.
    std::vector<std::int32_t> inner;
    collect_binders(n.operands[0], inner);
    for (std::int32_t b : inner) {
      if (b != n.index && std::find(binders.begin(), binders.end(), b) == binders.end()) {
        binders.push_back(b);
      }
    }
    return;
  }
  for (ExprId operand : n.operands) {
    collect_binders(operand, binders);
  }
}

std::string Resolver::describe_binders(const std::vector<std::int32_t>& binders,
                                       const std::vector<std::int32_t>& values) const {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < binders.size(); ++i) {
    parts.push_back(fmt::format(
        "{} = {}", model_.binders[static_cast<std::size_t>(binders[i])].name, values[i]));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

// Checks an index for every value of the binders it uses: integer and inside the dimension.
bool Resolver::check_index_ranges(ExprId index, Span span, std::int32_t sensor_id,
                                  std::size_t dimension) {
  const Sensor& sensor = model_.sensors[static_cast<std::size_t>(sensor_id)];
  const Dimension& dim = sensor.dimensions[dimension];
  return check_index_ranges(index, span, sensor.name, dim.low, dim.high);
}

bool Resolver::check_index_ranges(ExprId index, Span span, const std::string& name,
                                  std::int64_t low, std::int64_t high) {
  if (!is_numeric(type_of(index))) {
    diagnostics_.error(
        span, fmt::format("an index must be a number, not {}", model_.type_name(type_of(index))));
    return false;
  }
  // An index that divides by zero would otherwise be reported as the index 'nan'.
  if (!check_divisions(index)) {
    return false;
  }
  std::vector<std::int32_t> binders;
  collect_binders(index, binders);
  std::int64_t combinations = 1;
  for (std::int32_t b : binders) {
    const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
    combinations *= std::max<std::int64_t>(0, std::int64_t{binder.high} - binder.low + 1);
    if (combinations > max_index_checks) {
      diagnostics_.error(span, fmt::format("this index would have to be checked for more than "
                                           "{} binder values; use smaller sum ranges",
                                           max_index_checks));
      return false;
    }
  }
  if (combinations == 0) {
    return true;
  }
  if (work(index) > max_evaluation_work / combinations) {
    diagnostics_.error(span, fmt::format("this index would take more than {} operations to check "
                                         "for every binder value; simplify it",
                                         max_evaluation_work));
    return false;
  }
  Evaluator evaluator(model_);
  std::vector<std::int32_t> values(binders.size());
  for (std::size_t i = 0; i < binders.size(); ++i) {
    values[i] = model_.binders[static_cast<std::size_t>(binders[i])].low;
  }
  for (std::int64_t k = 0; k < combinations; ++k) {
    for (std::size_t i = 0; i < binders.size(); ++i) {
      evaluator.set_binder(binders[i], values[i]);
    }
    double value = evaluator.evaluate(index, {}, 0);
    std::string when = binders.empty() ? "" : " when " + describe_binders(binders, values);
    if (value != std::floor(value)) {
      diagnostics_.error(span,
                         fmt::format("index of '{}' is {}, not an integer{}", name, value, when));
      return false;
    }
    if (value < static_cast<double>(low) || value > static_cast<double>(high)) {
      diagnostics_.error(span, fmt::format("index {} is out of range {} .. {} of '{}'{}",
                                           format_number(value), low, high, name, when));
      return false;
    }
    step_counter(
        binders.size(), [&](std::size_t i) -> std::int32_t& { return values[i]; },
        [&](std::size_t i) {
          const Binder& binder = model_.binders[static_cast<std::size_t>(binders[i])];
          return std::pair{binder.low, binder.high};
        });
  }
  return true;
}

}  // namespace rewardc::analyzer::resolver_detail
