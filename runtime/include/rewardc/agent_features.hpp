// Which learning features an agent type carries (ModularAgent's second template argument). A
// feature compiled out costs neither compile time nor room in the step, and a configuration
// that asks for it is refused when the agent is built.
#pragma once

#include <optional>
#include <string>

#include "rewardc/agent_config.hpp"

namespace rewardc {

struct AgentFeatures {
  bool arbitration = true;  // AgentConfig::arbitration, the arbitration statistics
  bool merging = true;      // AgentConfig::merge; merging's judge is the statistics
};

// Every feature: what ModularAgent<Modules> carries, and the dynamic agent.
inline constexpr AgentFeatures all_features{};
// Learning and choosing only: the agent most experiments and deployments run.
inline constexpr AgentFeatures learning_only{.arbitration = false, .merging = false};

// Why `config` asks for more than `features` carry, if it does.
inline std::optional<std::string> feature_conflict(AgentFeatures features,
                                                   const AgentConfig& config) {
  if (config.merge.enabled && !features.merging) {
    return "merging (AgentConfig::merge) is compiled out of this agent type "
           "(rewardc::AgentFeatures::merging is false); use ModularAgent<Modules> for it";
  }
  if (config.arbitration.enabled && !features.arbitration) {
    return "the arbitration statistics (AgentConfig::arbitration) are compiled out of this agent "
           "type (rewardc::AgentFeatures::arbitration is false); use ModularAgent<Modules> for "
           "them";
  }
  return std::nullopt;
}

}  // namespace rewardc
