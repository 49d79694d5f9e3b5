// The fruit world: its layout against examples/fruit.rwd, the fruit cells, eating, ends.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <rewardc/fruit.hpp>
#include <rewardc/rng.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/runtime/environment_support.hpp"

using rewardc::Cell;
using rewardc::FruitConfig;
using rewardc::FruitWorld;
using rewardc::GridAction;
using rewardc::Rng;
using rewardc::testing::load_example;
using rewardc::testing::random_episode;
using rewardc::testing::toward;
using namespace rewardc::testing::grid_moves;

namespace {

bool is_fruit_cell(Cell c) {
  return std::find(FruitWorld::fruit_cells.begin(), FruitWorld::fruit_cells.end(), c) !=
         FruitWorld::fruit_cells.end();
}

}  // namespace

TEST_CASE("fruit: the layout is the spec's, slot for slot") {
  FruitWorld env;
  rewardc::testing::require_matches_spec(env, load_example("examples/fruit.rwd"));
  CHECK(env.layout()[2].name == "present[0]");
  CHECK(env.layout()[12].name == "eaten[0]");
}

TEST_CASE("fruit: the ten possible cells are those of the HRA mini environment") {
  const std::vector<Cell> expected = {{0, 0}, {0, 9}, {1, 2}, {3, 6}, {4, 4},
                                      {5, 7}, {6, 2}, {7, 7}, {8, 8}, {9, 0}};
  CHECK(std::vector<Cell>(FruitWorld::fruit_cells.begin(), FruitWorld::fruit_cells.end()) ==
        expected);
}

TEST_CASE("fruit: five distinct fruits each episode, the start on no fruit cell") {
  FruitWorld env;
  std::vector<int> placed(10, 0);
  std::set<std::pair<int, int>> starts;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    auto observation = env.reset(seed);
    int present = 0;
    for (int i = 0; i < 10; ++i) {
      present += observation[2 + static_cast<std::size_t>(i)];
      placed[static_cast<std::size_t>(i)] += observation[2 + static_cast<std::size_t>(i)];
      CHECK(observation[12 + static_cast<std::size_t>(i)] == 0);
    }
    REQUIRE(present == 5);
    const Cell start{observation[0], observation[1]};
    CHECK_FALSE(is_fruit_cell(start));
    starts.insert({start.x, start.y});
  }
  // Every fruit cell is used, about half of the time; every free cell can be a start.
  for (int count : placed) {
    CHECK(count > 400);
    CHECK(count < 600);
  }
  CHECK(starts.size() == 90);
}

TEST_CASE("fruit: moves and borders are the grid world's") {
  FruitWorld env;
  Rng actions(1);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env.reset(seed);
    Cell position = env.position();
    while (!env.episode_over()) {
      const int action = static_cast<int>(actions.below(4));
      auto result = env.step(action);
      position = rewardc::grid_move(position, action, 10);
      REQUIRE(result.observation[0] == position.x);
      REQUIRE(result.observation[1] == position.y);
      REQUIRE(rewardc::testing::within_layout(result.observation, env.layout()));
    }
  }
}

TEST_CASE("fruit: eating pays 1 once, absent fruit cells pay nothing, the last fruit ends it") {
  FruitWorld env;
  env.reset(2024);
  std::vector<int> present;
  std::vector<int> absent;
  for (int i = 0; i < 10; ++i) {
    (env.present(i) ? present : absent).push_back(i);
  }
  REQUIRE(present.size() == 5);
  // Visit an absent fruit's cell first: nothing to eat there.
  const Cell empty_cell = FruitWorld::fruit_cells[static_cast<std::size_t>(absent[0])];
  double total = 0;
  while (!(env.position() == empty_cell) && !env.episode_over()) {
    total += env.step(toward(env.position(), empty_cell)).reward;
  }
  REQUIRE_FALSE(env.episode_over());
  CHECK_FALSE(env.eaten(absent[0]));
  for (int fruit : present) {
    const Cell target = FruitWorld::fruit_cells[static_cast<std::size_t>(fruit)];
    while (!env.eaten(fruit)) {
      const int before = env.eaten_count();
      auto result = env.step(toward(env.position(), target));
      CHECK(result.reward == env.eaten_count() - before);
      total += result.reward;
      CHECK(result.terminated == (env.eaten_count() == 5));
      CHECK_FALSE(result.truncated);
      if (result.terminated) {
        break;
      }
    }
    // Eaten fruit stays present (placed this episode) and eaten.
    CHECK(env.present(fruit));
    CHECK(env.eaten(fruit));
    if (env.episode_over()) {
      break;
    }
    // Stepping off and back on the eaten fruit's cell pays nothing.
    const Cell here = env.position();
    int off = -1;
    for (int a : {up, down, left, right}) {
      const Cell next = rewardc::grid_move(here, a, 10);
      if (!(next == here) && !is_fruit_cell(next)) {
        off = a;
        break;
      }
    }
    REQUIRE(off >= 0);
    CHECK(env.step(off).reward == 0);
    CHECK(env.step(toward(env.position(), here)).reward == 0);
  }
  CHECK(env.episode_over());
  CHECK(total == 5);
  for (int fruit : absent) {
    CHECK_FALSE(env.eaten(fruit));
  }
  CHECK_THROWS_AS(env.step(up), std::logic_error);
}

TEST_CASE("fruit: truncated after 300 steps") {
  FruitWorld env;
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed);
    // Pace between two free cells next to the start, which never hold fruit.
    const Cell start = env.position();
    int out = -1;
    for (int a : {up, down, left, right}) {
      const Cell next = rewardc::grid_move(start, a, 10);
      if (!(next == start) && !is_fruit_cell(next)) {
        out = a;
        break;
      }
    }
    REQUIRE(out >= 0);
    const int back = out == up ? down : out == down ? up : out == left ? right : left;
    rewardc::StepResult result;
    for (int i = 1; i <= 300; ++i) {
      result = env.step(i % 2 == 1 ? out : back);
      CHECK(result.reward == 0);
      CHECK_FALSE(result.terminated);
      if (i < 300) {
        REQUIRE_FALSE(result.truncated);
      }
    }
    CHECK(result.truncated);
    CHECK(env.steps() == 300);
    CHECK_THROWS_AS(env.step(out), std::logic_error);
  }
}

TEST_CASE("fruit: bad use is refused") {
  FruitWorld env;
  CHECK_THROWS_AS(env.step(up), std::logic_error);
  env.reset(0);
  CHECK_THROWS_AS(env.step(4), std::out_of_range);
  CHECK_THROWS_AS(FruitWorld(FruitConfig{0, 300}), std::invalid_argument);
  CHECK_THROWS_AS(FruitWorld(FruitConfig{11, 300}), std::invalid_argument);
  CHECK_THROWS_AS(FruitWorld(FruitConfig{5, 0}), std::invalid_argument);
  FruitWorld all(FruitConfig{10, 300});
  auto observation = all.reset(3);
  CHECK(
      std::all_of(observation.begin() + 2, observation.begin() + 12, [](int v) { return v == 1; }));
}

TEST_CASE("fruit: the same seed gives the same trajectory, different seeds differ") {
  FruitWorld env;
  auto a = random_episode(env, 17, Rng(5));
  auto b = random_episode(env, 17, Rng(5));
  auto c = random_episode(env, 18, Rng(5));
  CHECK(a == b);
  CHECK_FALSE(a == c);
  CHECK_FALSE(a.observations.front() == c.observations.front());
}

TEST_CASE("fruit: the reward is the spec's, paid once per fruit, transition by transition") {
  const auto model = load_example("examples/fruit.rwd");
  rewardc::analyzer::Evaluator evaluator(model);
  FruitWorld env;
  Rng actions(8);
  double paid = 0;
  for (std::uint64_t seed = 0; seed < 100; ++seed) {
    auto t = random_episode(env, seed, Rng(actions.next()));
    for (std::size_t i = 0; i < t.rewards.size(); ++i) {
      const auto& before = t.observations[i];
      const auto& after = t.observations[i + 1];
      int newly = 0;
      for (std::size_t f = 0; f < 10; ++f) {
        REQUIRE(after[2 + f] == before[2 + f]);    // present is fixed for the episode
        REQUIRE(after[12 + f] >= before[12 + f]);  // eaten is latched
        REQUIRE(after[12 + f] <= after[2 + f]);    // only present fruit is eaten
        newly += after[12 + f] - before[12 + f];
      }
      REQUIRE(t.rewards[i] == newly);
      // The spec pays what the environment pays, on the same transition (became).
      REQUIRE(evaluator.reward(after, t.actions[i], before) == t.rewards[i]);
      paid += t.rewards[i];
    }
    if (!t.terminated.back()) {
      CHECK(t.rewards.size() == 300);
    }
  }
  CHECK(paid > 100);
}

TEST_CASE("fruit: the visited variant's layout") {
  FruitWorld env(FruitConfig{5, 300, rewardc::FruitSensors::visited});
  REQUIRE(env.layout().size() == 22);
  CHECK(env.layout()[0].name == "x");
  CHECK(env.layout()[1].name == "y");
  for (std::size_t i = 0; i < 10; ++i) {
    CHECK(env.layout()[2 + i].name == "present[" + std::to_string(i) + "]");
    CHECK(env.layout()[12 + i].name == "visited[" + std::to_string(i) + "]");
    CHECK(env.layout()[12 + i].values == 2);
  }
  CHECK(FruitWorld().layout()[12].name == "eaten[0]");
  CHECK(FruitConfig{}.sensors == rewardc::FruitSensors::eaten);
}

TEST_CASE("fruit: present[i] && visited[i] is eaten[i], and the variants run alike") {
  FruitWorld eaten_world;
  FruitWorld visited_world(FruitConfig{5, 300, rewardc::FruitSensors::visited});
  Rng actions(3);
  int empty_visits = 0;
  int terminated = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    auto first_e = eaten_world.reset(seed);
    auto first_v = visited_world.reset(seed);
    REQUIRE(std::equal(first_e.begin(), first_e.end(), first_v.begin()));
    while (!eaten_world.episode_over()) {
      REQUIRE_FALSE(visited_world.episode_over());
      const int action = static_cast<int>(actions.below(4));
      const auto before = std::vector<std::int32_t>(visited_world.observation().begin(),
                                                    visited_world.observation().end());
      const auto e = eaten_world.step(action);
      const auto v = visited_world.step(action);
      REQUIRE(e.reward == v.reward);
      REQUIRE(e.terminated == v.terminated);
      REQUIRE(e.truncated == v.truncated);
      REQUIRE(rewardc::testing::within_layout(v.observation, visited_world.layout()));
      for (std::size_t s = 0; s < 12; ++s) {
        REQUIRE(e.observation[s] == v.observation[s]);  // x, y, present
      }
      for (std::int32_t f = 0; f < 10; ++f) {
        const auto i = static_cast<std::size_t>(f);
        const bool present = v.observation[2 + i] != 0;
        const bool visited = v.observation[12 + i] != 0;
        REQUIRE((present && visited) == (e.observation[12 + i] != 0));
        REQUIRE(visited >= (before[12 + i] != 0));  // latched
        REQUIRE(visited_world.visited(f) == visited);
        REQUIRE(eaten_world.visited(f) == visited);
        REQUIRE(visited_world.eaten(f) == (present && visited));
        REQUIRE(eaten_world.eaten(f) == (present && visited));
        empty_visits += !present && visited && before[12 + i] == 0 ? 1 : 0;
      }
    }
    REQUIRE(visited_world.episode_over());
    terminated += visited_world.eaten_count() == 5 ? 1 : 0;
  }
  CHECK(empty_visits > 50);  // the property was tested where the variants differ
  CHECK(terminated > 10);
}

TEST_CASE("fruit: visited is set on an empty fruit cell, and stays") {
  FruitWorld env(FruitConfig{5, 300, rewardc::FruitSensors::visited});
  env.reset(2024);
  int absent = -1;
  for (int i = 0; i < 10 && absent < 0; ++i) {
    absent = env.present(i) ? -1 : i;
  }
  REQUIRE(absent >= 0);
  const auto slot = static_cast<std::size_t>(12 + absent);
  const Cell empty_cell = FruitWorld::fruit_cells[static_cast<std::size_t>(absent)];
  double paid = 0;
  while (!(env.position() == empty_cell)) {
    REQUIRE(env.observation()[slot] == 0);
    paid += env.step(toward(env.position(), empty_cell)).reward;
    REQUIRE_FALSE(env.episode_over());
  }
  CHECK(env.observation()[slot] == 1);
  CHECK(env.visited(absent));
  CHECK_FALSE(env.eaten(absent));
  // Off the cell again: still visited.
  const Cell here = env.position();
  for (int a : {up, down, left, right}) {
    if (!(rewardc::grid_move(here, a, 10) == here) &&
        !is_fruit_cell(rewardc::grid_move(here, a, 10))) {
      env.step(a);
      break;
    }
  }
  CHECK_FALSE(env.position() == here);
  CHECK(env.observation()[slot] == 1);
  CHECK(env.eaten_count() == static_cast<std::int32_t>(paid));
  // A new episode clears it.
  env.reset(2024);
  CHECK(env.observation()[slot] == 0);
  CHECK_FALSE(env.visited(absent));
}

TEST_CASE("fruit: a reset to a given layout, the start on a fruit that is eaten only by a step") {
  FruitWorld env(FruitConfig{5, 300, rewardc::FruitSensors::visited});
  const std::vector<std::int32_t> fruits = {2, 3, 4, 5, 6};
  // Fruit 2's cell (1, 2): HRA's generator may start the agent there (fruit_hra_layouts.hpp).
  auto observation = env.reset(Cell{1, 2}, fruits);
  CHECK(observation[0] == 1);
  CHECK(observation[1] == 2);
  for (int i = 0; i < 10; ++i) {
    const bool placed = std::find(fruits.begin(), fruits.end(), i) != fruits.end();
    CHECK(env.present(i) == placed);
    CHECK_FALSE(env.eaten(i));
    CHECK_FALSE(env.visited(i));
  }
  CHECK(env.step(right).reward == 0);
  CHECK_FALSE(env.eaten(2));
  const auto back = env.step(left);
  CHECK(back.reward == 1);
  CHECK(env.eaten(2));
  CHECK(back.observation[12 + 2] == 1);
  CHECK(env.eaten_count() == 1);

  // On the border a move into it stays put, and eats the fruit under the agent (as HRA's).
  FruitWorld edge;
  edge.reset(Cell{0, 0}, std::vector<std::int32_t>{0, 1, 2, 3, 4});
  CHECK(edge.step(down).reward == 1);
  CHECK(edge.position() == Cell{0, 0});
  CHECK(edge.eaten(0));
  CHECK(edge.steps() == 1);

  // The seeded reset is unchanged by the explicit one between.
  FruitWorld a;
  FruitWorld b;
  a.reset(Cell{3, 3}, std::vector<std::int32_t>{5, 6, 7, 8, 9});
  CHECK(std::vector<std::int32_t>(a.reset(11).begin(), a.reset(11).end()) ==
        std::vector<std::int32_t>(b.reset(11).begin(), b.reset(11).end()));
}

TEST_CASE("fruit: a bad layout is refused") {
  FruitWorld env;
  const std::vector<std::int32_t> five = {0, 1, 2, 3, 4};
  CHECK_THROWS_AS(env.reset(Cell{10, 0}, five), std::invalid_argument);
  CHECK_THROWS_AS(env.reset(Cell{0, -1}, five), std::invalid_argument);
  CHECK_THROWS_AS(env.reset(Cell{5, 5}, std::vector<std::int32_t>{0, 1, 2, 3}),
                  std::invalid_argument);
  CHECK_THROWS_AS(env.reset(Cell{5, 5}, std::vector<std::int32_t>{0, 1, 2, 3, 3}),
                  std::invalid_argument);
  CHECK_THROWS_AS(env.reset(Cell{5, 5}, std::vector<std::int32_t>{0, 1, 2, 3, 10}),
                  std::invalid_argument);
}
