// The differential agents: each spec compiled by `rewardc compile` into its own namespace, as
// the generated translation unit lists them.
#pragma once

#include <cstdint>
#include <span>

#include <rewardc/module_set.hpp>

namespace rewardc::testing {

struct DifferentialAgent {
  const char* spec;  // the spec's path, absolute
  double (*reward)(const std::int32_t* obs, int action);
  double (*module_reward)(int k, const std::int32_t* obs, int action);
  std::int32_t module_count;
  std::int32_t slot_count;
  std::int32_t action_count;
  RewardRange (*module_reward_range)(int k);
};

// The examples first, then the random specs in seed order.
std::span<const DifferentialAgent> differential_agents();

}  // namespace rewardc::testing
