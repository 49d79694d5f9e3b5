// A 4 x 4 grid for relabelled learning: two goal cells, each holding its goal in some episodes
// only. Observation: x, y, present[0], present[1], visited[0], visited[1]; visited[i] latches
// when the agent first stands on goal i's cell, goal or none, so that its dynamics do not
// depend on present[i] and a goal module may relabel present[i]. Actions: up, down, left,
// right. Both as the code generator would emit them (StaticModules) and as a run-time module
// set, whose agents must learn bit for bit alike.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

#include <rewardc/modular_agent.hpp>
#include <rewardc/rng.hpp>

#include "small_worlds.hpp"

namespace rewardc::test::relabel {

inline ObservationLayout layout() {
  return {{"x", 4, 0},          {"y", 4, 0},          {"present[0]", 2, 0},
          {"present[1]", 2, 0}, {"visited[0]", 2, 0}, {"visited[1]", 2, 0}};
}

// Goal i's reward present[i] * visited[i], over x, y, present[i], visited[i].
struct Goal {
  static constexpr std::uint64_t states = 4 * 4 * 2 * 2;
  static constexpr std::int64_t family_size = 2;
  static constexpr bool achievement = true;
  static constexpr std::int32_t achievement_slot(std::int64_t i) { return std::int32_t(4 + i); }
  static constexpr bool relabels = true;
  static constexpr std::int32_t relabel_slot(std::int64_t i) { return std::int32_t(2 + i); }
  static constexpr std::uint64_t state_of(std::int32_t x, std::int32_t y, std::int32_t present,
                                          std::int32_t visited) {
    return std::uint64_t(((x * 4 + y) * 2 + present) * 2 + visited);
  }
  static std::uint64_t index(Observation obs, std::int64_t i) {
    return state_of(obs[0], obs[1], obs[std::size_t(2 + i)], obs[std::size_t(4 + i)]);
  }
  static double reward(Observation obs, std::int32_t, std::int64_t i) {
    return obs[std::size_t(2 + i)] != 0 && obs[std::size_t(4 + i)] != 0 ? 1.0 : 0.0;
  }
  static constexpr RewardRange reward_range(std::int64_t) { return {0.0, 1.0}; }
};
// No `relabels`: relabels nothing.
struct StepCost {
  static constexpr std::uint64_t states = 1;
  static constexpr std::int64_t family_size = 1;
  static constexpr bool achievement = false;
  static std::uint64_t index(Observation, std::int64_t) { return 0; }
  static double reward(Observation, std::int32_t, std::int64_t) { return -0.01; }
  static constexpr RewardRange reward_range(std::int64_t) { return {-0.01, -0.01}; }
};
// The world's end, as a spec declares it: every placed goal's cell visited. A relabelled update
// ends where this says it does on the relabelled observation.
inline bool every_placed_goal_visited(Observation obs) {
  return (obs[2] == 0 || obs[4] != 0) && (obs[3] == 0 || obs[5] != 0);
}
inline constexpr std::array<std::int32_t, 4> end_slots = {2, 3, 4, 5};

struct Task {
  static constexpr std::int32_t action_count = 4;
  static ObservationLayout layout() { return relabel::layout(); }
  static constexpr TerminationKind termination_kind = TerminationKind::when;
  static bool terminates(Observation obs) { return every_placed_goal_visited(obs); }
  static constexpr const auto& termination_slots = end_slots;
};
using Static = StaticModules<Task, Goal, StepCost>;

// Goal i paid once, on the step that visits its cell while it is present:
// present[i] * became(visited[i]), a transition reward over the same sensors.
struct GoalOnce : Goal {
  static constexpr bool pays_once = true;
  static constexpr bool reads_previous = true;
  static double reward(Observation previous, Observation obs, std::int32_t, std::int64_t i) {
    const auto visited = std::size_t(4 + i);
    return obs[std::size_t(2 + i)] != 0 && obs[visited] != 0 && previous[visited] == 0 ? 1.0 : 0.0;
  }
};
using StaticOnce = StaticModules<Task, GoalOnce, StepCost>;

// The same modules at run time: nothing is a constant expression, as in the compiler's
// interpreting module set.
struct Dynamic {
  std::int32_t group_count() const { return 2; }
  std::int64_t family_size(std::int32_t g) const { return g == 0 ? 2 : 1; }
  std::uint64_t states(std::int32_t g) const { return g == 0 ? Goal::states : 1; }
  std::int32_t achievement_slot(std::int32_t g, std::int64_t i) const {
    return g == 0 ? std::int32_t(4 + i) : -1;
  }
  std::int32_t relabel_slot(std::int32_t g, std::int64_t i) const {
    return g == 0 ? std::int32_t(2 + i) : -1;
  }
  std::int32_t action_count() const { return 4; }
  ObservationLayout layout() const { return relabel::layout(); }
  std::uint64_t index(std::int32_t g, std::int64_t i, Observation obs) const {
    return g == 0 ? Goal::index(obs, i) : 0;
  }
  double reward(std::int32_t g, std::int64_t i, Observation obs, std::int32_t a) const {
    return g == 0 ? Goal::reward(obs, a, i) : StepCost::reward(obs, a, i);
  }
  RewardRange reward_range(std::int32_t g, std::int64_t i) const {
    return g == 0 ? Goal::reward_range(i) : StepCost::reward_range(i);
  }
  TerminationKind termination_kind() const { return TerminationKind::when; }
  bool terminates(Observation obs) const { return every_placed_goal_visited(obs); }
  std::span<const std::int32_t> termination_slots() const { return end_slots; }
};

// Goal 0 at (0, 3), goal 1 at (3, 0). Each episode places goal i with probability
// presence[i] (at least one goal: goal 1 when the draw places none); it terminates when every
// placed goal's cell has been visited.
struct World {
  std::array<std::int32_t, 6> obs{};
  std::array<double, 2> presence{0.5, 0.5};
  int t = 0;
  Rng rng;
  explicit World(std::uint64_t seed) : rng(seed, 11) {}
  Observation reset() {
    obs = {std::int32_t(rng.below(4)), std::int32_t(rng.below(4)), 0, 0, 0, 0};
    obs[2] = rng.uniform() < presence[0] ? 1 : 0;
    obs[3] = rng.uniform() < presence[1] ? 1 : 0;
    if (obs[2] == 0 && obs[3] == 0) {
      obs[3] = 1;
    }
    t = 0;
    mark();
    return obs;
  }
  void mark() {
    obs[4] |= obs[0] == 0 && obs[1] == 3;
    obs[5] |= obs[0] == 3 && obs[1] == 0;
  }
  // Returns terminated; sets truncated after 40 steps.
  bool step(std::int32_t a, bool& truncated) {
    move_on_4x4(obs[0], obs[1], a);
    mark();
    truncated = ++t == 40;
    return every_placed_goal_visited(obs);
  }
};

inline AgentConfig config(std::uint64_t seed, bool relabel) {
  AgentConfig c;
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.2};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.2));
  c.seed = seed;
  c.relabel = relabel;
  return c;
}

}  // namespace rewardc::test::relabel
