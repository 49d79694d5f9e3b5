// The task's constants and named values: slot, sensor, action and module counts, the constant
// offset, the fingerprints, `enum class Action` with the action names, and the enumerations.
#include <fmt/format.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/report/approximation_view.hpp"
#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

namespace {

void write_counts(const HeaderContext& h, std::string& out) {
  out += fmt::format(
      "// Observations are flat: one std::int32_t per slot (a sensor has one slot per\n"
      "// element), in declaration order.\n"
      "inline constexpr std::int32_t slot_count = {};\n"
      "inline constexpr std::int32_t sensor_count = {};  // declared sensors, as `rewardc check` "
      "counts\n"
      "inline constexpr std::int32_t action_count = {};\n"
      "inline constexpr std::int32_t module_count = {};\n"
      "// reward() {} the sum of every module_reward() + constant_offset (the constant terms,\n"
      "// which no module holds; {}).\n"
      "inline constexpr double constant_offset = {};\n"
      "// Checkpoints of this spec carry this; rewardc run's dynamic agent writes the same.\n"
      "inline constexpr std::uint64_t fingerprint = {:#x}ULL;\n"
      "// The reward's own fingerprint, which training_record() records in a checkpoint.\n"
      "inline constexpr std::uint64_t reward_fingerprint = {:#x}ULL;\n\n",
      h.model.slots.size(), h.model.sensors.size(), h.model.actions.size(), h.d.modules.size(),
      h.d.approximation.enabled ? "approximately equals (see above)" : "==",
      h.d.constant_payer >= 0 && h.d.modules.size() > 1
          ? "the agent pays them to Task::constant_payer alone, on each\n// step up to the "
            "episode's end, which that module sees: exact"
      : h.d.constant_offset == 0 ? "the agent pays them to every module on each step it learns"
      : analyzer::constant_payment(h.d).exact
          ? "the agent pays them to every module on each step it learns:\n// exact, with one "
            "module"
          : "the agent pays them to every module on each step it learns:\n// approximate with "
            "several modules, docs/report.md, \"The objective\"",
      double_literal(h.d.constant_offset), analyzer::fingerprint(h.model, h.d),
      analyzer::reward_fingerprint(h.model));
}

// With fitted modules: the fits' own constants, which no module and no payment holds (the
// agent does not pay them), so that the header's sum is complete.
void write_fit_constant(const HeaderContext& h, std::string& out) {
  const analyzer::ApproximationCounts counts = analyzer::approximation_counts(h.d);
  if (counts.applied == 0) {
    return;
  }
  out += fmt::format(
      "// The fitted splits' own constants (least squares' intercepts): the agent does not pay\n"
      "// them; reward() ~ the sum of every module_reward() + constant_offset + fit_constant.\n"
      "inline constexpr double fit_constant = {};\n\n",
      double_literal(counts.constant));
}

void write_actions(const HeaderContext& h, std::string& out) {
  out += "enum class Action : std::int32_t {";
  for (std::size_t a = 0; a < h.names.actions.size(); ++a) {
    out += fmt::format("{} {}", a == 0 ? "" : ",", h.names.actions[a]);
  }
  out += " };\n";
  out += fmt::format("inline constexpr std::array<std::string_view, {}> action_names = {{",
                     h.model.actions.size());
  for (std::size_t a = 0; a < h.model.actions.size(); ++a) {
    out += fmt::format("{}{}", a == 0 ? "" : ", ", string_literal(h.model.actions[a].name));
  }
  out += "};\n\n";
}

void write_enumerations(const HeaderContext& h, std::string& out) {
  if (h.model.enumerations.empty()) {
    return;
  }
  out += "// Enumeration sensors' values, named after the first sensor of each enumeration.\n";
  out += "namespace enums {\n";
  for (std::size_t e = 0; e < h.model.enumerations.size(); ++e) {
    Scope members("members");
    std::string text;
    for (const std::string& member : h.model.enumerations[e].members) {
      text += (text.empty() ? "" : ", ") +
              members.add(member, h.names.enum_spans.at(static_cast<std::int32_t>(e)));
    }
    out += fmt::format("enum class {} : std::int32_t {{ {} }};\n", h.names.enums[e], text);
  }
  out += "}  // namespace enums\n\n";
}

}  // namespace

void write_task_constants(const HeaderContext& h, std::string& out) {
  write_counts(h, out);
  write_fit_constant(h, out);
  write_actions(h, out);
  write_enumerations(h, out);
}

}  // namespace rewardc::codegen
