// What the agent tests' small 4 x 4 worlds share: the move, the training loop that records
// the actions taken, and the bit-for-bit comparison of two agents' tables.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include <rewardc/q_table.hpp>

namespace rewardc::test {

// Moves (x, y) on a 4 x 4 board by action a (up, down, left, right), stopping at the edges.
inline void move_on_4x4(std::int32_t& x, std::int32_t& y, std::int32_t a) {
  const std::array<int, 4> dx{0, 0, -1, 1}, dy{1, -1, 0, 0};
  x = std::clamp(x + dx[std::size_t(a)], 0, 3);
  y = std::clamp(y + dy[std::size_t(a)], 0, 3);
}

// Trains `agent` for `steps` transitions of `env` (reset() and step(a, truncated) returning
// terminated, its observation in env.obs), a new episode after each end; the actions taken.
template <class Agent, class World>
std::vector<std::int32_t> run_steps(Agent& agent, World& env, int steps) {
  std::vector<std::int32_t> actions;
  actions.reserve(std::size_t(steps));
  agent.begin_episode(env.reset());
  for (int i = 0; i < steps; ++i) {
    const std::int32_t a = agent.act();
    actions.push_back(a);
    bool truncated = false;
    const bool terminated = env.step(a, truncated);
    agent.observe(env.obs, terminated);
    if (terminated || truncated) {
      agent.begin_episode(env.reset());
    }
  }
  return actions;
}

inline bool bitwise_equal(const QTable& a, const QTable& b) {
  return a.rows() == b.rows() && a.actions() == b.actions() &&
         std::memcmp(a.values().data(), b.values().data(), a.values().size_bytes()) == 0 &&
         std::memcmp(a.visit_counts().data(), b.visit_counts().data(),
                     a.visit_counts().size_bytes()) == 0;
}

}  // namespace rewardc::test
