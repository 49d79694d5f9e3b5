// Checking `rewardc run`'s options alone, so that a mistyped choice is reported with its
// alternatives before any spec is read.
#include "driver/run_options.hpp"

#include <algorithm>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "command_line/command_line.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::driver {

using command_line::unknown_choice;

namespace {

std::string option_name(Setting setting) {
  std::string name = "--" + std::string(setting_name(setting));
  std::replace(name.begin(), name.end(), '_', '-');
  return name;
}

std::string option_given(Setting setting, std::string_view value, bool /*text*/) {
  return fmt::format("{} {}", option_name(setting), value);
}

}  // namespace

const Spelling command_line_spelling{option_name, option_given};

void check_agent_settings(const AgentSettings& settings) {
  if (const std::optional<SettingError> error = check_settings(settings)) {
    throw UsageError{setting_message(*error, settings, command_line_spelling)};
  }
}

namespace run_detail {

bool check_options(const RunOptions& options) {
  const auto environments = environment_names();
  if (std::find(environments.begin(), environments.end(), options.env) == environments.end()) {
    throw UsageError{unknown_choice("--env", options.env, environments)};
  }
  bool fixed_world = fixed_world_by_default(options.env);
  if (!options.world.empty()) {
    if (options.world != "fixed" && options.world != "random") {
      static constexpr std::string_view names[] = {"fixed", "random"};
      throw UsageError{unknown_choice("--world", options.world, names)};
    }
    fixed_world = options.world == "fixed";
  }
  check_agent_settings(options.agent);
  if (options.format != "text" && options.format != "json") {
    static constexpr std::string_view names[] = {"text", "json"};
    throw UsageError{unknown_choice("--format", options.format, names)};
  }
  return fixed_world;
}

}  // namespace run_detail

}  // namespace rewardc::driver
