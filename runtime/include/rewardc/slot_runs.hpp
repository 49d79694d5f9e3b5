// A sorted set of observation slots, as runs of consecutive ones (a sensor's elements), with
// the one question a memo of a function of those slots asks: do they hold what they held?
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>

namespace rewardc {

class SlotRuns {
 public:
  SlotRuns() = default;
  explicit SlotRuns(std::span<const std::int32_t> sorted_slots) {
    for (std::size_t k = 0; k < sorted_slots.size();) {
      std::size_t end = k + 1;
      while (end < sorted_slots.size() && sorted_slots[end] == sorted_slots[end - 1] + 1) {
        ++end;
      }
      runs_.push_back({static_cast<std::size_t>(sorted_slots[k]), end - k});
      k = end;
    }
    size_ = sorted_slots.size();
  }

  std::size_t size() const { return size_; }

  // Whether key (size() values, the slots in order) holds obs's values at the slots; it holds
  // them afterwards either way. A run at a time, as bytes: memcmp beat a loop over the values
  // (3.83 M lockstep fruit steps a second against 3.63 M, bench/python_bench.py's vector path).
  bool refresh(std::int32_t* key, std::span<const std::int32_t> obs) const {
    bool same = true;
    for (const Run& run : runs_) {
      const std::int32_t* from = obs.data() + run.slot;
      const std::size_t bytes = run.count * sizeof(std::int32_t);
      if (std::memcmp(key, from, bytes) != 0) {
        same = false;
        std::memcpy(key, from, bytes);
      }
      key += run.count;
    }
    return same;
  }

 private:
  struct Run {
    std::size_t slot = 0;
    std::size_t count = 0;
  };
  std::vector<Run> runs_;
  std::size_t size_ = 0;
};

}  // namespace rewardc
