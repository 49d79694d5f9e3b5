// Module merging (Karlsson 1994, section 6): the settings, and what the agent records of each
// merged module it creates. ModularAgent does the merging; docs/merging.md has the design.
#pragma once

#include <compare>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace rewardc {

struct MergeConfig {
  bool enabled = false;
  // Marked states over all merged modules together: the memory bound of the sparse tables.
  // A mark that would pass it is refused and counted (MergeStats::refused_marks).
  std::uint64_t max_merged_states = 1'000'000;
  // Whether a merged module's region grows along the transitions it decides: from a state
  // where it is active to an unmarked one where both its constituents still learn, that state
  // is marked too (docs/merging.md, "Growing"). Off: only the states detection judged.
  bool grow = true;

  void validate() const {
    if (enabled && max_merged_states == 0) {
      throw std::invalid_argument("merging needs a bound on merged states of at least 1");
    }
    if (max_merged_states > 4'000'000'000ULL) {
      throw std::invalid_argument("at most 4,000,000,000 merged states, not " +
                                  std::to_string(max_merged_states));
    }
  }
};

// What marked a state: detection, growth, or pre-activation before training.
enum class MergeTrigger : std::uint32_t {
  loss = 0,      // the arbiter's choice lost more than the loss threshold (arbitration_loss)
  surprise = 1,  // a penalty that the deciding modules did not foresee
  growth = 2,    // the merged module, active, led there (MergeConfig::grow)
  // An approximate decomposition's residual is not zero there: known before training, so
  // pre-activated (ModularAgent::preactivate; docs/merging.md, "Pre-activation").
  residual = 3,
};

inline const char* merge_trigger_name(MergeTrigger t) {
  switch (t) {
    case MergeTrigger::loss:
      return "loss";
    case MergeTrigger::surprise:
      return "surprise";
    case MergeTrigger::residual:
      return "residual";
    default:
      return "growth";
  }
}

// One merged module: two base modules (k, in module order, first < second) whose union state
// it learns in the states detection marked.
struct MergedModule {
  std::uint32_t first = 0;
  std::uint32_t second = 0;
  std::uint64_t created_step = 0;  // the agent step whose judgement created it
  MergeTrigger trigger = MergeTrigger::loss;
  // That judgement's: the relative loss, the penalty's reward, or the residual's largest |value|.
  double discrepancy = 0;
  std::uint64_t marks = 0;           // its marked (active) states
  std::uint64_t loss_marks = 0;      // of which marked by a loss
  std::uint64_t surprise_marks = 0;  // by a surprise
  std::uint64_t growth_marks = 0;    // by growth
  std::uint64_t residual_marks = 0;  // and pre-activated where a residual is not zero

  std::uint64_t trigger_marks() const {
    return loss_marks + surprise_marks + growth_marks + residual_marks;
  }

  friend bool operator==(const MergedModule&, const MergedModule&) = default;
};

// A merged module's state: its first constituent's state (the lower module number), then its
// second's, as SparseQTable keys it (MergedKey).
struct MergedPairState {
  std::uint64_t first = 0;
  std::uint64_t second = 0;

  friend bool operator==(const MergedPairState&, const MergedPairState&) = default;
  friend auto operator<=>(const MergedPairState&, const MergedPairState&) = default;
};

struct MergeStats {
  std::uint64_t refused_marks = 0;  // marks the bound on merged states stopped
  std::uint64_t first_refused_step = 0;
  std::uint64_t decided_steps = 0;  // steps where a merged module voted in the arbiter

  friend bool operator==(const MergeStats&, const MergeStats&) = default;
};

}  // namespace rewardc
