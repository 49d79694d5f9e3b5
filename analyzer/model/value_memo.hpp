// The last value of one expression along a sequence of transitions, kept with the values it
// read (read_set.hpp): a transition that reads the same values gets that value back, bit for
// bit, without running the program. It pays where those values seldom change from one step to
// the next (a reward over latched flags, an end condition), and costs one compare a slot read
// where they do not.
#pragma once

#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

#include "analyzer/model/read_set.hpp"

namespace rewardc::analyzer {

class ValueMemo {
 public:
  explicit ValueMemo(const ReadSet& reads) : action_(reads.action) {
    add_runs(reads.now, false);
    add_runs(reads.before, true);
    key_.assign(size_ + 1, 0);
  }

  // compute() is the expression's value on (observation, previous, action); previous empty
  // reads observation itself, as Evaluator::evaluate does.
  template <class Compute>
  double get(std::span<const std::int32_t> observation, std::span<const std::int32_t> previous,
             std::int32_t action, Compute&& compute) {
    const std::span<const std::int32_t> before = previous.empty() ? observation : previous;
    bool same = known_ && (!action_ || key_[size_] == action);
    for (const Run& run : runs_) {
      const std::int32_t* from = (run.before ? before : observation).data() + run.slot;
      std::int32_t* key = key_.data() + run.key;
      const std::size_t bytes = run.count * sizeof(std::int32_t);
      // Slots are runs of consecutive ones (a sensor's elements): compared and copied whole.
      if (!same || std::memcmp(key, from, bytes) != 0) {
        same = false;
        std::memcpy(key, from, bytes);
      }
    }
    if (!same) {
      key_[size_] = action;
      value_ = compute();
      known_ = true;
    }
    return value_;
  }

 private:
  struct Run {
    std::size_t slot = 0;
    std::size_t count = 0;
    std::size_t key = 0;
    bool before = false;
  };

  void add_runs(const std::vector<SlotId>& slots, bool before) {
    for (std::size_t k = 0; k < slots.size();) {
      std::size_t end = k + 1;
      while (end < slots.size() && slots[end] == slots[end - 1] + 1) {
        ++end;
      }
      runs_.push_back({static_cast<std::size_t>(slots[k]), end - k, size_, before});
      size_ += end - k;
      k = end;
    }
  }

  std::vector<Run> runs_;
  std::size_t size_ = 0;
  bool action_ = false;
  std::vector<std::int32_t> key_;  // the runs' values, then the action
  double value_ = 0;
  bool known_ = false;
};

}  // namespace rewardc::analyzer
