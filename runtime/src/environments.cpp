// The registry of built-in environments that the command line picks from.
#include <rewardc/environments.hpp>

#include <array>

#include <rewardc/fruit.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/sid.hpp>

namespace rewardc {

namespace {
constexpr std::array<std::string_view, 3> names = {"gridworld", "sid", "fruit"};
}  // namespace

std::span<const std::string_view> environment_names() {
  return names;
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
  return std::nullopt;
}

}  // namespace rewardc
