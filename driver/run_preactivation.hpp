// `rewardc run --preactivate`: the agent started with the approximate decomposition's residual
// pairs merged where the residual is not zero, and the record of it for the summary.
#pragma once

#include "analyzer/decompose/decomposition.hpp"
#include "driver/run_summary.hpp"
#include "driver/run_training.hpp"

namespace rewardc::driver::run_detail {

// Pre-activates every residual pair whose merged states fit what --max-merged-states leaves
// (docs/merging.md, "Pre-activation"), between episodes, before training. The record: the
// merged modules and states pre-activated, and per pair its modules, states and whether it was
// applied or why it was skipped. Throws std::invalid_argument for a region that does not fit
// the agent (a decomposition's fault).
Json preactivate_agent(Agent& agent, const analyzer::Decomposition& decomposition);

}  // namespace rewardc::driver::run_detail
