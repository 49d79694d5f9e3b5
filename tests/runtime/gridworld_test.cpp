// The grid world: its layout against examples/gridworld_latched.rwd, moves, goals, rewards, ends.
#include <catch2/catch.hpp>

#include <algorithm>
#include <set>
#include <stdexcept>
#include <utility>

#include <rewardc/environments.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/rng.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/runtime/environment_support.hpp"

using rewardc::Cell;
using rewardc::GridAction;
using rewardc::GridWorld;
using rewardc::GridWorldConfig;
using rewardc::Rng;
using rewardc::testing::load_example;
using rewardc::testing::random_episode;
using rewardc::testing::toward;
using namespace rewardc::testing::grid_moves;

TEST_CASE("gridworld: the layout is the spec's, slot for slot") {
  GridWorld env;
  rewardc::testing::require_matches_spec(env, load_example("examples/gridworld_latched.rwd"));
  CHECK(env.layout()[2].name == "visited[0]");

  GridWorld small(GridWorldConfig{5, 3, 50});
  rewardc::testing::require_matches_spec(
      small, load_example("examples/gridworld_latched.rwd", {{"N", 3}, {"SIZE", 5}}));
  // A differently sized world does not match the default spec.
  CHECK(rewardc::layout_mismatch(
      rewardc::testing::layout_of(load_example("examples/gridworld_latched.rwd")), small.layout()));
}

TEST_CASE("gridworld: up is y + 1, down y - 1, left x - 1, right x + 1") {
  CHECK(rewardc::grid_move({2, 2}, up, 5) == Cell{2, 3});
  CHECK(rewardc::grid_move({2, 2}, down, 5) == Cell{2, 1});
  CHECK(rewardc::grid_move({2, 2}, left, 5) == Cell{1, 2});
  CHECK(rewardc::grid_move({2, 2}, right, 5) == Cell{3, 2});
}

TEST_CASE("gridworld: moves into the border are no-ops") {
  CHECK(rewardc::grid_move({0, 0}, down, 5) == Cell{0, 0});
  CHECK(rewardc::grid_move({0, 0}, left, 5) == Cell{0, 0});
  CHECK(rewardc::grid_move({4, 4}, up, 5) == Cell{4, 4});
  CHECK(rewardc::grid_move({4, 4}, right, 5) == Cell{4, 4});
  CHECK(rewardc::grid_move({0, 4}, up, 5) == Cell{0, 4});
  CHECK(rewardc::grid_move({0, 4}, right, 5) == Cell{1, 4});
  CHECK(rewardc::grid_move({0, 0}, up, 1) == Cell{0, 0});
}

TEST_CASE("gridworld: the observation follows the moves on a random run") {
  GridWorld env(GridWorldConfig{6, 4, 400});
  Rng actions(7);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    auto first = env.reset(seed);
    Cell position{first[0], first[1]};
    CHECK(env.position() == position);
    while (!env.episode_over()) {
      const int action = static_cast<int>(actions.below(4));
      auto result = env.step(action);
      position = rewardc::grid_move(position, action, 6);
      REQUIRE(result.observation[0] == position.x);
      REQUIRE(result.observation[1] == position.y);
      REQUIRE(rewardc::testing::within_layout(result.observation, env.layout()));
    }
  }
}

TEST_CASE("gridworld: goals are distinct, the start is on none, every cell can be drawn") {
  GridWorld env(GridWorldConfig{4, 5, 100});
  std::set<std::pair<int, int>> goal_cells;
  std::set<std::pair<int, int>> start_cells;
  for (std::uint64_t seed = 0; seed < 500; ++seed) {
    auto observation = env.reset(seed);
    std::set<std::pair<int, int>> goals;
    for (const Cell& goal : env.goals()) {
      CHECK(goal.x >= 0);
      CHECK(goal.x < 4);
      CHECK(goal.y >= 0);
      CHECK(goal.y < 4);
      goals.insert({goal.x, goal.y});
      goal_cells.insert({goal.x, goal.y});
    }
    REQUIRE(goals.size() == 5);
    CHECK_FALSE(goals.count({env.position().x, env.position().y}));
    start_cells.insert({env.position().x, env.position().y});
    CHECK(std::all_of(observation.begin() + 2, observation.end(), [](int v) { return v == 0; }));
    CHECK(env.visited_count() == 0);
  }
  CHECK(goal_cells.size() == 16);
  CHECK(start_cells.size() == 16);
}

TEST_CASE("gridworld: goals latch, pay 1/N once, and the last one ends the episode") {
  GridWorld env(GridWorldConfig{8, 4, 10000});
  env.reset(42);
  const std::vector<Cell> goals(env.goals().begin(), env.goals().end());
  double total = 0;
  for (std::size_t g = 0; g < goals.size(); ++g) {
    // Walk to goal g; the walk may cross later goals, which then pay on the way.
    while (!env.visited(static_cast<std::int32_t>(g))) {
      const std::int32_t before = env.visited_count();
      auto result = env.step(toward(env.position(), goals[g]));
      const std::int32_t newly = env.visited_count() - before;
      CHECK(result.reward == newly / 4.0);
      total += result.reward;
      CHECK(result.terminated == (env.visited_count() == 4));
      CHECK_FALSE(result.truncated);
      if (result.terminated) {
        break;
      }
    }
    CHECK(env.visited(static_cast<std::int32_t>(g)));
    if (env.episode_over()) {
      break;
    }
    // Stepping off and back on pays nothing, and the goal stays visited.
    const Cell here = env.position();
    int off = up;
    for (int a : {up, down, left, right}) {
      const Cell next = rewardc::grid_move(here, a, 8);
      if (!(next == here) && std::find(goals.begin(), goals.end(), next) == goals.end()) {
        off = a;
        break;
      }
    }
    auto away = env.step(off);
    CHECK(away.reward == 0);
    CHECK(away.observation[2 + g] == 1);
    auto back = env.step(toward(env.position(), here));
    CHECK(env.position() == here);
    CHECK(back.reward == 0);
    CHECK(back.observation[2 + g] == 1);
  }
  CHECK(env.episode_over());
  CHECK(env.visited_count() == 4);
  CHECK(total == Approx(1.0));
  CHECK_THROWS_AS(env.step(up), std::logic_error);
}

TEST_CASE("gridworld: truncated at the step cap, not before") {
  GridWorld env(GridWorldConfig{10, 1, 3});
  for (std::uint64_t seed = 0; seed < 30; ++seed) {
    env.reset(seed);
    const Cell goal = env.goals()[0];
    // Oscillate between the start and a neighbour that is not the goal.
    const Cell start = env.position();
    int out = -1;
    for (int a : {up, down, left, right}) {
      const Cell next = rewardc::grid_move(start, a, 10);
      if (!(next == start) && !(next == goal)) {
        out = a;
        break;
      }
    }
    REQUIRE(out >= 0);
    const int back = out == up ? down : out == down ? up : out == left ? right : left;
    auto s1 = env.step(out);
    auto s2 = env.step(back);
    CHECK_FALSE(s1.truncated);
    CHECK_FALSE(s2.truncated);
    CHECK_FALSE(env.episode_over());
    auto s3 = env.step(out);
    CHECK(s3.truncated);
    CHECK_FALSE(s3.terminated);
    CHECK(env.steps() == 3);
    CHECK_THROWS_AS(env.step(out), std::logic_error);
    // reset starts a fresh episode.
    env.reset(seed + 100);
    CHECK(env.steps() == 0);
    CHECK_NOTHROW(env.step(out));
  }
}

TEST_CASE("gridworld: reaching the last goal on the cap's step terminates, not truncates") {
  // One goal at distance d and a cap of exactly d steps.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    GridWorld probe(GridWorldConfig{6, 1, 1000});
    probe.reset(seed);
    const std::int32_t d = rewardc::grid_distance(probe.position(), probe.goals()[0]);
    GridWorld env(GridWorldConfig{6, 1, d});
    env.reset(seed);
    rewardc::StepResult result;
    for (std::int32_t i = 0; i < d; ++i) {
      result = env.step(toward(env.position(), env.goals()[0]));
    }
    CHECK(result.terminated);
    CHECK_FALSE(result.truncated);
    CHECK(result.reward == 1.0);
  }
}

TEST_CASE("gridworld: bad use is refused") {
  GridWorld env(GridWorldConfig{5, 2, 10});
  CHECK_THROWS_AS(env.step(up), std::logic_error);
  env.reset(1);
  CHECK_THROWS_AS(env.step(4), std::out_of_range);
  CHECK_THROWS_AS(env.step(-1), std::out_of_range);
  CHECK_THROWS_AS(GridWorld(GridWorldConfig{0, 1, 10}), std::invalid_argument);
  CHECK_THROWS_AS(GridWorld(GridWorldConfig{3, 9, 10}), std::invalid_argument);
  CHECK_NOTHROW(GridWorld(GridWorldConfig{3, 8, 10}));
  CHECK_THROWS_AS(GridWorld(GridWorldConfig{3, 0, 10}), std::invalid_argument);
  CHECK_THROWS_AS(GridWorld(GridWorldConfig{3, 2, 0}), std::invalid_argument);
}

TEST_CASE("gridworld: the same seed gives the same trajectory, different seeds differ") {
  GridWorld env(GridWorldConfig{6, 3, 200});
  auto a = random_episode(env, 5, Rng(99));
  const std::vector<Cell> goals_a(env.goals().begin(), env.goals().end());
  auto b = random_episode(env, 5, Rng(99));
  const std::vector<Cell> goals_b(env.goals().begin(), env.goals().end());
  CHECK(a == b);
  CHECK(goals_a == goals_b);
  auto c = random_episode(env, 6, Rng(99));
  const std::vector<Cell> goals_c(env.goals().begin(), env.goals().end());
  CHECK_FALSE(a == c);
  CHECK_FALSE(goals_a == goals_c);
}

TEST_CASE("gridworld: the reward is the spec's achievement reward, goal by goal") {
  const auto model = load_example("examples/gridworld_latched.rwd", {{"N", 3}, {"SIZE", 5}});
  rewardc::analyzer::Evaluator evaluator(model);
  GridWorld env(GridWorldConfig{5, 3, 300});
  Rng actions(3);
  int paid = 0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    auto t = random_episode(env, seed, Rng(actions.next()));
    for (std::size_t i = 0; i < t.rewards.size(); ++i) {
      const auto& before = t.observations[i];
      const auto& after = t.observations[i + 1];
      int newly = 0;
      for (std::size_t g = 2; g < after.size(); ++g) {
        REQUIRE(after[g] >= before[g]);  // latched
        newly += after[g] - before[g];
      }
      paid += newly;
      REQUIRE(t.rewards[i] == newly / 3.0);
      // The spec's per-state reward rises by exactly what the environment paid.
      REQUIRE(evaluator.reward(after, t.actions[i]) - evaluator.reward(before, t.actions[i]) ==
              Approx(t.rewards[i]).margin(1e-12));
    }
    if (t.terminated.back()) {
      CHECK(evaluator.reward(t.observations.back(), 0) == Approx(1.0));
    }
  }
  CHECK(paid > 50);  // the run did reach goals
}

TEST_CASE("gridworld: the type-erased wrapper forwards to the environment") {
  auto env = rewardc::make_environment("gridworld");
  REQUIRE(env);
  CHECK(env->action_count() == 4);
  CHECK(env->layout().size() == 12);
  GridWorld direct;
  auto a = env->reset(11);
  auto b = direct.reset(11);
  CHECK(std::vector<std::int32_t>(a.begin(), a.end()) ==
        std::vector<std::int32_t>(b.begin(), b.end()));
  auto sa = env->step(right);
  auto sb = direct.step(right);
  CHECK(std::vector<std::int32_t>(sa.observation.begin(), sa.observation.end()) ==
        std::vector<std::int32_t>(sb.observation.begin(), sb.observation.end()));
  CHECK_FALSE(rewardc::make_environment("grid"));
  CHECK(rewardc::environment_names().size() == 5);
}
