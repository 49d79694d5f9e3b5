// Configuring the built-in environments from what the spec declares, and checking that their
// actions are the spec's, so that one spec runs on its environment without extra options.
#include "driver/run_environment.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "rewardc/fruit.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/sid.hpp"

namespace rewardc::driver::run_detail {

namespace {

std::int32_t to_int32(std::int64_t value) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(
      value, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
}

std::optional<double> const_value(const analyzer::Model& model, std::string_view name) {
  for (const analyzer::Const& c : model.consts) {
    if (c.name == name) {
      return c.value;
    }
  }
  return std::nullopt;
}

}  // namespace

BuiltEnvironment build_environment(const RunOptions& options, const analyzer::Model& model) {
  const std::int32_t cap = to_int32(options.step_cap);
  if (options.env == "gridworld") {
    GridWorldConfig config;
    if (auto x = model.find_sensor("x")) {
      config.size = to_int32(model.sensors[static_cast<std::size_t>(*x)].domain.size());
    } else if (auto size = const_value(model, "SIZE")) {
      config.size = to_int32(static_cast<std::int64_t>(*size));
    }
    if (auto visited = model.find_sensor("visited")) {
      config.goals = model.sensors[static_cast<std::size_t>(*visited)].slot_count;
    } else if (auto n = const_value(model, "N")) {
      config.goals = to_int32(static_cast<std::int64_t>(*n));
    }
    if (cap > 0) {
      config.step_cap = cap;
    }
    GridWorld world(config);
    return {
        AnyEnvironment(std::move(world)),
        Json{{"name", "gridworld"},
             {"size", config.size},
             {"goals", config.goals},
             {"step_cap", config.step_cap}},
        fmt::format("size {}, {} goal{}, step cap {}", config.size, config.goals,
                    config.goals == 1 ? "" : "s", config.step_cap),
        fmt::format("1/{} for each goal, once, on the step that first reaches it", config.goals)};
  }
  if (options.env == "fruit") {
    FruitConfig config;
    if (cap > 0) {
      config.step_cap = cap;
    }
    FruitWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "fruit"},
                 {"fruits_present", config.fruits_present},
                 {"step_cap", config.step_cap}},
            fmt::format("{} fruits present, step cap {}", config.fruits_present, config.step_cap),
            "1 for each fruit eaten"};
  }
  SidConfig config;
  if (cap > 0) {
    config.step_cap = cap;
  }
  SidWorld world(config);
  return {AnyEnvironment(std::move(world)), Json{{"name", "sid"}, {"step_cap", config.step_cap}},
          fmt::format("obstacles and lights, step cap {}", config.step_cap),
          "on_road + obstacle + street_light on every step, as examples/sid.rwd"};
}

std::optional<std::string> action_mismatch(const analyzer::Model& model,
                                           const AnyEnvironment& env) {
  const auto names = env.action_names();
  const std::size_t common = std::min(names.size(), model.actions.size());
  for (std::size_t a = 0; a < common; ++a) {
    if (names[a] != model.actions[a].name) {
      return fmt::format("action {}: the spec declares '{}', the environment has '{}'", a,
                         model.actions[a].name, names[a]);
    }
  }
  if (names.size() != model.actions.size()) {
    return fmt::format("the spec declares {} actions, the environment has {}", model.actions.size(),
                       names.size());
  }
  return std::nullopt;
}

}  // namespace rewardc::driver::run_detail
