// reward(), the spec's reward, and the dispatchers from a module number k to its struct:
// module_reward(k, ...) and module_reward_range(k).
#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

namespace {

// The rest of `function`'s body: k's group's `member(arguments, k - first)`, else out of range.
std::string dispatch(const std::vector<ModuleGroup>& groups, const char* function,
                     const char* member, const char* arguments) {
  std::string text;
  for (const ModuleGroup& g : groups) {
    text += fmt::format("  if (k >= {0} && k < {1}) {{\n    return {2}::{3}({4}k - {0});\n  }}\n",
                        g.first, g.first + g.size, g.type, member, arguments);
  }
  text += fmt::format("  throw std::out_of_range(\"{}: no module \" + std::to_string(k));\n}}\n\n",
                      function);
  return text;
}

}  // namespace

void write_dispatchers(HeaderContext& h, const std::vector<ModuleGroup>& groups, std::string& out) {
  out += fmt::format(
      "// R(obs, action) of the spec: obs is the state reached, action the action taken.\n"
      "inline double reward([[maybe_unused]] const std::int32_t* obs,\n"
      "                     [[maybe_unused]] int action) {{\n  return {};\n}}\n\n",
      h.emitter.reward());
  out +=
      "// Module k's reward, k in 0 .. module_count - 1, family members one by one.\n"
      "inline double module_reward(int k, const std::int32_t* obs, int action) {\n"
      "  const rewardc::Observation o(obs, static_cast<std::size_t>(slot_count));\n";
  out += dispatch(groups, "module_reward", "reward", "o, action, ");
  out +=
      "// Module k's reward range as the analysis found it (`rewardc analyze`, \"reward lo .. "
      "hi\"):\n"
      "// what the arbitration statistics judge its values against.\n"
      "inline rewardc::RewardRange module_reward_range(int k) {\n";
  out += dispatch(groups, "module_reward_range", "reward_range", "");
}

}  // namespace rewardc::codegen
