// A sound enclosure of a term's values when its domain is too large to enumerate: the
// model's interval arithmetic on the term's expression, its bindings and its scale.
#pragma once

#include <cstdint>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/interval.hpp"

namespace rewardc::analyzer {

// The values of `term` (its scale included) over every observation and action, with each
// slot in `pinned` at its value in `pin_values` (one per slot). May be wider than the true
// range, never narrower. `strict`: see IntervalEvaluator; a finite strict enclosure proves the
// term finite everywhere.
Interval term_interval(const Model& model, const Term& term, const std::vector<SlotId>& pinned,
                       const std::vector<std::int32_t>& pin_values, bool strict = false);

}  // namespace rewardc::analyzer
