// `rewardc run`: trains the dynamic agent of a spec on a built-in environment and prints a
// learning summary, with checkpoints to continue a run later.
#pragma once

#include "driver/run_options.hpp"

namespace rewardc::driver {

int run_run(const RunOptions& options);

}  // namespace rewardc::driver
