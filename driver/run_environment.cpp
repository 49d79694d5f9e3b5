// Configuring the built-in environments from what the spec declares, and checking that their
// actions are the spec's, so that one spec runs on its environment without extra options.
#include "driver/run_environment.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <string_view>
#include <utility>

#include <fmt/format.h>

#include "analyzer/model/evaluator.hpp"
#include "rewardc/fruit.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/key_door.hpp"
#include "rewardc/sid.hpp"
#include "rewardc/taxi.hpp"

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

// SID's rules whose reward the spec computes: the spec's reward is compared with each rule
// set's on every combination of the cells the rules read (the car's road and obstacle cells,
// the light, its distance) and every action. Literal when it agrees with literal's (as
// examples/sid.rwd), passing when with passing's (examples/sid_passing.rwd), literal, the
// default, when the spec is neither or is not laid out as SID's observation (the layout check
// then refuses it).
SidRules sid_rules_of(const analyzer::Model& model) {
  const SidWorld probe;
  const ObservationLayout& layout = probe.layout();
  if (model.slots.size() != layout.size()) {
    return SidRules::literal;
  }
  for (std::size_t s = 0; s < layout.size(); ++s) {
    const analyzer::Slot& slot = model.slots[s];
    if (slot.name != layout[s].name || slot.domain.size() != layout[s].values ||
        slot.domain.low != layout[s].lowest) {
      return SidRules::literal;
    }
  }
  if (model.actions.size() != sid_action_names.size()) {
    return SidRules::literal;
  }
  analyzer::Evaluator evaluator(model);
  std::vector<std::int32_t> observation(layout.size(), 0);
  bool literal = true;
  bool passing = true;
  for (std::int32_t road = 0; road <= 1; ++road) {
    for (std::int32_t obst = 0; obst <= 2; ++obst) {
      for (std::int32_t light = 0; light <= 3; ++light) {
        for (std::int32_t dist = 0; dist <= SidWorld::light_range; ++dist) {
          observation[3] = road;   // road[0][0]: slot (0 + 1) * 3 + 0
          observation[12] = obst;  // obst[0][0]: slot 9 + 3
          observation[18] = light;
          observation[19] = dist;
          for (int action = 0; action < probe.action_count(); ++action) {
            const double spec = evaluator.reward(observation, action);
            literal =
                literal && spec == SidWorld::reward_of(observation, action, SidRules::literal);
            passing =
                passing && spec == SidWorld::reward_of(observation, action, SidRules::passing);
          }
        }
      }
    }
  }
  return passing && !literal ? SidRules::passing : SidRules::literal;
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
  if (options.env == "key_door") {
    // The spec's shape and worths, where it names them (examples/key_door.rwd).
    KeyDoorConfig config;
    if (auto x = model.find_sensor("x")) {
      config.size = to_int32(model.sensors[static_cast<std::size_t>(*x)].domain.size());
    }
    if (auto keys = model.find_sensor("has_key")) {
      config.keys = model.sensors[static_cast<std::size_t>(*keys)].slot_count;
    }
    for (const analyzer::ConstArray& array : model.const_arrays) {
      if (array.name == "KEY_VALUE") {
        config.key_values = array.values;
      }
    }
    if (auto bonus = const_value(model, "BONUS")) {
      config.bonus = *bonus;
    }
    if (auto cost = const_value(model, "STEP_COST")) {
      config.step_cost = *cost;
    }
    if (cap > 0) {
      config.step_cap = cap;
    }
    KeyDoorWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "key_door"},
                 {"size", config.size},
                 {"keys", config.keys},
                 {"step_cap", config.step_cap}},
            fmt::format("size {}, {} key{} and doors, step cap {}", config.size, config.keys,
                        config.keys == 1 ? "" : "s", config.step_cap),
            fmt::format("each key's worth once, when picked up, {} when the last door opens, "
                        "{} less each step",
                        config.bonus, config.step_cost)};
  }
  if (options.env == "taxi") {
    // The spec's constants, where it names them (examples/taxi.rwd), else Dietterich's.
    TaxiConfig config;
    if (auto delivered = const_value(model, "DELIVERED")) {
      config.delivered = *delivered;
    }
    if (auto illegal = const_value(model, "ILLEGAL")) {
      config.illegal = *illegal;
    }
    if (cap > 0) {
      config.step_cap = cap;
    }
    TaxiWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "taxi"},
                 {"delivered", config.delivered},
                 {"illegal", config.illegal},
                 {"step_cap", config.step_cap}},
            fmt::format("5 x 5, four stands, step cap {}", config.step_cap),
            fmt::format("-1 a step, {} more for the delivery, {} less for an illegal pickup or "
                        "dropoff",
                        config.delivered, config.illegal)};
  }
  if (options.env == "fruit") {
    FruitConfig config;
    if (cap > 0) {
      config.step_cap = cap;
    }
    // A spec with `visited` (examples/fruit_relabel.rwd) reads the variant whose latched
    // sensor does not depend on the fruit; the layout check refuses any other mismatch.
    const bool visited = model.find_sensor("visited").has_value();
    if (visited) {
      config.sensors = FruitSensors::visited;
    }
    FruitWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "fruit"},
                 {"fruits_present", config.fruits_present},
                 {"sensors", visited ? "visited" : "eaten"},
                 {"step_cap", config.step_cap}},
            fmt::format("{} fruits present{}, step cap {}", config.fruits_present,
                        visited ? ", visited sensors" : "", config.step_cap),
            "1 for each fruit eaten"};
  }
  SidConfig config;
  config.rules = sid_rules_of(model);
  if (cap > 0) {
    config.step_cap = cap;
  }
  SidWorld world(config);
  const bool passing = config.rules == SidRules::passing;
  return {AnyEnvironment(std::move(world)),
          Json{{"name", "sid"},
               {"rules", passing ? "passing" : "literal"},
               {"step_cap", config.step_cap}},
          fmt::format("obstacles and lights{}, step cap {}", passing ? ", passing rules" : "",
                      config.step_cap),
          passing ? "on_road + obstacle + street_light, the road on each step that advances "
                    "the car and a light once, on arriving in its row, as "
                    "examples/sid_passing.rwd"
                  : "on_road + obstacle + street_light on every step, as examples/sid.rwd"};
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
