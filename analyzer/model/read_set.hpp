// What an expression may read of a transition: the slots of the observation reached, the
// slots of the one before (under prev), and whether it reads the action. A superset where an
// index is computed (every slot of the sensor), so that two transitions equal on it give the
// expression the same value: what a memo of its last value (value_memo.hpp) is keyed by.
#pragma once

#include <vector>

#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

struct ReadSet {
  std::vector<SlotId> now;     // sorted, without duplicates
  std::vector<SlotId> before;  // read under prev: sorted, without duplicates
  bool action = false;
};

ReadSet read_set(const Model& model, ExprId expr);

}  // namespace rewardc::analyzer
