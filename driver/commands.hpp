// The subcommands of `rewardc`, each a function from its parsed options to an exit status.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/learner.hpp"

namespace rewardc::driver {

struct CheckOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
};

struct EvalOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::vector<std::string> assignments;  // `NAME=VALUE`, `NAME[i][j]=VALUE`
  // The same for the observation before the transition (prev, became), which starts as the
  // one the assignments give: without --prev the observation has no predecessor.
  std::vector<std::string> previous;
  std::string action;  // empty: the first action
  std::string format = "text";
};

struct AnalyzeOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string format = "text";
  std::string output = "-";
  AnalysisOptions analysis;
};

struct CompileOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string output;      // required; `-` for stdout
  std::string name_space;  // empty: the task's name
  LearnerKind learner = LearnerKind::q_learning;
  bool relabel = false;  // the default configuration relabels
  std::int32_t replay = 0;  // the default configuration's replay passes
  AnalysisOptions analysis;
};

int run_check(const CheckOptions& options);
int run_eval(const EvalOptions& options);
int run_analyze(const AnalyzeOptions& options);
int run_compile(const CompileOptions& options);

}  // namespace rewardc::driver
