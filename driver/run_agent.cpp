#include "driver/run_agent.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/checkpoint.hpp"

namespace rewardc::driver::run_detail {

ArbiterKind recommended_arbiter(const analyzer::Decomposition& decomposition) {
  return *parse_arbiter(analyzer::arbiter_name(decomposition.arbiter));
}

AgentConfig agent_config(const Settings& settings, const analyzer::Decomposition& decomposition,
                         double epsilon, std::uint64_t seed) {
  AgentConfig config;
  config.arbiter = settings.arbiter.value_or(recommended_arbiter(decomposition));
  config.learner = settings.learner;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(epsilon));
  config.seed = seed;
  config.stream = agent_stream;
  config.arbitration = settings.arbitration;
  config.merge = settings.merge;
  config.relabel = settings.relabel;
  return config;
}

std::optional<std::string> relabel_refusal(const analyzer::Decomposition& decomposition) {
  std::vector<std::string> reasons;
  std::vector<std::int32_t> families;
  for (const analyzer::Module& m : decomposition.modules) {
    if (m.relabel_slot >= 0) {
      return std::nullopt;
    }
    if (m.relabel_refusal.empty()) {
      continue;
    }
    // A family's members refuse for one reason: said once, under the family's name.
    if (m.family >= 0) {
      if (std::find(families.begin(), families.end(), m.family) != families.end()) {
        continue;
      }
      families.push_back(m.family);
    }
    const std::string& name =
        m.family >= 0 ? decomposition.families[static_cast<std::size_t>(m.family)].name : m.name;
    reasons.push_back(fmt::format("{}: {}{}", name, m.relabel_refusal,
                                  m.family >= 0 ? ", and likewise for the other members" : ""));
  }
  if (reasons.empty()) {
    return std::string(
        "no module sees a static sensor, so there is nothing to relabel (a sensor constant "
        "within an episode is declared 'static': docs/language.md)");
  }
  return fmt::format("no module can relabel its static sensor ({})", fmt::join(reasons, "; "));
}

std::optional<Agent> build_agent(const analyzer::Model& model,
                                 const analyzer::Decomposition& decomposition,
                                 const ObservationLayout& environment_layout,
                                 const AgentConfig& config, const std::string& spec_path,
                                 const std::string& env_name) {
  std::optional<Agent> agent;
  try {
    agent.emplace(analyzer::DynamicModules(model, decomposition), environment_layout, config);
  } catch (const std::invalid_argument& e) {
    // A layout mismatch is the environment's fault; anything else is the spec's.
    const std::string what = e.what();
    const bool mismatch = what.rfind("the environment", 0) == 0;
    const bool merging = what.rfind("merging needs", 0) == 0;
    print_error(mismatch ? fmt::format("--env {}: {}", env_name, what)
                : merging
                    ? fmt::format("--merge {}: {}", config.merge.grow ? "auto" : "detected", what)
                    : fmt::format("{}: {}", spec_path == "-" ? "<stdin>" : spec_path, what));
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
