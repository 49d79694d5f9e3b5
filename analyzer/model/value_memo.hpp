// The last value of one expression along a sequence of transitions, kept with the values it
// read (read_set.hpp): a transition that reads the same values gets that value back, bit for
// bit, without running the program. It pays where those values seldom change from one step to
// the next (a reward over latched flags, an end condition), and costs one compare a slot read
// where they do not.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "analyzer/model/read_set.hpp"
#include "rewardc/slot_runs.hpp"

namespace rewardc::analyzer {

class ValueMemo {
 public:
  explicit ValueMemo(const ReadSet& reads)
      : now_(reads.now),
        before_(reads.before),
        action_(reads.action),
        key_(now_.size() + before_.size(), 0) {}

  // compute() is the expression's value on (observation, previous, action); previous empty
  // reads observation itself, as Evaluator::evaluate does.
  template <class Compute>
  double get(std::span<const std::int32_t> observation, std::span<const std::int32_t> previous,
             std::int32_t action, Compute&& compute) {
    const std::span<const std::int32_t> before = previous.empty() ? observation : previous;
    // Both parts are refreshed whatever the first says: on a miss the whole key is new.
    const bool same_now = now_.refresh(key_.data(), observation);
    const bool same_before = before_.refresh(key_.data() + now_.size(), before);
    const bool same_action = !action_ || action == action_value_;
    action_value_ = action;
    if (!(known_ && same_now && same_before && same_action)) {
      value_ = compute();
      known_ = true;
    }
    return value_;
  }

 private:
  SlotRuns now_;
  SlotRuns before_;
  bool action_ = false;
  std::vector<std::int32_t> key_;  // the values at now_'s slots, then at before_'s
  std::int32_t action_value_ = 0;
  double value_ = 0;
  bool known_ = false;
};

}  // namespace rewardc::analyzer
