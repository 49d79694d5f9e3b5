// `rewardc explain`: one state of a trained agent, module by module, then the arbiter's
// combination and greedy choice: how a user checks what the arbitration makes of the modules.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/arbiter.hpp"

namespace rewardc::driver {

struct ExplainOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string load;                      // the checkpoint; required
  std::vector<std::string> assignments;  // `--set NAME=VALUE`, every slot set once at least
  std::optional<ArbiterKind> arbiter;    // nothing: the decomposition's recommendation
  std::string format = "text";           // text or json
  // The decomposition as run analyzed it, approximate for an approximate agent's checkpoint.
  AnalysisOptions analysis;
};

int run_explain(const ExplainOptions& options);

}  // namespace rewardc::driver
