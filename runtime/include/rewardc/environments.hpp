// The built-in environments by name, behind AnyEnvironment: for the command line
// (`rewardc run --env gridworld|sid|fruit`), not for experiment loops.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include <rewardc/environment.hpp>

namespace rewardc {

// gridworld, sid, fruit.
std::span<const std::string_view> environment_names();

// The named environment with its default configuration; nothing for an unknown name.
std::optional<AnyEnvironment> make_environment(std::string_view name);

}  // namespace rewardc
