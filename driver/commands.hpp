// The subcommands of `rewardc`, each a function from its parsed options to an exit status.
#pragma once

#include <string>
#include <vector>

#include "analyzer/resolve.hpp"

namespace rewardc::driver {

struct CheckOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
};

struct EvalOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::vector<std::string> assignments;  // `NAME=VALUE`, `NAME[i][j]=VALUE`
  std::string action;                    // empty: the first action
  std::string format = "text";
};

int run_check(const CheckOptions& options);
int run_eval(const EvalOptions& options);

}  // namespace rewardc::driver
