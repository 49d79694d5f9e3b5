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

}  // namespace

void write_agent_glue(const HeaderContext& h, const std::vector<ModuleGroup>& groups,
                      std::string& out) {
  out += fmt::format(
      "struct Task {{\n"
      "  static constexpr std::int32_t action_count = {0}::action_count;\n"
      "  static rewardc::ObservationLayout layout() {{ return {0}::layout(); }}\n"
      "  // The agent pays the constant terms where episodes end (rewardc/modular_agent.hpp).\n"
      "  static constexpr double constant_offset = {0}::constant_offset;\n"
      "}};\n\n",
      h.ns);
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
      "}}\n\n",
      h.options.relabel ? " and --relabel" : "", arbiter_kind(h.d.arbiter),
      learner_kind(h.options.learner), h.options.relabel ? "  config.relabel = true;\n" : "");
}

}  // namespace rewardc::codegen
