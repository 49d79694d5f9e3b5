// Judging `rewardc run`'s command line before any spec is read, so that a bad option fails at
// once as a usage error and the rest of the run works in the runtime's own terms.
#pragma once

#include <optional>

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
};

// Everything that can be judged from the command line alone; throws UsageError.
Settings check_options(const RunOptions& options);

}  // namespace rewardc::driver::run_detail
