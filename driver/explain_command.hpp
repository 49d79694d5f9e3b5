// `rewardc explain`: one state of a trained agent, module by module, then the arbiter's
// combination and greedy choice: how a user checks what the arbitration makes of the modules.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"

namespace rewardc::driver {

struct ExplainOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string load;                         // the checkpoint; required
  std::vector<std::string> assignments;     // `--set NAME=VALUE`, every slot set once at least
  std::string arbiter;                      // empty: the decomposition's recommendation
  std::optional<std::uint64_t> max_states;  // nothing: the analyzer's default
  std::string format = "text";              // text or json
  // The approximate decomposition, as run analyzed it for an approximate agent's checkpoint.
  bool approximate = false;
  std::vector<std::string> fit_weights;
};

int run_explain(const ExplainOptions& options);

}  // namespace rewardc::driver
