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

TrainingRecord training_record(const AgentConfig& config, const Analyzed& analyzed) {
  TrainingRecord record = rewardc::training_record(config);
  record.approximate = analyzed.decomposition.approximation.enabled;
  // The spec's own reward, which the fitted model of an approximate agent approximates.
  record.reward_fingerprint = analyzer::reward_fingerprint(analyzed.spec.model);
  return record;
}

LoadOutcome load_checkpoint_into(Agent& agent, const std::string& path, const Analyzed& analyzed,
                                 const ApproximateSpelling& spelling) {
  const std::uint64_t fingerprint =
      analyzer::fingerprint(analyzed.agent_model(), analyzed.decomposition);
  LoadOutcome outcome;
  try {
    outcome.info = load_checkpoint(agent, path, fingerprint);
  } catch (const CheckpointError& e) {
    outcome.error = e.what();
    // An approximate agent's tables are another spec's to the exact one, and the other way
    // round: where the file says which it was, the refusal says how to load it.
    try {
      const CheckpointInfo info = read_checkpoint_info(path);
      const bool approximate = analyzed.decomposition.approximation.enabled;
      if (info.fingerprint != fingerprint && info.training && info.training->approximate &&
          *info.training->approximate != approximate) {
        outcome.error += fmt::format("; it was trained on the {} decomposition: load it {}",
                                     approximate ? "exact" : "approximate",
                                     approximate ? spelling.off : spelling.on);
      }
    } catch (const CheckpointError&) {
      // The load's own error says what is wrong with the file.
    }
  }
  return outcome;
}

std::vector<std::string> training_warnings(const std::string& path, const CheckpointInfo& info,
                                           const TrainingRecord& current, std::string_view who,
                                           const ApproximateSpelling& spelling) {
  std::vector<std::string> out;
  if (!info.training) {
    out.push_back(fmt::format(
        "checkpoint '{}' is format version {}, which does not record how it was trained: its "
        "settings and reward are not compared with {}'s",
        path, info.version, who));
    return out;
  }
  for (const TrainingDifference& d : training_differences(*info.training, current)) {
    if (d.setting == "reward") {
      out.push_back(fmt::format(
          "checkpoint '{}' was trained for another reward (reward fingerprint {}, {}'s is {}): "
          "its values were learned for that reward, and {} continues from them",
          path, d.recorded, who, d.current, who));
    } else if (d.setting == "approximate") {
      const bool was = *info.training->approximate;
      out.push_back(fmt::format(
          "checkpoint '{}' was trained on the {} decomposition ({}), {} uses the {} one", path,
          was ? "approximate" : "exact", was ? spelling.on : spelling.off, who,
          was ? "exact" : "approximate"));
    } else {
      out.push_back(fmt::format("checkpoint '{}' was trained with {} {}, {} uses {}", path,
                                d.setting, d.recorded, who, d.current));
    }
  }
  return out;
}

bool load_agent(Agent& agent, const std::string& path, const Analyzed& analyzed,
                const TrainingRecord& current) {
  const LoadOutcome outcome = load_checkpoint_into(agent, path, analyzed, command_line_approximate);
  if (!outcome.info) {
    print_error(outcome.error);
    return false;
  }
  for (const std::string& warning :
       training_warnings(path, *outcome.info, current, "this run", command_line_approximate)) {
    print_warning(warning);
  }
  return true;
}

}  // namespace rewardc::driver::run_detail
