// The shipped example specs by path, as the command-line tests pass them to `rewardc`.
#pragma once

#include <string>

#include "tests/support/run_command.hpp"

namespace rewardc::testing::examples {

inline const std::string gridworld = source_path("examples/gridworld_latched.rwd");
inline const std::string sid = source_path("examples/sid.rwd");
inline const std::string sid_passing = source_path("examples/sid_passing.rwd");
inline const std::string fruit = source_path("examples/fruit.rwd");

}  // namespace rewardc::testing::examples
