// `rewardc run`: trains the dynamic agent of a spec on a built-in environment and prints a
// learning summary, with checkpoints to continue a run later.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"
#include "rewardc/arbitration_stats.hpp"

namespace rewardc::driver {

struct RunOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string env;              // gridworld, sid or fruit
  std::int64_t steps = 100000;  // training steps in this run, 1 .. max_steps
  std::string arbiter;          // empty: the decomposition's recommendation
  std::string learner = "q";    // q, sarsa, global_greedy or mean
  std::string alpha = "0.1";    // a step size in (0, 1], or 1/n for 1 / visits
  double gamma = 0.9;           // in [0, 1]
  double epsilon = 0.1;         // epsilon-greedy exploration, constant, in [0, 1]
  std::uint64_t seed = 0;
  // fixed: every episode resets the environment with the seed itself (the same grid-world
  // goals and start); random: every episode with a seed of its own. Empty: fixed for the
  // grid world, whose spec senses no goal position, random for the others.
  std::string world;
  std::int64_t step_cap = 0;                // per episode; 0: the environment's own
  std::int64_t eval_episodes = 10;          // greedy episodes before and after training; 0: none
  std::string save;                         // checkpoint written at the end; empty: none
  std::optional<std::uint64_t> max_states;  // nothing: the analyzer's default
  std::string load;                         // checkpoint read before training; empty: none
  std::string format = "text";              // text or json
  std::string output = "-";                 // where the summary goes
  bool progress = true;                     // a progress line, only when stderr is a terminal
  // Detection (docs/merging.md): the arbitration loss and reward surprises, measured while
  // training; the thresholds are fractions in [0, 1] of the scales the analysis's reward
  // ranges give, the warm-up agent steps (0 .. max_steps). The defaults are the runtime's,
  // which the option help and docs/run.md quote.
  bool arbitration_stats = false;
  double relevance = ArbitrationStatsConfig{}.relevance;
  double loss_threshold = ArbitrationStatsConfig{}.loss_threshold;
  double surprise_threshold = ArbitrationStatsConfig{}.surprise_threshold;
  std::int64_t warmup = std::int64_t(ArbitrationStatsConfig{}.warmup);
  // Which of those four options the command line gave (they need --arbitration-stats or
  // --merge auto).
  std::vector<std::string> detection_options_given;
  // Merging (docs/merging.md): off, or auto (merge where detection marks a state; turns the
  // arbitration statistics on); the bound on merged states over all merged modules.
  std::string merge = "off";
  std::optional<std::uint64_t> max_merged_states;
  // The approximate decomposition (docs/report.md), and the weights of its fit.
  bool approximate = false;
  std::vector<std::string> fit_weights;
  // With --approximate and --merge: start with the merged modules of the residual pairs
  // already active where the residual is not zero (docs/merging.md, "Pre-activation").
  bool preactivate = false;
  // Each module that can relabel its static sensor learns from every transition as if the
  // sensor had each of its other values (docs/run.md, "Relabelled learning").
  bool relabel = false;
};

int run_run(const RunOptions& options);

}  // namespace rewardc::driver
