// The fruit world: its layout against examples/fruit.rwd, the fruit cells, eating, ends.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <utility>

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

namespace {

constexpr int up = static_cast<int>(GridAction::up);
constexpr int down = static_cast<int>(GridAction::down);
constexpr int left = static_cast<int>(GridAction::left);
constexpr int right = static_cast<int>(GridAction::right);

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

TEST_CASE("fruit: the reward is the spec's achievement reward, fruit by fruit") {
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
      REQUIRE(evaluator.reward(after, t.actions[i]) - evaluator.reward(before, t.actions[i]) ==
              t.rewards[i]);
      paid += t.rewards[i];
    }
    if (t.terminated.back()) {
      CHECK(evaluator.reward(t.observations.back(), 0) == 5);
    } else {
      CHECK(t.rewards.size() == 300);
    }
  }
  CHECK(paid > 100);
}
