// The agent glue: `Task` (what the runtime asks of the task), the `Modules` and `Agent` types,
// default_config() and make_agent().
#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

namespace {

const char* arbiter_kind(analyzer::Arbiter arbiter) {
  switch (arbiter) {
    case analyzer::Arbiter::nearest_neighbor:
      return "nearest_neighbor";
    case analyzer::Arbiter::greatest_mass:
      return "greatest_mass";
    case analyzer::Arbiter::min_worst_loss:
      return "min_worst_loss";
  }
  return "greatest_mass";
}

// The enumerators' C++ spelling, which the user-facing names (learner_names) are not.
const char* learner_kind(LearnerKind learner) {
  switch (learner) {
    case LearnerKind::q_learning:
      return "q_learning";
    case LearnerKind::sarsa:
      return "sarsa";
    case LearnerKind::global_greedy:
      return "global_greedy";
    case LearnerKind::mean:
      return "mean";
  }
  return "q_learning";
}

// The spec's `terminates` for the agent to check every transition against; nothing without
// the declaration, so that the agent's step is what it was without one.
std::string termination_code(HeaderContext& h) {
  using analyzer::Model;
  if (h.model.termination_kind == Model::Termination::undeclared) {
    return "";
  }
  const bool when = h.model.termination_kind == Model::Termination::when;
  return fmt::format(
      "// When an episode ends: {}. The agent checks every transition against it\n"
      "// it (rewardc/module_set.hpp).\n"
      "inline bool terminates([[maybe_unused]] const std::int32_t* obs) {{\n"
      "  return {};\n}}\n"
      "inline constexpr std::array<std::int32_t, {}> termination_slots = {{{}}};\n\n",
      when ? "the spec's 'terminates when'" : "never ('terminates never')",
      when ? "static_cast<bool>(" + h.emitter.expression(h.model.termination) + ")" : "false",
      h.model.termination_slots.size(), fmt::join(h.model.termination_slots, ", "));
}

}  // namespace

void write_agent_glue(HeaderContext& h, const std::vector<ModuleGroup>& groups, std::string& out) {
  const std::string termination = termination_code(h);
  out += termination;
  std::string payer;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    if (h.d.constant_payer >= 0 && groups[g].first == std::size_t(h.d.constant_payer)) {
      payer = fmt::format(
          "  // The one group paid the constant terms: module '{}', which sees the episode's "
          "end.\n"
          "  static constexpr std::int32_t constant_payer = {};\n",
          h.d.modules[std::size_t(h.d.constant_payer)].name, g);
    }
  }
  const char* kind =
      h.model.termination_kind == analyzer::Model::Termination::when ? "when" : "never";
  out += fmt::format(
      "struct Task {{\n"
      "  static constexpr std::int32_t action_count = {0}::action_count;\n"
      "  static rewardc::ObservationLayout layout() {{ return {0}::layout(); }}\n"
      "  // How the agent pays the constant terms: rewardc/modular/objective_payments.hpp.\n"
      "  static constexpr double constant_offset = {0}::constant_offset;\n{2}{1}"
      "}};\n\n",
      h.ns,
      termination.empty()
          ? std::string()
          : fmt::format(
                "  static constexpr rewardc::TerminationKind termination_kind =\n"
                "      rewardc::TerminationKind::{1};\n"
                "  static bool terminates(rewardc::Observation obs) {{\n"
                "    return {0}::terminates(obs.data());\n  }}\n"
                "  static constexpr const auto& termination_slots = {0}::termination_slots;\n",
                h.ns, kind),
      payer);
  out += "using Modules = rewardc::StaticModules<Task";
  for (const ModuleGroup& g : groups) {
    out += ", " + g.type;
  }
  out += ">;\nusing Agent = rewardc::ModularAgent<Modules>;\n\n";
  out += fmt::format(
      "// The arbiter the analysis recommends (or --arbiter chose), the --learner{}.\n"
      "inline rewardc::AgentConfig default_config() {{\n"
      "  rewardc::AgentConfig config;\n"
      "  config.arbiter = rewardc::ArbiterKind::{};\n"
      "  config.learner.kind = rewardc::LearnerKind::{};\n{}"
      "  return config;\n}}\n\n"
      "// make_agent<rewardc::learning_only>(...) builds the agent without the merging and\n"
      "// arbitration-statistics rooms (rewardc/agent_features.hpp): it learns and chooses bit "
      "for\n"
      "// bit as Agent does, and compiles faster.\n"
      "template <rewardc::AgentFeatures Features = rewardc::all_features>\n"
      "rewardc::ModularAgent<Modules, Features> make_agent(\n"
      "    const rewardc::ObservationLayout& environment_layout,\n"
      "    const rewardc::AgentConfig& config = default_config()) {{\n"
      "  return rewardc::ModularAgent<Modules, Features>(Modules{{}}, environment_layout, "
      "config);\n"
      "}}\n\n"
      "// What a checkpoint of an agent made with `config` records of its training:\n"
      "// rewardc::save_checkpoint(agent, path, fingerprint, training_record(agent.config())).\n"
      "inline rewardc::TrainingRecord training_record(const rewardc::AgentConfig& config) {{\n"
      "  rewardc::TrainingRecord record = rewardc::training_record(config);\n"
      "  record.approximate = {};\n"
      "  record.reward_fingerprint = reward_fingerprint;\n"
      "  return record;\n"
      "}}\n\n",
      h.options.relabel && h.options.replay != 0
          ? fmt::format(", --relabel and --replay {}", h.options.replay)
      : h.options.relabel     ? std::string(" and --relabel")
      : h.options.replay != 0 ? fmt::format(" and --replay {}", h.options.replay)
                              : std::string(),
      arbiter_kind(h.d.arbiter), learner_kind(h.options.learner),
      fmt::format(
          "{}{}", h.options.relabel ? "  config.relabel = true;\n" : "",
          h.options.replay != 0 ? fmt::format("  config.replay = {};\n", h.options.replay) : ""),
      h.d.approximation.enabled ? "true" : "false");
}

}  // namespace rewardc::codegen
