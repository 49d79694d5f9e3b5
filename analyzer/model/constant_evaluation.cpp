// Const values, domain bounds, array sizes and sum ranges are computed while resolving, so
// that the Model holds plain numbers and every later bound is known.
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

std::optional<double> Resolver::evaluate_constant(ExprId id) {
  Evaluator evaluator(model_);
  double value = evaluator.evaluate(id, {}, 0);
  return value;
}

std::optional<double> Resolver::constant_value(const ast::Expr& expr, const char* what) {
  ExprId id = resolve(expr, Place::constant);
  if (id == no_expr || !check_depth(id)) {
    return std::nullopt;
  }
  if (!is_numeric(type_of(id))) {
    diagnostics_.error(span_of(expr), fmt::format("{} must be a number, not {}", what,
                                                  model_.type_name(type_of(id))));
    return std::nullopt;
  }
  if (work(id) > max_evaluation_work) {
    diagnostics_.error(span_of(expr), fmt::format("{} would take more than {} operations to "
                                                  "compute; use smaller sums",
                                                  what, max_evaluation_work));
    return std::nullopt;
  }
  if (!check_divisions(id)) {
    return std::nullopt;
  }
  double value = *evaluate_constant(id);
  if (!std::isfinite(value)) {
    diagnostics_.error(span_of(expr), fmt::format("{} is not a finite number", what));
    return std::nullopt;
  }
  return value;
}

std::optional<std::int32_t> Resolver::constant_integer(const ast::Expr& expr, const char* what) {
  std::optional<double> value = constant_value(expr, what);
  if (!value) {
    return std::nullopt;
  }
  if (*value != std::floor(*value)) {
    diagnostics_.error(span_of(expr),
                       fmt::format("{} must be an integer, but it is {}", what, *value));
    return std::nullopt;
  }
  if (*value < std::numeric_limits<std::int32_t>::min() ||
      *value > std::numeric_limits<std::int32_t>::max()) {
    diagnostics_.error(span_of(expr),
                       fmt::format("{} is {}, outside the 32-bit range of sensor values", what,
                                   format_number(*value)));
    return std::nullopt;
  }
  return static_cast<std::int32_t>(*value);
}

}  // namespace rewardc::analyzer::resolver_detail
