// The example specs: their layout, rewards computed by hand, and for the four that use the
// newer constructs (all/any, enumerations compared by member, const arrays, parametric lets,
// weighted and 2-D families) the decomposition that each is there to show.
#include <catch2/catch.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/run_command.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::read_source_file;
using rewardc::testing::run_front_end;

namespace {

Model load(const std::string& path, const std::vector<ConstOverride>& overrides = {}) {
  auto result = run_front_end(read_source_file(path), path, overrides);
  INFO(result.diagnostics);
  REQUIRE(result.model);
  CHECK(result.diagnostics.empty());
  return std::move(*result.model);
}

std::vector<std::int32_t> lowest(const Model& model) {
  std::vector<std::int32_t> observation;
  for (const Slot& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  return observation;
}

void set(const Model& model, std::vector<std::int32_t>& observation, const std::string& slot_name,
         const std::string& value) {
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    if (model.slots[s].name == slot_name) {
      auto parsed = model.parse_value(static_cast<SlotId>(s), value);
      REQUIRE(parsed);
      observation[s] = *parsed;
      return;
    }
  }
  FAIL("no slot " << slot_name);
}

}  // namespace

TEST_CASE("gridworld: layout and rewards") {
  Model model = load("examples/gridworld_latched.rwd");
  CHECK(model.task == "gridworld");
  REQUIRE(model.slots.size() == 12);
  CHECK(model.slots[0].name == "x");
  CHECK(model.slots[0].domain.high == 19);
  CHECK(model.slots[2].name == "visited[0]");
  CHECK(model.slots[11].name == "visited[9]");
  CHECK(model.sensors[2].latched);
  CHECK(model.actions.size() == 4);
  Evaluator evaluator(model);
  auto observation = lowest(model);
  CHECK(evaluator.reward(observation, 0) == 0);
  set(model, observation, "visited[2]", "true");
  set(model, observation, "visited[5]", "true");
  // 0/10 + ... + 1/10 + ... + 1/10 + ...: each term is 0 or 0.1.
  CHECK(evaluator.reward(observation, 0) == 0.1 + 0.1);
  for (int i = 0; i < 10; ++i) {
    set(model, observation, "visited[" + std::to_string(i) + "]", "true");
  }
  CHECK(evaluator.reward(observation, 3) == Approx(1.0));
  // x and y do not enter the reward.
  set(model, observation, "x", "7");
  CHECK(evaluator.reward(observation, 3) == Approx(1.0));
}

TEST_CASE("gridworld with -D N=3") {
  Model model = load("examples/gridworld_latched.rwd", {{"N", 3}});
  CHECK(model.slots.size() == 5);
  Evaluator evaluator(model);
  auto observation = lowest(model);
  set(model, observation, "visited[1]", "true");
  CHECK(evaluator.reward(observation, 0) == 1.0 / 3.0);
}

TEST_CASE("sid: layout and rewards") {
  Model model = load("examples/sid.rwd");
  REQUIRE(model.slots.size() == 20);
  CHECK(model.slots[0].name == "road[-1][0]");
  CHECK(model.slots[4].name == "road[0][1]");
  CHECK(model.slots[9].name == "obst[-1][0]");
  CHECK(model.slots[18].name == "light");
  CHECK(model.slots[19].name == "light_dist");
  CHECK(model.slots[19].domain.high == 3);
  CHECK(model.actions.size() == 6);
  CHECK(model.actions[4].name == "jump_left");
  // road depends on road, obst on obst, light on light_dist, light_dist on itself.
  CHECK(model.slots[0].depends_on.size() == 9);
  CHECK(model.slots[18].depends_on == std::vector<SlotId>{19});
  CHECK(model.sensors[3].has_depends);
  CHECK(model.slots[19].depends_on == std::vector<SlotId>{19});

  Evaluator evaluator(model);
  auto observation = lowest(model);
  // Sidewalk, no obstacle, no light: 0 + 0 + 0.
  CHECK(evaluator.reward(observation, 0) == 0);
  set(model, observation, "road[0][0]", "true");
  CHECK(evaluator.reward(observation, 0) == 1);
  set(model, observation, "obst[0][0]", "small");
  CHECK(evaluator.reward(observation, 0) == 1 - 5);
  set(model, observation, "obst[0][0]", "large");
  CHECK(evaluator.reward(observation, 0) == 1 - 10);
  // Obstacles elsewhere do not count.
  set(model, observation, "obst[0][0]", "none");
  set(model, observation, "obst[1][1]", "large");
  CHECK(evaluator.reward(observation, 0) == 1);
  set(model, observation, "light", "green");
  CHECK(evaluator.reward(observation, 0) == 1 + 20);
  set(model, observation, "light", "yellow");
  CHECK(evaluator.reward(observation, 0) == 1 + 10);
  set(model, observation, "light", "red");
  set(model, observation, "obst[0][0]", "large");
  CHECK(evaluator.reward(observation, 0) == 1 - 10 - 20);
  // A light at a distance does not count yet.
  set(model, observation, "light_dist", "2");
  CHECK(evaluator.reward(observation, 0) == 1 - 10);
}

TEST_CASE("fruit: layout and rewards") {
  Model model = load("examples/fruit.rwd");
  REQUIRE(model.slots.size() == 22);
  CHECK(model.slots[2].name == "present[0]");
  CHECK(model.slots[12].name == "eaten[0]");
  CHECK(model.sensors[3].latched);
  const Slot& eaten4 = model.slots[16];
  CHECK(eaten4.name == "eaten[4]");
  CHECK(eaten4.depends_on == std::vector<SlotId>{0, 1, 6});
  // x and each present[i] evolve on their own: no module sees all of `present`.
  CHECK(model.slots[0].depends_on == std::vector<SlotId>{0});
  CHECK(model.slots[5].depends_on == std::vector<SlotId>{5});
  Evaluator evaluator(model);
  auto observation = lowest(model);
  CHECK(evaluator.reward(observation, 0) == 0);
  set(model, observation, "present[3]", "true");
  CHECK(evaluator.reward(observation, 0) == 0);
  const auto before = observation;
  set(model, observation, "eaten[3]", "true");
  set(model, observation, "eaten[9]", "true");
  // Each fruit pays once, on the transition that eats it.
  CHECK(evaluator.reward(observation, 1, before) == 2);
  CHECK(evaluator.reward(observation, 1) == 0);
}

namespace {

rewardc::testing::AnalysisResult analyze_example(const std::string& path) {
  return rewardc::testing::require_analysis(read_source_file(path));
}

}  // namespace

TEST_CASE("taxi: the passenger and the destination compare by stand name") {
  Model model = load("examples/taxi.rwd");
  REQUIRE(model.slots.size() == 5);
  Evaluator evaluator(model);
  auto observation = lowest(model);
  const std::int32_t north = *model.find_action("north");
  const std::int32_t dropoff = *model.find_action("dropoff");
  // pass = R, dest = R: a dropoff there delivers (-1 + 20); any other action only costs 1.
  CHECK(evaluator.reward(observation, dropoff) == 19);
  CHECK(evaluator.reward(observation, north) == -1);
  set(model, observation, "pass", "G");
  CHECK(evaluator.reward(observation, dropoff) == -1);
  // In the taxi is a member of `pass` only: never equal to a destination.
  set(model, observation, "pass", "in_taxi");
  CHECK(evaluator.reward(observation, dropoff) == -1);
  set(model, observation, "pass", "B");
  set(model, observation, "dest", "B");
  set(model, observation, "illegal", "true");
  CHECK(evaluator.reward(observation, dropoff) == -1 + 20 - 10);
  auto analysis = analyze_example("examples/taxi.rwd");
  const Decomposition& d = *analysis.decomposition;
  REQUIRE(d.modules.size() == 2);
  CHECK(d.modules[0].name == "pass, dest");
  CHECK(d.modules[1].name == "illegal");
  CHECK(d.constant_offset == -1);
}

TEST_CASE("weighted grid: one family whose members are worth W[i] / TOTAL") {
  Model model = load("examples/weighted_grid.rwd");
  REQUIRE(model.slots.size() == 12);
  Evaluator evaluator(model);
  // Each goal pays its worth once, on the transition that reaches it.
  const auto before = lowest(model);
  auto observation = lowest(model);
  set(model, observation, "visited[0]", "true");
  CHECK(evaluator.reward(observation, 0, before) == 1.0 / 30);
  CHECK(evaluator.reward(observation, 0) == 0);
  set(model, observation, "visited[9]", "true");
  CHECK(evaluator.reward(observation, 0, before) == Approx(6.0 / 30));
  auto analysis = analyze_example("examples/weighted_grid.rwd");
  const Decomposition& d = *analysis.decomposition;
  REQUIRE(d.families.size() == 1);
  CHECK(d.families[0].size == 10);
  CHECK(d.modules.size() == 10);
  CHECK(d.modules[0].reward_high == 1.0 / 30);
  CHECK(d.modules[9].reward_high == 5.0 / 30);
  // -D replaces the whole array: equal worths make it the grid world's reward.
  Model equal =
      load("examples/weighted_grid.rwd", {ConstOverride("W", std::vector<double>(10, 1.0))});
  Evaluator equal_evaluator(equal);
  auto equal_observation = lowest(equal);
  set(equal, equal_observation, "visited[4]", "true");
  CHECK(equal_evaluator.reward(equal_observation, 0, lowest(equal)) == 0.1);
}

TEST_CASE("key and door: keys are a weighted family, the all-doors bonus one module") {
  Model model = load("examples/key_door.rwd");
  REQUIRE(model.slots.size() == 8);
  Evaluator evaluator(model);
  auto observation = lowest(model);
  const auto before = lowest(model);
  CHECK(evaluator.reward(observation, 0) == -0.01);
  // A key pays once, on the transition that picks it up.
  set(model, observation, "has_key[1]", "true");
  set(model, observation, "opened[0]", "true");
  set(model, observation, "opened[1]", "true");
  CHECK(evaluator.reward(observation, 0, before) == 0.25 - 0.01);
  CHECK(evaluator.reward(observation, 0) == -0.01);
  set(model, observation, "opened[2]", "true");
  CHECK(evaluator.reward(observation, 0, before) == Approx(0.25 + 5 - 0.01));
  auto analysis = analyze_example("examples/key_door.rwd");
  const Decomposition& d = *analysis.decomposition;
  REQUIRE(d.families.size() == 1);
  CHECK(d.families[0].name == "has_key[k]");
  CHECK(d.families[0].size == 3);
  REQUIRE(d.modules.size() == 4);
  // The bonus reads every door, and through `depends on` every key and the position.
  CHECK(d.modules[3].sensors.size() == 8);
  CHECK(d.modules[3].reward_high == 5);
}

TEST_CASE("robot with a battery: one 2-D family of cells, worth CLEAN * DUST[c]") {
  Model model = load("examples/robot_battery.rwd");
  REQUIRE(model.slots.size() == 55);
  Evaluator evaluator(model);
  auto observation = lowest(model);
  // battery 0: flat (-5), and low while cleaning (-0.1).
  CHECK(evaluator.reward(observation, 0) == -5.1);
  set(model, observation, "battery", "7");
  CHECK(evaluator.reward(observation, 0) == 0);
  set(model, observation, "clean[2][6]", "true");
  set(model, observation, "bumped[1]", "true");
  CHECK(evaluator.reward(observation, 0) == Approx(0.3 - 0.5));
  set(model, observation, "bumped[2]", "true");  // any bump costs BUMP once
  CHECK(evaluator.reward(observation, 0) == Approx(0.3 - 0.5));
  auto analysis = analyze_example("examples/robot_battery.rwd");
  const Decomposition& d = *analysis.decomposition;
  REQUIRE(d.families.size() == 1);
  const Family& cells = d.families[0];
  CHECK(cells.name == "clean[r][c]");
  REQUIRE(cells.axes.size() == 2);
  CHECK(cells.size == 48);
  // Member m is cell (m / 8, m % 8); column 7's cells are worth 0.1 * 3.
  CHECK(d.modules[static_cast<std::size_t>(cells.first_module + 7)].reward_high == Approx(0.3));
  CHECK(d.modules[static_cast<std::size_t>(cells.first_module + 8)].reward_high == Approx(0.1));
  CHECK(d.modules.size() == 50);
}
