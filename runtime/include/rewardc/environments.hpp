// The built-in environments by name, behind AnyEnvironment: for the command line
// (`rewardc run --env gridworld|sid|fruit|taxi|key_door`), not for experiment loops.
#pragma once

#include <optional>
#include <span>
#include <string_view>

#include <rewardc/environment.hpp>

namespace rewardc {

// gridworld, sid, fruit, taxi, key_door.
std::span<const std::string_view> environment_names();

// Whether training on it draws every episode from one seed by default (a fixed world): for a
// world whose layout the spec's sensors do not show (the grid world's goals, the keys and
// doors), so that there is one layout to learn.
bool fixed_world_by_default(std::string_view name);

// The named environment with its default configuration; nothing for an unknown name.
std::optional<AnyEnvironment> make_environment(std::string_view name);

}  // namespace rewardc
