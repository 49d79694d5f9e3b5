#include "driver/run_agent.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include <fmt/format.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/observation_layout.hpp"

namespace rewardc::driver::run_detail {

std::optional<Agent> build_agent(const analyzer::Model& model,
                                 const analyzer::Decomposition& decomposition,
                                 const ObservationLayout& environment_layout,
                                 const AgentConfig& config, const std::string& spec_path,
                                 const std::string& env_name) {
  std::optional<Agent> agent;
  try {
    analyzer::DynamicModules modules(model, decomposition);
    // The environment's fault, said before the agent would refuse it; whatever else the agent
    // refuses is the spec's.
    if (auto why = layout_mismatch(modules.layout(), environment_layout)) {
      print_error(fmt::format("--env {}: the environment does not match the agent's spec: {}",
                              env_name, *why));
      return std::nullopt;
    }
    agent.emplace(std::move(modules), environment_layout, config);
  } catch (const std::invalid_argument& e) {
    print_error(fmt::format("{}: {}", spec_path == "-" ? "<stdin>" : spec_path, e.what()));
  }
  return agent;
}

bool load_agent(Agent& agent, const std::string& path, const analyzer::Model& model,
                const analyzer::Decomposition& decomposition) {
  try {
    load_checkpoint(agent, path, analyzer::fingerprint(model, decomposition));
  } catch (const CheckpointError& e) {
    print_error(e.what());
    return false;
  }
  return true;
}

}  // namespace rewardc::driver::run_detail
