// Judging `rewardc run`'s command line before any spec is read, so that a bad option fails at
// once as a usage error and the rest of the run works in the runtime's own terms.
#pragma once

#include <optional>
#include <string>

#include "driver/run_command.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"

namespace rewardc::driver::run_detail {

// The options once checked, in the runtime's terms.
struct Settings {
  bool fixed_world = false;
  LearnerConfig learner;
  std::optional<ArbiterKind> arbiter;  // nothing: the decomposition's recommendation
  ArbitrationStatsConfig arbitration;
  MergeConfig merge;
  bool preactivate = false;  // --preactivate, with --approximate and --merge
  bool relabel = false;      // --relabel, with --learner q or mean
};

// Why --relabel cannot go with --learner `learner` (a name as the option takes it), if it
// cannot: a relabelled transition is another state's, and Sarsa and global greedy bootstrap on
// the agent's choice in the real next state.
std::optional<std::string> relabel_learner_error(const std::string& learner);

// Everything that can be judged from the command line alone; throws UsageError.
Settings check_options(const RunOptions& options);

}  // namespace rewardc::driver::run_detail
