// Interval arithmetic over the expression IR: a sound enclosure of a term's values when its
// domain is too large to enumerate.
#pragma once

#include <vector>

#include "analyzer/decompose/decomposition.hpp"

namespace rewardc::analyzer {

struct Interval {
  double low = 0;
  double high = 0;
};

// The values of `term` (its scale included) over every observation and action, with the
// slots in `pinned` at their lowest values. May be wider than the true range, never narrower.
Interval term_interval(const Model& model, const Term& term, const std::vector<SlotId>& pinned);

}  // namespace rewardc::analyzer
