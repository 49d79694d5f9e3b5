// The test MDPs' module set with the reward ranges that the arbitration statistics, merging
// and pre-activation scale by, and the one-state tasks those tests share.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <rewardc/arbiter.hpp>
#include <rewardc/learner.hpp>
#include <rewardc/module_set.hpp>

#include "test_mdp.hpp"

namespace rewardc::test {

struct RangedModules : MdpModules {
  std::vector<RewardRange> ranges;
  RewardRange reward_range(std::int32_t, std::int64_t i) const { return ranges[std::size_t(i)]; }
};
static_assert(HasRewardRanges<RangedModules>);

// `states` states (1 unless said), two actions; gamma 0.5 in the tests. Module 0 pays 1 for
// action 0: Q0* = (2, 1). Module 1 pays -3 for action 0 and nothing else: Q1* = (-3, 0).
// Nearest neighbor follows module 0 to action 0, where module 1 gives up 3 of its value scale
// 6; greatest mass (sums -1, 1) takes action 1, where module 0 gives up 1 of its 2.
inline RangedModules conflict_task(int states = 1) {
  RangedModules m;
  m.state_count = states;
  m.actions = 2;
  m.rewards = {[](int, int a) { return a == 0 ? 1.0 : 0.0; },
               [](int, int a) { return a == 0 ? -3.0 : 0.0; }};
  m.ranges = {{0.0, 1.0}, {-3.0, 0.0}};
  return m;
}

// One state, two actions; gamma 0.5. Module 0 as above, Q0* = (2, 1); module 1 pays -3 for
// action 0 and -4 for action 1: Q1* = (-6, -7). Both wish for action 0, so its loss is 0; its
// spec reward, 1 - 3 = -2, is a penalty against the reward's range [-4, -2] (scale 4,
// -2 < -0.1 x 4). Under nearest neighbor module 0 decides, valuing action 0 at 2: a surprise.
// Under greatest mass module 1 decides too, and foresees it (-6 < -0.1 x 4).
inline RangedModules penalty_task() {
  RangedModules m;
  m.state_count = 1;
  m.actions = 2;
  m.rewards = {[](int, int a) { return a == 0 ? 1.0 : 0.0; },
               [](int, int a) { return a == 0 ? -3.0 : -4.0; }};
  m.ranges = {{0.0, 1.0}, {-4.0, -3.0}};
  return m;
}

// Two goals on a line of 6 cells, one at each end (paying 1 and 2), and a step cost that
// depends on the action: with exploration, every arbiter and learner meets conflicts and
// achievements on it.
inline RangedModules two_goals_on_a_line() {
  RangedModules m;
  m.state_count = 6;
  m.actions = 2;
  m.rewards = {[](int n, int) { return n == 0 ? 1.0 : 0.0; },
               [](int n, int) { return n == 5 ? 2.0 : 0.0; },
               [](int, int a) { return a == 0 ? -0.25 : -0.5; }};
  m.ranges = {{0.0, 1.0}, {0.0, 2.0}, {-0.5, -0.25}};
  return m;
}

// The MDP behind the one-state tasks: whatever the action, the next state is the state.
inline const Mdp one_state{1, 2, {1, 1}, {false}};

inline constexpr std::array<ArbiterKind, 3> every_arbiter = {
    ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss};
inline constexpr std::array<LearnerKind, 4> every_learner = {
    LearnerKind::q_learning, LearnerKind::sarsa, LearnerKind::global_greedy, LearnerKind::mean};

}  // namespace rewardc::test
