// The updates one episode made, kept for replay (AgentConfig::replay): what Core::learn
// records and Core::end_episode learns again. One log per episode context, allocated once.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace rewardc::modular {

// One update a module made in the episode, as its replay makes it again: the table (group)
// and the entry it changed, the reward it learned (with the objective's payments, as it was
// computed), and the entry of the row it bootstrapped on, or -1 where its episode ended.
// Entries, not pointers: a checkpoint loaded between the update and the replay may replace
// the tables' storage.
struct ReplayEntry {
  std::uint64_t at = 0;
  std::int64_t next_row = -1;
  double reward = 0;
  std::int32_t group = 0;
};
// AgentConfig::max_replay_capacity's message counts 32 bytes an update.
static_assert(sizeof(ReplayEntry) == 32);

class ReplayLog {
 public:
  ReplayLog() = default;
  // Room for `capacity` updates, and at least for one step's: `step_bound`, the most one step
  // can add (full() is asked before each step).
  ReplayLog(std::size_t capacity, std::size_t step_bound)
      : entries_(std::max(capacity, step_bound)), step_bound_(step_bound) {}

  // An empty log as large as this one, for another episode context.
  ReplayLog fresh() const { return ReplayLog(entries_.size(), step_bound_); }

  bool empty() const { return count_ == 0; }
  // Whether the next step's updates might not fit.
  bool full() const { return count_ + step_bound_ > entries_.size(); }
  void keep(const ReplayEntry& e) { entries_[count_++] = e; }
  // Forgets what is kept (a checkpoint load replaced the tables it was made on).
  void clear() { count_ = 0; }

  // learn(entry) for every update kept, `passes` times, each pass from the last to the first,
  // so that a reward reached late in the episode reaches its first states in one pass; then
  // the log is empty.
  template <class Learn>
  void replay(std::int32_t passes, Learn&& learn) {
    for (std::int32_t pass = 0; pass < passes; ++pass) {
      for (std::size_t k = count_; k-- > 0;) {
        learn(entries_[k]);
      }
    }
    count_ = 0;
  }

  // Exchanges the kept updates with another context's: the buffers swap, nothing is copied.
  void swap(ReplayLog& other) noexcept {
    entries_.swap(other.entries_);
    std::swap(count_, other.count_);
    std::swap(step_bound_, other.step_bound_);
  }

 private:
  std::vector<ReplayEntry> entries_;
  std::size_t count_ = 0;
  std::size_t step_bound_ = 0;
};

}  // namespace rewardc::modular
