// reward(), the spec's reward, and the dispatchers from a module number k to its struct:
// module_reward(k, ...) and module_reward_range(k).
#include <algorithm>

#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

namespace {

// The rest of `function`'s body: k's group's `member(arguments, k - first)`, else out of range;
// a group whose reward reads the previous observation gets `previous_arguments` instead, when
// given.
std::string dispatch(const std::vector<ModuleGroup>& groups, const char* function,
                     const char* member, const char* arguments,
                     const char* previous_arguments = nullptr) {
  std::string text;
  for (const ModuleGroup& g : groups) {
    const char* given =
        g.reads_previous && previous_arguments != nullptr ? previous_arguments : arguments;
    text += fmt::format("  if (k >= {0} && k < {1}) {{\n    return {2}::{3}({4}k - {0});\n  }}\n",
                        g.first, g.first + g.size, g.type, member, given);
  }
  text += fmt::format("  throw std::out_of_range(\"{}: no module \" + std::to_string(k));\n}}\n\n",
                      function);
  return text;
}

}  // namespace

void write_dispatchers(HeaderContext& h, const std::vector<ModuleGroup>& groups, std::string& out) {
  (void)h.emitter.take_reads_previous();
  const std::string reward = h.emitter.reward();
  const bool spec_reads_previous =
      h.emitter.take_reads_previous() ||
      std::any_of(groups.begin(), groups.end(),
                  [](const ModuleGroup& g) { return g.reads_previous; });
  if (spec_reads_previous) {
    // The one-observation forms stay, meaning a transition without a predecessor (an
    // episode's first observation), where prev reads the observation itself, as the
    // evaluator's does.
    out += fmt::format(
        "// R(previous, action, obs) of the spec: the transition from previous by action to\n"
        "// obs, which prev and became read.\n"
        "inline double reward([[maybe_unused]] const std::int32_t* obs,\n"
        "                     [[maybe_unused]] int action,\n"
        "                     [[maybe_unused]] const std::int32_t* previous) {{\n"
        "  return {};\n}}\n\n"
        "// R(obs, action) where obs has no predecessor: prev reads obs itself.\n"
        "inline double reward(const std::int32_t* obs, int action) {{\n"
        "  return reward(obs, action, obs);\n}}\n\n",
        reward);
    out +=
        "// Module k's reward for the transition from previous by action to obs, k in\n"
        "// 0 .. module_count - 1, family members one by one.\n"
        "inline double module_reward(int k, const std::int32_t* obs, int action,\n"
        "                            const std::int32_t* previous) {\n"
        "  const rewardc::Observation o(obs, static_cast<std::size_t>(slot_count));\n"
        "  const rewardc::Observation p(previous, static_cast<std::size_t>(slot_count));\n";
    out += dispatch(groups, "module_reward", "reward", "o, action, ", "p, o, action, ");
    out +=
        "// Module k's reward where obs has no predecessor: prev reads obs itself.\n"
        "inline double module_reward(int k, const std::int32_t* obs, int action) {\n"
        "  return module_reward(k, obs, action, obs);\n}\n\n";
  } else {
    out += fmt::format(
        "// R(obs, action) of the spec: obs is the state reached, action the action taken.\n"
        "inline double reward([[maybe_unused]] const std::int32_t* obs,\n"
        "                     [[maybe_unused]] int action) {{\n  return {};\n}}\n\n",
        reward);
    out +=
        "// Module k's reward, k in 0 .. module_count - 1, family members one by one.\n"
        "inline double module_reward(int k, const std::int32_t* obs, int action) {\n"
        "  const rewardc::Observation o(obs, static_cast<std::size_t>(slot_count));\n";
    out += dispatch(groups, "module_reward", "reward", "o, action, ");
  }
  out +=
      "// Module k's reward range as the analysis found it (`rewardc analyze`, \"reward lo .. "
      "hi\"):\n"
      "// what the arbitration statistics judge its values against.\n"
      "inline rewardc::RewardRange module_reward_range(int k) {\n";
  out += dispatch(groups, "module_reward_range", "reward_range", "");
}

}  // namespace rewardc::codegen
