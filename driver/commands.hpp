// The subcommands of `rewardc`, each a function from its parsed options to an exit status.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"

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

struct AnalyzeOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string format = "text";
  std::string output = "-";
  std::string arbiter;                      // empty: the recommendation
  std::optional<std::uint64_t> max_states;  // nothing: the analyzer's default
  std::uint64_t seed = 0;
  bool approximate = false;              // the approximate decomposition (docs/approximate.md)
  std::vector<std::string> fit_weights;  // `W:NAME=VALUE,...`, with approximate only
};

struct CompileOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string output;      // required; `-` for stdout
  std::string name_space;  // empty: the task's name
  std::string arbiter;     // empty: the recommendation
  std::string learner = "q";
  std::optional<std::uint64_t> max_states;  // nothing: the analyzer's default
  std::uint64_t seed = 0;                   // of the analysis
  bool approximate = false;
  std::vector<std::string> fit_weights;
  bool relabel = false;  // the default configuration relabels
};

int run_check(const CheckOptions& options);
int run_eval(const EvalOptions& options);
int run_analyze(const AnalyzeOptions& options);
int run_compile(const CompileOptions& options);

}  // namespace rewardc::driver
