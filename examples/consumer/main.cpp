// The consumer example: the agent rewardc generated from grid.rwd (N = 3 goals on a 5 x 5
// grid), its reward on a few observations, then training on the runtime's grid world with a
// fixed episode seed (the same goal cells every episode) and one greedy episode.
// Exits 1 if a check fails: the module rewards must add up to the reward, and the greedy
// episode of the trained agent must visit every goal.
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>
#include <vector>

#include <rewardc/gridworld.hpp>

#include "grid_agent.hpp"

namespace {

constexpr std::int32_t goals = 3;
constexpr std::int32_t size = 5;
constexpr std::uint64_t episode_seed = 7;
constexpr std::uint64_t training_steps = 20'000;

// The reward of one observation, and whether the module rewards add up to it.
bool show_reward(const char* what, const std::vector<std::int32_t>& obs) {
  const double total = grid::reward(obs.data(), 0);
  double sum = 0.0;
  for (int k = 0; k < grid::module_count; ++k) {
    sum += grid::module_reward(k, obs.data(), 0);
  }
  std::printf("reward(%s) = %.6g\n", what, total);
  if (std::fabs(sum - total) > 1e-12) {
    std::printf("error: the module rewards add up to %.17g, the reward is %.17g\n", sum, total);
    return false;
  }
  return true;
}

}  // namespace

int main() {
  bool ok = true;
  std::printf("grid: %d observation slots, %d actions, %d modules\n", int(grid::slot_count),
              int(grid::action_count), int(grid::module_count));

  // Slots: x, y, visited[0], visited[1], visited[2].
  std::vector<std::int32_t> obs(grid::layout().size(), 0);
  ok &= show_reward("nothing visited", obs);
  obs[2 + 1] = 1;
  ok &= show_reward("goal 1 visited", obs);
  for (std::int32_t i = 0; i < goals; ++i) {
    obs[std::size_t(2 + i)] = 1;
  }
  ok &= show_reward("all visited", obs);

  rewardc::GridWorld world({.size = size, .goals = goals, .step_cap = 100});
  rewardc::AgentConfig config = grid::default_config();
  config.seed = 42;
  // Throws if the world's observation layout is not the spec's.
  grid::Agent agent(grid::Modules{}, world.layout(), config);

  std::int64_t episodes = 0;
  std::int64_t completed = 0;
  std::int32_t action = agent.begin_episode(world.reset(episode_seed));
  for (std::uint64_t step = 0; step < training_steps; ++step) {
    const rewardc::StepResult result = world.step(action);
    action = agent.observe(result.observation, result.terminated);
    if (result.terminated || result.truncated) {
      ++episodes;
      completed += result.terminated ? 1 : 0;
      action = agent.begin_episode(world.reset(episode_seed));
    }
  }
  std::printf("trained %llu steps: %lld episodes, %lld visited every goal\n",
              static_cast<unsigned long long>(training_steps), static_cast<long long>(episodes),
              static_cast<long long>(completed));

  std::span<const std::int32_t> now = world.reset(episode_seed);
  rewardc::StepResult result;
  do {
    result = world.step(agent.greedy(now));
    now = result.observation;
  } while (!result.terminated && !result.truncated);
  std::printf("greedy episode: %d of %d goals in %d steps\n", int(world.visited_count()), goals,
              int(world.steps()));
  if (world.visited_count() != goals) {
    std::printf("error: the trained agent misses goals\n");
    ok = false;
  }
  return ok ? 0 : 1;
}
