// docs/codegen.md's example: the agent `rewardc compile examples/gridworld.rwd` generates,
// trained on the runtime's grid world, then one greedy episode. The build compiles and runs it
// as a test (tests/CMakeLists.txt), and a test checks that docs/codegen.md quotes this file.
#include <cstdint>
#include <cstdio>
#include <span>

#include <rewardc/gridworld.hpp>

#include "gridworld_agent.hpp"

int main() {
  rewardc::GridWorld world;  // 20 x 20 with 10 goals: the spec's SIZE and N
  auto agent = gridworld::make_agent(world.layout());
  // The spec senses where the agent is and which goals it has visited, not where the goals
  // are: each module learns where its goal is, so every episode resets the same world.
  const std::uint64_t world_seed = 1;
  int action = agent.begin_episode(world.reset(world_seed));
  for (int step = 0; step < 200000; ++step) {
    rewardc::StepResult r = world.step(action);
    action = agent.observe(r.observation, r.terminated);
    if (r.terminated || r.truncated) {
      action = agent.begin_episode(world.reset(world_seed));
    }
  }

  std::span<const std::int32_t> obs = world.reset(world_seed);
  rewardc::StepResult r;
  int steps = 0;
  do {
    r = world.step(agent.greedy(obs));
    obs = r.observation;
    ++steps;
  } while (!r.terminated && !r.truncated);
  std::printf("greedy episode: %d steps, %s\n", steps,
              r.terminated ? "every goal visited" : "cut off by the step cap");
  return r.terminated ? 0 : 1;
}
