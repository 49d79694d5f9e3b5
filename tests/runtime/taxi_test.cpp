// The taxi: its layout against examples/taxi.rwd, walls, pickups and dropoffs, and the spec's
// reward and end on every transition of random episodes.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <deque>
#include <stdexcept>

#include <rewardc/rng.hpp>
#include <rewardc/taxi.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/runtime/environment_support.hpp"

using rewardc::Cell;
using rewardc::Rng;
using rewardc::TaxiAction;
using rewardc::TaxiWorld;
using rewardc::testing::load_example;
using rewardc::testing::random_episode;

namespace {

int act(TaxiAction a) {
  return static_cast<int>(a);
}

// Drives the taxi to `to` along a shortest path the walls allow (breadth-first search over
// TaxiWorld::blocked).
void drive(TaxiWorld& env, Cell to) {
  constexpr int n = rewardc::taxi_size;
  // Search backwards from `to`: the move that leads from a cell one step closer to `to`.
  std::deque<Cell> back{to};
  std::array<int, n * n> toward{};
  toward.fill(-1);
  std::array<bool, n * n> reached{};
  reached[static_cast<std::size_t>(to.y * n + to.x)] = true;
  const int opposite[] = {1, 0, 3, 2};
  while (!back.empty()) {
    const Cell c = back.front();
    back.pop_front();
    for (int a = 0; a < 4; ++a) {
      if (TaxiWorld::blocked(c, a)) {
        continue;
      }
      const Cell d = a == 0   ? Cell{c.x, c.y + 1}
                     : a == 1 ? Cell{c.x, c.y - 1}
                     : a == 2 ? Cell{c.x + 1, c.y}
                              : Cell{c.x - 1, c.y};
      const auto k = static_cast<std::size_t>(d.y * n + d.x);
      if (!reached[k]) {
        reached[k] = true;
        toward[k] = opposite[a];  // from d, this move goes back to c
        back.push_back(d);
      }
    }
  }
  for (int guard = 0; guard < 2 * n * n && !(env.position() == to); ++guard) {
    const Cell at = env.position();
    env.step(toward[static_cast<std::size_t>(at.y * n + at.x)]);
  }
  REQUIRE(env.position() == to);
}

}  // namespace

TEST_CASE("taxi: the layout is the spec's, slot for slot") {
  TaxiWorld env;
  rewardc::testing::require_matches_spec(env, load_example("examples/taxi.rwd"));
}

TEST_CASE("taxi: the walls are Dietterich's") {
  // East of (1, 4) and (1, 3); east of (0, 1), (0, 0), (2, 1), (2, 0); and the border.
  CHECK(TaxiWorld::blocked({1, 4}, act(TaxiAction::east)));
  CHECK(TaxiWorld::blocked({2, 3}, act(TaxiAction::west)));
  CHECK_FALSE(TaxiWorld::blocked({1, 2}, act(TaxiAction::east)));
  CHECK(TaxiWorld::blocked({0, 0}, act(TaxiAction::east)));
  CHECK(TaxiWorld::blocked({3, 1}, act(TaxiAction::west)));
  CHECK_FALSE(TaxiWorld::blocked({3, 2}, act(TaxiAction::west)));
  CHECK(TaxiWorld::blocked({4, 2}, act(TaxiAction::east)));
  CHECK(TaxiWorld::blocked({2, 4}, act(TaxiAction::north)));
  CHECK(TaxiWorld::blocked({2, 0}, act(TaxiAction::south)));
}

TEST_CASE("taxi: a pickup at the passenger's stand and a dropoff at the destination end it") {
  TaxiWorld env;
  auto obs = env.reset(7);
  const std::int32_t pass = obs[2];
  const std::int32_t dest = obs[3];
  REQUIRE(pass != dest);
  REQUIRE(pass < 4);
  // An illegal pickup away from the passenger costs 11 and sets `illegal`.
  drive(env, rewardc::taxi_stands[static_cast<std::size_t>(dest)]);
  auto wrong = env.step(act(TaxiAction::pickup));
  CHECK(wrong.reward == -11);
  CHECK(wrong.observation[4] == 1);
  drive(env, rewardc::taxi_stands[static_cast<std::size_t>(pass)]);
  CHECK(env.observation()[4] == 0);
  auto picked = env.step(act(TaxiAction::pickup));
  CHECK(picked.reward == -1);
  CHECK(picked.observation[2] == rewardc::taxi_in_taxi);
  drive(env, rewardc::taxi_stands[static_cast<std::size_t>(dest)]);
  auto done = env.step(act(TaxiAction::dropoff));
  CHECK(done.reward == 19);
  CHECK(done.terminated);
  CHECK(done.observation[2] == dest);
  CHECK_THROWS_AS(env.step(0), std::logic_error);
  CHECK_THROWS_AS(TaxiWorld(rewardc::TaxiConfig{20, 10, 1, 0}), std::invalid_argument);
}

TEST_CASE("taxi: the reward and the end are the spec's on every transition") {
  const auto model = load_example("examples/taxi.rwd");
  rewardc::analyzer::Evaluator evaluator(model);
  TaxiWorld env;
  Rng actions(3);
  int delivered = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    auto t = random_episode(env, seed, Rng(actions.next()));
    for (std::size_t i = 0; i < t.rewards.size(); ++i) {
      const auto& before = t.observations[i];
      const auto& after = t.observations[i + 1];
      REQUIRE(after[3] == before[3]);  // the destination is fixed for the episode
      REQUIRE(evaluator.reward(after, t.actions[i], before) == t.rewards[i]);
      REQUIRE((evaluator.evaluate(model.termination, after, 0) != 0) == t.terminated[i]);
    }
    delivered += t.terminated.back() ? 1 : 0;
    if (!t.terminated.back()) {
      CHECK(t.rewards.size() == 200);
    }
  }
  // Random driving delivers now and then within 200 steps.
  CHECK(delivered > 0);
}

// ---- Keys and doors (examples/key_door.rwd), the other world with a step cost

#include <rewardc/key_door.hpp>

TEST_CASE("key_door: the layout is the spec's, and a key, its door and the bonus") {
  rewardc::KeyDoorWorld env;
  rewardc::testing::require_matches_spec(env, load_example("examples/key_door.rwd"));
  env.reset(4);
  const Cell key = env.key_cells()[0];
  const Cell door = env.door_cells()[0];
  CHECK_FALSE(key == door);
  // Opening door 0 without its key does nothing; with it, the door opens.
  auto walk_to = [&](Cell to) {
    for (int guard = 0; guard < 100 && !(env.position() == to); ++guard) {
      const Cell at = env.position();
      const int move = to.y > at.y ? 0 : to.y < at.y ? 1 : to.x < at.x ? 2 : 3;
      env.step(move);
    }
    REQUIRE(env.position() == to);
  };
  // `open` opens door 0 exactly when the agent holds key 0 (the walk may pass over it).
  walk_to(door);
  const std::int32_t held = env.observation()[2];
  CHECK(env.step(rewardc::key_door_open).observation[5] == held);
  walk_to(key);
  CHECK(env.observation()[2] == 1);
  walk_to(door);
  auto opened = env.step(rewardc::key_door_open);
  CHECK(opened.observation[5] == 1);
  CHECK_FALSE(opened.terminated);
  CHECK(opened.reward == -0.01);
}

TEST_CASE("key_door: the reward and the end are the spec's on every transition") {
  // A smaller floor, so that random walks finish: 4 x 4.
  rewardc::KeyDoorWorld env(rewardc::KeyDoorConfig{4, 3, {0.5, 0.25, 0.25}, 5, 0.01, 4000});
  const auto small = load_example("examples/key_door.rwd", {{"SIZE", 4}});
  rewardc::analyzer::Evaluator small_evaluator(small);
  Rng actions(5);
  int finished = 0;
  int keys = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    auto t = random_episode(env, seed, Rng(actions.next()));
    for (std::size_t i = 0; i < t.rewards.size(); ++i) {
      const auto& before = t.observations[i];
      const auto& after = t.observations[i + 1];
      keys += after[2] - before[2] + after[3] - before[3] + after[4] - before[4];
      REQUIRE(small_evaluator.reward(after, t.actions[i], before) == Approx(t.rewards[i]));
      REQUIRE((small_evaluator.evaluate(small.termination, after, 0) != 0) == t.terminated[i]);
    }
    finished += t.terminated.back() ? 1 : 0;
  }
  CHECK(keys > 0);
  CHECK(finished > 0);
}

// The text views (render): every built-in world draws the agent where its observation puts
// it, north up, and AnyEnvironment passes the view through; a world without one draws
// nothing.
#include <sstream>
#include <string>
#include <vector>

#include <rewardc/fruit.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/sid.hpp>

namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    lines.push_back(line);
  }
  return lines;
}

// Steps `world` at random and checks after each step that row `top - y` of the view has
// `agent` at column `left + scale * x`, where (x, y) are the observation's first two slots.
template <class World>
void check_agent_drawn(World world, std::int32_t top, std::int32_t left, std::int32_t scale,
                       char agent) {
  CHECK(world.render().find("no episode yet") != std::string::npos);
  Rng rng(3);
  world.reset(5);
  for (int step = 0; step < 100; ++step) {
    const std::vector<std::string> lines = lines_of(world.render());
    const auto obs = world.observation();
    const auto row = static_cast<std::size_t>(top - obs[1]);
    REQUIRE(row < lines.size());
    CHECK(lines[row][static_cast<std::size_t>(left + scale * obs[0])] == agent);
    CHECK(lines.back().rfind("step " + std::to_string(step), 0) == 0);
    CHECK(rewardc::AnyEnvironment(world).render() == world.render());
    const rewardc::StepResult r = world.step(static_cast<int>(rng.below(4)));
    if (r.terminated || r.truncated) {
      CHECK(world.render().find("episode over") != std::string::npos);
      break;
    }
  }
}

// An environment without a text view.
struct NoView {
  std::vector<std::int32_t> obs{0};
  rewardc::ObservationLayout slots{rewardc::bool_slot("b")};
  std::span<const std::int32_t> reset(std::uint64_t) { return obs; }
  rewardc::StepResult step(int) { return {obs, 0, true, false}; }
  std::span<const std::int32_t> observation() const { return obs; }
  const rewardc::ObservationLayout& layout() const { return slots; }
  int action_count() const { return 1; }
  std::span<const std::string_view> action_names() const { return names; }
  static constexpr std::array<std::string_view, 1> names = {"go"};
};

}  // namespace

TEST_CASE("render: each world draws the agent where its observation is") {
  check_agent_drawn(rewardc::GridWorld(rewardc::GridWorldConfig{6, 3, 1000}), 5, 0, 1, '@');
  check_agent_drawn(rewardc::FruitWorld(), 9, 0, 1, '@');
  check_agent_drawn(rewardc::KeyDoorWorld(), 7, 0, 1, '@');
  // Taxi: a border line on top, and cells two characters apart after the left wall.
  check_agent_drawn(TaxiWorld(), 5, 1, 2, '@');
}

TEST_CASE("render: the fruit world shows exactly the fruits not eaten") {
  rewardc::FruitWorld world;
  world.reset(9);
  const std::vector<std::string> lines = lines_of(world.render());
  REQUIRE(lines.size() == 11);
  for (std::int32_t i = 0; i < rewardc::FruitWorld::fruit_count; ++i) {
    const Cell c = rewardc::FruitWorld::fruit_cells[static_cast<std::size_t>(i)];
    const char drawn = lines[static_cast<std::size_t>(9 - c.y)][static_cast<std::size_t>(c.x)];
    CHECK(drawn == (world.present(i) && !world.eaten(i) ? 'F' : '.'));
  }
  CHECK(lines[10] == "step 0, eaten 0/5");
}

TEST_CASE("render: SID draws three rows, the car in the nearest") {
  rewardc::SidWorld world;
  world.reset(1);
  const std::vector<std::string> lines = lines_of(world.render());
  REQUIRE(lines.size() == 4);
  CHECK(lines[2][static_cast<std::size_t>(world.car_column())] == '^');
  for (std::int32_t row = 0; row < rewardc::SidWorld::rows; ++row) {
    for (std::int32_t column = 0; column < world.config().world_width; ++column) {
      const char c = lines[static_cast<std::size_t>(2 - row)][static_cast<std::size_t>(column)];
      if (c != '^' && c != 'o' && c != 'O') {
        CHECK((c == '.') == world.is_road(row, column));
      }
    }
  }
}

TEST_CASE("render: an environment without a view renders as nothing behind AnyEnvironment") {
  rewardc::AnyEnvironment env{NoView{}};
  env.reset(0);
  CHECK(env.render().empty());
}
