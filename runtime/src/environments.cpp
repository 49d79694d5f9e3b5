// The registry of built-in environments that the command line picks from.
#include <rewardc/environments.hpp>

#include <array>
#include <stdexcept>
#include <string>

#include <rewardc/fruit.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/key_door.hpp>
#include <rewardc/sid.hpp>
#include <rewardc/taxi.hpp>

namespace rewardc {

namespace {
constexpr std::array<std::string_view, 5> names = {"gridworld", "sid", "fruit", "taxi", "key_door"};
}  // namespace

void check_step(std::string_view world, bool started, bool over, int action, int action_count) {
  if (!started || over) {
    throw std::logic_error(std::string(world) + (started
                                                     ? ": step after the episode ended; call reset"
                                                     : ": step before reset"));
  }
  if (action < 0 || action >= action_count) {
    throw std::out_of_range(std::string(world) + ": action " + std::to_string(action) +
                            " is not in 0 .. " + std::to_string(action_count - 1));
  }
}

std::span<const std::string_view> environment_names() {
  return names;
}

bool fixed_world_by_default(std::string_view name) {
  return name == "gridworld" || name == "key_door";
}

std::optional<AnyEnvironment> make_environment(std::string_view name) {
  if (name == "gridworld") {
    return AnyEnvironment(GridWorld());
  }
  if (name == "sid") {
    return AnyEnvironment(SidWorld());
  }
  if (name == "fruit") {
    return AnyEnvironment(FruitWorld());
  }
  if (name == "taxi") {
    return AnyEnvironment(TaxiWorld());
  }
  if (name == "key_door") {
    return AnyEnvironment(KeyDoorWorld());
  }
  return std::nullopt;
}

}  // namespace rewardc
