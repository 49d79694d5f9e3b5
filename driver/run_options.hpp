// `rewardc run`'s options as the command line gives them, and their judgement before any spec
// is read, so that a bad option fails at once as a usage error in the command line's words.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/model/resolve.hpp"
#include "driver/agent_settings.hpp"

namespace rewardc::driver {

struct RunOptions {
  std::string spec;
  std::vector<analyzer::ConstOverride> defines;
  std::string env;              // gridworld, sid or fruit
  std::int64_t steps = 100000;  // training steps in this run, 1 .. max_steps
  // fixed: every episode resets the environment with the seed itself (the same grid-world
  // goals and start); random: every episode with a seed of its own. Empty: fixed for the
  // grid world, whose spec senses no goal position, random for the others.
  std::string world;
  std::int64_t step_cap = 0;        // per episode; 0: the environment's own
  std::int64_t eval_episodes = 10;  // greedy episodes before and after training; 0: none
  std::string save;                 // checkpoint written at the end; empty: none
  std::string load;                 // checkpoint read before training; empty: none
  std::string format = "text";      // text or json
  std::string output = "-";         // where the summary goes
  bool progress = true;             // a progress line, only when stderr is a terminal
  AgentSettings agent;              // --seed is the agent's and the environment's
};

// How the command line names a setting: `--max-merged-states`, `--merge auto`.
extern const Spelling command_line_spelling;

// Throws UsageError with the settings' first error, in the command line's words.
void check_agent_settings(const AgentSettings& settings);

namespace run_detail {

// Everything that can be judged from the command line alone; throws UsageError. Whether every
// episode is in the world of the seed (--world, else fixed for the grid world).
bool check_options(const RunOptions& options);

}  // namespace run_detail

}  // namespace rewardc::driver
