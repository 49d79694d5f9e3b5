// ModularAgent over StaticModules (what generated code will look like) and over run-time
// module sets: layout check, achievements, active sets, determinism, no allocation per step.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <new>
#include <vector>

#include <rewardc/modular_agent.hpp>

#include "ranged_tasks.hpp"
#include "relabel_world.hpp"
#include "small_worlds.hpp"
#include "test_mdp.hpp"
#include "tests/support/tables.hpp"

// Counts every allocation of the test program, to show a step allocates nothing.
namespace {
std::atomic<std::uint64_t> allocations{0};
}
// Out of line too: inlined, its malloc() would meet the sized delete below, and GCC 12 calls
// that pair mismatched.
[[gnu::noinline]] void* operator new(std::size_t size) {
  ++allocations;
  if (void* p = std::malloc(size ? size : 1)) {
    return p;
  }
  throw std::bad_alloc();
}
// The nothrow form too (Catch2 uses it): otherwise it stays the library's, and the deletes
// below would free() what the library's new allocated (AddressSanitizer: alloc-dealloc
// mismatch).
[[gnu::noinline]] void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++allocations;
  return std::malloc(size ? size : 1);
}
// Out of line, so the compiler does not pair the inlined free() with a built-in new.
[[gnu::noinline]] void operator delete(void* p) noexcept {
  std::free(p);
}
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

using namespace rewardc;
using rewardc::test::bitwise_equal;
using rewardc::test::total_visits;

namespace {

// A 4 x 4 grid with goals at (0, 3) and (3, 0), as the code generator would emit it.
// Observation: x, y, visited[0], visited[1]. Actions: up, down, left, right.
struct Goal {
  static constexpr std::uint64_t states = 4 * 4 * 2;
  static constexpr std::int64_t family_size = 2;
  static constexpr bool achievement = true;
  static constexpr std::int32_t achievement_slot(std::int64_t i) { return std::int32_t(2 + i); }
  static std::uint64_t index(Observation obs, std::int64_t i) {
    return std::uint64_t((obs[0] * 4 + obs[1]) * 2 + obs[std::size_t(2 + i)]);
  }
  static double reward(Observation obs, std::int32_t, std::int64_t i) {
    return obs[std::size_t(2 + i)] != 0 ? 1.0 : 0.0;
  }
  static constexpr RewardRange reward_range(std::int64_t) { return {0.0, 1.0}; }
};
struct StepCost {
  static constexpr std::uint64_t states = 1;
  static constexpr std::int64_t family_size = 1;
  static constexpr bool achievement = false;
  static std::uint64_t index(Observation, std::int64_t) { return 0; }
  static double reward(Observation, std::int32_t, std::int64_t) { return -0.01; }
  static constexpr RewardRange reward_range(std::int64_t) { return {-0.01, -0.01}; }
};
struct Task {
  static constexpr std::int32_t action_count = 4;
  static ObservationLayout layout() {
    return {{"x", 4, 0}, {"y", 4, 0}, {"visited[0]", 2, 0}, {"visited[1]", 2, 0}};
  }
};
using GridModules = StaticModules<Task, Goal, StepCost>;
static_assert(ModuleSet<GridModules> && HasRewardRanges<GridModules>);
static_assert(GridModules::reward_range(1, 0).low == -0.01);

struct Grid {
  std::array<std::int32_t, 4> obs{};
  int t = 0;
  Rng rng;
  explicit Grid(std::uint64_t seed) : rng(seed, 7) {}
  Observation reset() {
    obs = {std::int32_t(rng.below(4)), std::int32_t(rng.below(4)), 0, 0};
    t = 0;
    mark();
    return obs;
  }
  void mark() {
    obs[2] |= obs[0] == 0 && obs[1] == 3;
    obs[3] |= obs[0] == 3 && obs[1] == 0;
  }
  // Returns terminated; sets truncated after 40 steps.
  bool step(std::int32_t a, bool& truncated) {
    test::move_on_4x4(obs[0], obs[1], a);
    mark();
    truncated = ++t == 40;
    return obs[2] && obs[3];
  }
};

AgentConfig grid_config(std::uint64_t seed) {
  AgentConfig c;
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.2};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.2));
  c.seed = seed;
  return c;
}

std::vector<std::int32_t> run(ModularAgent<GridModules>& agent, std::uint64_t seed, int steps) {
  Grid env(seed);
  return test::run_steps(agent, env, steps);
}

template <class Agent>
std::vector<std::int32_t> run_on_grid(Agent& agent, std::uint64_t seed, int steps) {
  Grid env(seed);
  return test::run_steps(agent, env, steps);
}

// The same grid with transition rewards, as the code generator emits them for
// `sum(i : 0 .. 1) became(visited[i]) + 0.1 * (x - prev(x))`: each goal pays 1 once, on the
// step that visits it (a pay-once achievement), and a step right pays 0.1, one left costs it.
struct GoalOnce {
  static constexpr std::uint64_t states = 4 * 4 * 2;
  static constexpr std::int64_t family_size = 2;
  static constexpr bool achievement = true;
  static constexpr std::int32_t achievement_slot(std::int64_t i) { return std::int32_t(2 + i); }
  static constexpr bool pays_once = true;
  static constexpr bool reads_previous = true;
  static std::uint64_t index(Observation obs, std::int64_t i) { return Goal::index(obs, i); }
  static double reward(Observation previous, Observation obs, std::int32_t, std::int64_t i) {
    const auto s = std::size_t(2 + i);
    return obs[s] != 0 && previous[s] == 0 ? 1.0 : 0.0;
  }
  static constexpr RewardRange reward_range(std::int64_t) { return {0.0, 1.0}; }
};
struct Rightward {
  static constexpr std::uint64_t states = 4;
  static constexpr std::int64_t family_size = 1;
  static constexpr bool achievement = false;
  static constexpr bool reads_previous = true;
  static std::uint64_t index(Observation obs, std::int64_t) { return std::uint64_t(obs[0]); }
  static double reward(Observation previous, Observation obs, std::int32_t, std::int64_t) {
    return 0.1 * double(obs[0] - previous[0]);
  }
  static constexpr RewardRange reward_range(std::int64_t) { return {-0.1, 0.1}; }
};
using TransitionModules = StaticModules<Task, GoalOnce, Rightward, StepCost>;
static_assert(HasTransitionRewards<TransitionModules> &&
              HasPayOnceAchievements<TransitionModules> && FixedPayOnce<TransitionModules>);
static_assert(TransitionModules::achievement_pays_once(0) &&
              !TransitionModules::achievement_pays_once(1));
// Without either, StaticModules offers neither, and the agent keeps no previous observation.
static_assert(!HasTransitionRewards<GridModules> && !HasPayOnceAchievements<GridModules>);
static_assert(!StaticModule<Goal> || !StaticModuleReadsPrevious<Goal>);

// The same at run time: nothing is a constant expression.
struct TransitionRun {
  std::int32_t group_count() const { return 3; }
  std::int64_t family_size(std::int32_t g) const { return g == 0 ? 2 : 1; }
  std::uint64_t states(std::int32_t g) const { return g == 0 ? 32 : g == 1 ? 4 : 1; }
  std::int32_t achievement_slot(std::int32_t g, std::int64_t i) const {
    return g == 0 ? std::int32_t(2 + i) : -1;
  }
  bool achievement_pays_once(std::int32_t g) const { return g == 0; }
  std::int32_t action_count() const { return 4; }
  ObservationLayout layout() const { return Task::layout(); }
  std::uint64_t index(std::int32_t g, std::int64_t i, Observation obs) const {
    return g == 0 ? GoalOnce::index(obs, i) : g == 1 ? Rightward::index(obs, i) : 0;
  }
  double reward(std::int32_t g, std::int64_t i, Observation obs, std::int32_t a) const {
    return transition_reward(g, i, obs, obs, a);
  }
  double transition_reward(std::int32_t g, std::int64_t i, Observation previous, Observation obs,
                           std::int32_t a) const {
    return g == 0   ? GoalOnce::reward(previous, obs, a, i)
           : g == 1 ? Rightward::reward(previous, obs, a, i)
                    : StepCost::reward(obs, a, i);
  }
  RewardRange reward_range(std::int32_t g, std::int64_t i) const {
    return g == 0   ? GoalOnce::reward_range(i)
           : g == 1 ? Rightward::reward_range(i)
                    : StepCost::reward_range(i);
  }
};
static_assert(HasTransitionRewards<TransitionRun> && HasPayOnceAchievements<TransitionRun> &&
              !FixedShape<TransitionRun>);

}  // namespace

TEST_CASE("StaticModules exposes compile-time modules as a ModuleSet") {
  GridModules m;
  CHECK(m.group_count() == 2);
  CHECK(m.family_size(0) == 2);
  CHECK(m.family_size(1) == 1);
  CHECK(m.states(0) == 32);
  CHECK(m.states(1) == 1);
  CHECK(m.achievement_slot(0, 0) == 2);
  CHECK(m.achievement_slot(0, 1) == 3);
  CHECK(m.achievement_slot(1, 0) == -1);
  const std::array<std::int32_t, 4> obs{2, 1, 0, 1};
  CHECK(m.index(0, 0, obs) == (2 * 4 + 1) * 2 + 0);
  CHECK(m.index(0, 1, obs) == (2 * 4 + 1) * 2 + 1);
  CHECK(m.index(1, 0, obs) == 0);
  CHECK(m.reward(0, 0, obs, 3) == 0.0);
  CHECK(m.reward(0, 1, obs, 3) == 1.0);
  CHECK(m.reward(1, 0, obs, 3) == -0.01);
  static_assert(GridModules::states(0) == 32);
}

TEST_CASE("transition rewards are read on the observation the agent saw last") {
  TransitionModules m;
  const std::array<std::int32_t, 4> before{1, 3, 0, 0};
  const std::array<std::int32_t, 4> after{0, 3, 1, 0};
  CHECK(m.transition_reward(0, 0, before, after, 2) == 1.0);
  CHECK(m.transition_reward(0, 0, after, after, 2) == 0.0);
  CHECK(m.transition_reward(1, 0, before, after, 2) == -0.1);
  CHECK(m.transition_reward(2, 0, before, after, 2) == -0.01);
  // The one-observation form: no predecessor, prev reads the observation itself.
  CHECK(m.reward(0, 0, after, 2) == 0.0);
  CHECK(m.reward(1, 0, after, 2) == 0.0);

  const double alpha = 0.5;
  for (bool fixed : {true, false}) {
    INFO((fixed ? "StaticModules" : "a run-time module set"));
    AgentConfig c = grid_config(1);
    c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, alpha};
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
    auto check = [&](auto agent) {
      QTable& right = agent.tables()[1];
      agent.begin_episode(std::array<std::int32_t, 4>{1, 0, 0, 0});
      agent.override_action(3);
      agent.observe(std::array<std::int32_t, 4>{2, 0, 0, 0}, false);
      agent.override_action(3);
      agent.observe(std::array<std::int32_t, 4>{3, 0, 0, 0}, false);
      agent.override_action(2);
      agent.observe(std::array<std::int32_t, 4>{2, 0, 0, 0}, false);
      // Each step's reward is 0.1 times its own move: the second reads x = 2 before it, not
      // the episode's first x = 1 (which would pay 0.2), nor x = 3 itself (0). The third,
      // left, costs 0.1 and bootstraps on x = 2's 0.05 (the second's update).
      CHECK(right.q(0, 1, 3) == float(alpha * 0.1));
      CHECK(right.q(0, 2, 3) == float(alpha * 0.1));
      CHECK(right.q(0, 3, 2) == Approx(alpha * (-0.1 + 0.9 * 0.05)));
      // A new episode starts from its own first observation, not the last one's x = 2.
      agent.begin_episode(std::array<std::int32_t, 4>{0, 0, 0, 0});
      agent.override_action(3);
      agent.observe(std::array<std::int32_t, 4>{1, 0, 0, 0}, false);
      CHECK(right.q(0, 0, 3) == Approx(alpha * (0.1 + 0.9 * 0.05)));
    };
    if (fixed) {
      check(ModularAgent(TransitionModules{}, Task::layout(), c));
    } else {
      check(ModularAgent(TransitionRun{}, Task::layout(), c));
    }
  }

  // Generated and run-time module sets learn bit for bit alike, with every learner and
  // arbiter, the statistics on and off.
  for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                              LearnerKind::global_greedy, LearnerKind::mean}) {
    for (bool measured : {false, true}) {
      INFO(learner_name(learner) << (measured ? ", measured" : ""));
      AgentConfig c = grid_config(4);
      c.learner.kind = learner;
      c.arbitration.enabled = measured;
      ModularAgent fixed(TransitionModules{}, Task::layout(), c);
      ModularAgent runtime(TransitionRun{}, Task::layout(), c);
      CHECK(run_on_grid(fixed, 6, 5000) == run_on_grid(runtime, 6, 5000));
      for (std::size_t g = 0; g < 3; ++g) {
        CHECK(bitwise_equal(fixed.tables()[g], runtime.tables()[g]));
      }
      CHECK(fixed.rng() == runtime.rng());
      // Read on one observation alone, 0.1 * (x - prev(x)) would be 0 everywhere.
      CHECK(std::ranges::any_of(fixed.tables()[1].values(), [](float q) { return q > 0.0f; }));
    }
  }
}

TEST_CASE("a pay-once achievement is paid r at its goal, and allows gamma 1") {
  const double alpha = 0.5;
  for (double gamma : {0.9, 1.0}) {
    INFO("gamma " << gamma);
    AgentConfig c = grid_config(1);
    c.learner = {LearnerKind::q_learning, gamma, StepSizeKind::constant, alpha};
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
    ModularAgent agent(TransitionModules{}, Task::layout(), c);
    QTable& goals = agent.tables()[0];
    goals.q(0, 7, 0) = 100;  // where left leads: a bootstrap would see it
    agent.begin_episode(std::array<std::int32_t, 4>{1, 3, 0, 0});
    agent.override_action(2);
    agent.observe(std::array<std::int32_t, 4>{0, 3, 1, 0}, false);
    // Terminal, and the reward 1 itself: 0 + 0.5 (1 - 0) = 0.5, not 0.5 / (1 - gamma).
    CHECK(goals.q(0, 14, 2) == float(alpha * 1.0));
    CHECK_FALSE(agent.module_voting(0));
    // Achieved, it learns no more.
    agent.override_action(3);
    agent.observe(std::array<std::int32_t, 4>{1, 3, 1, 0}, false);
    CHECK(goals.visits(0, 6, 3) == 0);
    CHECK(goals.visits(0, 7, 3) == 0);
    CHECK(total_visits(goals) == 3);  // goal 0 once, goal 1 twice
  }
  // The latched goals of GridModules still pay 1 / (1 - gamma), and refuse gamma 1; so does a
  // set with one latched achievement beside a pay-once one.
  AgentConfig one = grid_config(1);
  one.learner.gamma = 1.0;
  CHECK_THROWS_WITH(ModularAgent(GridModules{}, Task::layout(), one),
                    Catch::Contains("gamma 1 with a latched achievement"));
  CHECK_THROWS_AS(ModularAgent(StaticModules<Task, GoalOnce, Goal>{}, Task::layout(), one),
                  std::invalid_argument);
  CHECK_NOTHROW(ModularAgent(TransitionRun{}, Task::layout(), one));
}

TEST_CASE("the agent lays out one table per group") {
  ModularAgent agent(GridModules{}, Task::layout(), grid_config(1));
  REQUIRE(agent.tables().size() == 2);
  CHECK(agent.tables()[0].rows() == 64);
  CHECK(agent.tables()[0].actions() == 4);
  CHECK(agent.tables()[1].rows() == 1);
  REQUIRE(agent.module_count() == 3);
  CHECK(agent.module(1).group == 0);
  CHECK(agent.module(1).member == 1);
  CHECK(agent.module(1).achievement_slot == 3);
  CHECK(agent.module(2).group == 1);
  // Member 1's row for state s is row 32 + s of the family's block.
  agent.tables()[0].q(1, 5, 2) = 7;
  CHECK(agent.tables()[0].values()[37 * 4 + 2] == 7.0f);
}

TEST_CASE("a layout mismatch is refused with the first differing sensor") {
  ObservationLayout wrong = Task::layout();
  wrong[1].values = 5;
  try {
    ModularAgent agent(GridModules{}, wrong, grid_config(1));
    FAIL("the agent accepted a mismatched layout");
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    CHECK(what.find("does not match") != std::string::npos);
    CHECK(what.find("observation slot 1") != std::string::npos);
    CHECK(what.find("'y' (0 .. 4)") != std::string::npos);
  }
  ObservationLayout shorter = Task::layout();
  shorter.pop_back();
  CHECK_THROWS_AS(ModularAgent(GridModules{}, shorter, grid_config(1)), std::invalid_argument);
  ModularAgent agent(GridModules{}, Task::layout(), grid_config(1));
  const std::array<std::int32_t, 3> short_obs{0, 0, 0};
  CHECK_THROWS_AS(agent.begin_episode(short_obs), std::invalid_argument);
}

TEST_CASE("an achieved module's last update is terminal, then it neither learns nor votes") {
  AgentConfig c = grid_config(1);
  c.arbiter = ArbiterKind::nearest_neighbor;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.5};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  ModularAgent agent(GridModules{}, Task::layout(), c);
  QTable& goals = agent.tables()[0];
  // At (1, 3), nothing visited (state 14): goal 0 wants left (4), goal 1 right (1).
  goals.q(0, 14, 2) = 4;
  goals.q(1, 14, 3) = 1;
  // Where left leads, (0, 3) with visited[0] (state 7): a bootstrap would see 100.
  goals.q(0, 7, 0) = 100;
  const std::array<std::int32_t, 4> start{1, 3, 0, 0};
  const std::array<std::int32_t, 4> achieved_zero{1, 3, 1, 0};
  CHECK(agent.greedy(start) == 2);
  CHECK(agent.greedy(achieved_zero) == 3);  // goal 0 no longer votes

  REQUIRE(agent.begin_episode(start) == 2);
  CHECK(agent.module_voting(0));
  const std::array<std::int32_t, 4> reached{0, 3, 1, 0};
  agent.observe(reached, false);
  // Terminal for goal 0, worth what visited[0] pays on this and every later step, 1 / (1 -
  // 0.9) = 10: 4 + 0.5 (10 - 4) = 7. Paid once it would be 2.5; with a bootstrap, 52.
  CHECK(goals.q(0, 14, 2) == 7.0f);
  CHECK(goals.visits(0, 14, 2) == 1);
  // Goal 1 bootstrapped on its state 6, all zero: 0 + 0.5 (0 + 0.9 * 0 - 0) = 0.
  CHECK(goals.q(1, 14, 2) == 0.0f);
  // The step cost module learned -0.01 * 0.5.
  CHECK(agent.tables()[1].q(0, 0, 2) == Approx(-0.005));
  CHECK_FALSE(agent.module_voting(0));
  CHECK(agent.module_voting(1));

  const auto first_rows = [&goals](auto all) {
    return std::vector(all.begin(), all.begin() + 32 * goals.actions());
  };
  const std::vector<float> goal_zero_before = first_rows(goals.values());
  const std::vector<std::uint32_t> goal_zero_visits = first_rows(goals.visit_counts());
  std::array<std::int32_t, 4> here = reached;
  for (int i = 0; i < 6; ++i) {
    here[0] = std::min(here[0] + 1, 3);  // walk right along y = 3
    agent.observe(here, false);
    CHECK_FALSE(agent.module_voting(0));
  }
  CHECK(first_rows(goals.values()) == goal_zero_before);
  CHECK(first_rows(goals.visit_counts()) == goal_zero_visits);
  CHECK(total_visits(agent.tables()[1]) == 7);  // the others went on learning

  // A new episode brings it back; one that starts achieved keeps it out.
  agent.begin_episode(start);
  CHECK(agent.module_voting(0));
  agent.begin_episode(achieved_zero);
  CHECK_FALSE(agent.module_voting(0));
  CHECK(agent.module_voting(1));
}

TEST_CASE("termination ends every module's episode without bootstrapping") {
  AgentConfig c = grid_config(1);
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 1.0};
  ModularAgent agent(GridModules{}, Task::layout(), c);
  agent.tables()[1].q(0, 0, 0) = 50;  // a bootstrap of the step cost module would see it
  const std::array<std::int32_t, 4> start{1, 1, 0, 0};
  agent.begin_episode(start);
  agent.override_action(1);
  CHECK(agent.observe(start, true) == -1);
  CHECK_FALSE(agent.in_episode());
  CHECK(agent.tables()[1].q(0, 0, 1) == -0.01f);  // alpha 1: the reward alone
  CHECK_THROWS_AS(agent.observe(start, false), std::logic_error);
}

TEST_CASE("the same seed gives the same run and bitwise identical tables") {
  ModularAgent a(GridModules{}, Task::layout(), grid_config(1));
  ModularAgent b(GridModules{}, Task::layout(), grid_config(1));
  const auto actions_a = run(a, 5, 3000);
  const auto actions_b = run(b, 5, 3000);
  CHECK(actions_a == actions_b);
  for (std::size_t g = 0; g < 2; ++g) {
    CHECK(bitwise_equal(a.tables()[g], b.tables()[g]));
  }
  CHECK(a.rng() == b.rng());
  CHECK(a.steps() == 3000);

  ModularAgent c(GridModules{}, Task::layout(), grid_config(2));
  CHECK(run(c, 5, 3000) != actions_a);
  CHECK_FALSE(bitwise_equal(a.tables()[0], c.tables()[0]));
  AgentConfig other_stream = grid_config(1);
  other_stream.stream = 1;
  ModularAgent d(GridModules{}, Task::layout(), other_stream);
  CHECK(run(d, 5, 3000) != actions_a);

  // The arbitration statistics read and count; the constants-folded agent learns the same.
  for (ArbiterKind arbiter :
       {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
    for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                                LearnerKind::global_greedy, LearnerKind::mean}) {
      INFO(arbiter_name(arbiter) << " " << learner_name(learner));
      AgentConfig off = grid_config(1);
      off.arbiter = arbiter;
      off.learner.kind = learner;
      AgentConfig on = off;
      on.arbitration.enabled = true;
      on.arbitration.warmup = 100;
      ModularAgent plain(GridModules{}, Task::layout(), off);
      ModularAgent measured(GridModules{}, Task::layout(), on);
      CHECK(run(plain, 5, 3000) == run(measured, 5, 3000));
      for (std::size_t g = 0; g < 2; ++g) {
        CHECK(bitwise_equal(plain.tables()[g], measured.tables()[g]));
      }
      CHECK(plain.rng() == measured.rng());
      CHECK(measured.arbitration_stats().steps == 2900);
      CHECK(measured.arbitration_stats().greedy_steps > 2000);
    }
  }
}

TEST_CASE("the agent learns the grid: both goals, then termination") {
  ModularAgent agent(GridModules{}, Task::layout(), grid_config(3));
  run(agent, 9, 30000);
  // Greedy from (0, 0) with nothing visited: the walk reaches both goals within 12 steps.
  Grid env(1);
  env.obs = {0, 0, 0, 0};
  Rng ties(1);
  int steps = 0;
  bool truncated = false;
  while (steps < 12 && !env.step(agent.greedy(env.obs, ties), truncated)) {
    ++steps;
  }
  CHECK(steps < 12);
}

TEST_CASE("a step allocates nothing") {
  AgentConfig measured = grid_config(1);
  measured.arbitration.enabled = true;
  measured.arbitration.warmup = 0;
  measured.arbitration.surprise_threshold = 0.0;  // the step cost is a penalty until a goal
  // Merging on, with thresholds that nothing passes: a step that marks no state allocates
  // nothing either (a mark may grow the sparse table).
  AgentConfig merging = measured;
  merging.merge.enabled = true;
  merging.arbitration.loss_threshold = 1.0;
  merging.arbitration.surprise_threshold = 1.0;
  merging.arbitration.warmup = 0;
  for (const AgentConfig& config : {grid_config(1), measured, merging}) {
    INFO("arbitration statistics " << (config.arbitration.enabled ? "on" : "off") << ", merging "
                                   << (config.merge.enabled ? "on" : "off"));
    ModularAgent agent(GridModules{}, Task::layout(), config);
    Grid env(2);
    agent.begin_episode(env.reset());
    const std::uint64_t before = allocations.load();
    for (int i = 0; i < 2000; ++i) {
      bool truncated = false;
      const bool terminated = env.step(agent.act(), truncated);
      agent.observe(env.obs, terminated);
      if (terminated || truncated) {
        agent.begin_episode(env.reset());
      }
      (void)agent.greedy(env.obs);
    }
    CHECK(allocations.load() == before);
    CHECK((agent.arbitration_stats().penalties > 0) ==
          (config.arbitration.enabled && !config.merge.enabled));
    CHECK(agent.merged_modules().empty());
  }
  // Relabelled learning, with and without the statistics, generated and run-time modules.
  AgentConfig relabel = test::relabel::config(1, true);
  AgentConfig relabel_measured = relabel;
  relabel_measured.arbitration = measured.arbitration;
  AgentConfig relabel_mean = relabel;
  relabel_mean.learner.kind = LearnerKind::mean;
  // Replayed, relabelled: a small log, so that chunks are replayed mid-episode too.
  AgentConfig relabel_replay = relabel_mean;
  relabel_replay.replay = 2;
  relabel_replay.replay_capacity = 100;
  const auto no_allocation = [](auto& agent) {
    test::relabel::World env(2);
    agent.begin_episode(env.reset());
    const std::uint64_t before = allocations.load();
    for (int i = 0; i < 2000; ++i) {
      bool truncated = false;
      const bool terminated = env.step(agent.act(), truncated);
      agent.observe(env.obs, terminated);
      if (terminated || truncated) {
        agent.begin_episode(env.reset());
      }
      (void)agent.greedy(env.obs);
    }
    CHECK(allocations.load() == before);
  };
  for (const AgentConfig& config : {relabel, relabel_measured, relabel_mean, relabel_replay}) {
    INFO("relabelling, arbitration statistics " << (config.arbitration.enabled ? "on" : "off")
                                                << ", " << learner_name(config.learner.kind)
                                                << ", replay " << config.replay);
    ModularAgent generated(test::relabel::Static{}, test::relabel::layout(), config);
    no_allocation(generated);
    ModularAgent dynamic(test::relabel::Dynamic{}, test::relabel::layout(), config);
    no_allocation(dynamic);
    CHECK(total_visits(generated.tables()[0]) > 2000);
    // Relabelled with transition rewards: the previous observation relabelled too.
    ModularAgent once(test::relabel::StaticOnce{}, test::relabel::layout(), config);
    no_allocation(once);
    CHECK(total_visits(once.tables()[0]) > 2000);
  }
  // Transition rewards, generated and run-time, with every learner, the statistics, merging.
  AgentConfig replayed = grid_config(1);
  replayed.replay = 1;
  for (const AgentConfig& base : {grid_config(1), measured, merging, replayed}) {
    for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                                LearnerKind::global_greedy, LearnerKind::mean}) {
      AgentConfig config = base;
      config.learner.kind = learner;
      if (config.replay > 0 && learner != LearnerKind::q_learning && learner != LearnerKind::mean) {
        continue;
      }
      INFO("transition rewards, " << learner_name(learner) << ", arbitration statistics "
                                  << (config.arbitration.enabled ? "on" : "off") << ", merging "
                                  << (config.merge.enabled ? "on" : "off"));
      const auto no_allocation_on_grid = [](auto& agent) {
        Grid env(2);
        agent.begin_episode(env.reset());
        const std::uint64_t before = allocations.load();
        for (int i = 0; i < 2000; ++i) {
          bool truncated = false;
          const bool terminated = env.step(agent.act(), truncated);
          agent.observe(env.obs, terminated);
          if (terminated || truncated) {
            agent.begin_episode(env.reset());
          }
          (void)agent.greedy(env.obs);
        }
        CHECK(allocations.load() == before);
      };
      ModularAgent generated(TransitionModules{}, Task::layout(), config);
      no_allocation_on_grid(generated);
      ModularAgent runtime(TransitionRun{}, Task::layout(), config);
      no_allocation_on_grid(runtime);
      CHECK(total_visits(generated.tables()[1]) > 1000);
    }
  }
  const std::uint64_t after = allocations.load();
  // The counter does see allocations.
  auto* probe = new std::vector<int>(3);
  CHECK(allocations.load() > after);
  delete probe;
}

namespace {
// A run-time module set that hides module 0 in state 1, as a merged module superseding it
// would; non-const like an interpreter.
struct Gated : test::MdpModules {
  int calls = 0;
  bool active(std::int32_t, std::int64_t i, Observation obs) {
    ++calls;
    return !(i == 0 && obs[0] == 1);
  }
};
static_assert(HasActiveModules<Gated>);
}  // namespace

TEST_CASE("inactive modules neither vote nor learn in that state") {
  const test::RewardFn r0 = [](int n, int) { return n == 0 ? 1.0 : 0.0; };
  const test::RewardFn r1 = [](int n, int) { return n == 1 ? 1.0 : 0.0; };
  Gated gated;
  gated.state_count = 2;
  gated.actions = 2;
  gated.rewards = {r0, r1};
  AgentConfig c;
  c.arbiter = ArbiterKind::nearest_neighbor;
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  ModularAgent agent(gated, {{"s", 2, 0}}, c);
  // Action 0 stays, action 1 switches.
  test::Mdp mdp{2, 2, {1, 0, 0, 1, 0, 1, 1, 0}, {false, false}};
  test::train(agent, mdp, 0, 2000, 20, 1);
  CHECK(agent.modules().calls > 0);
  const QTable& t = agent.tables()[0];
  CHECK(t.q(0, 1, 0) == 0.0f);
  CHECK(t.q(0, 1, 1) == 0.0f);
  CHECK(t.visits(0, 1, 0) == 0);
  CHECK(t.q(1, 1, 0) > 0.0f);
  CHECK(t.q(0, 0, 0) > 0.0f);
  // In state 1 only module 1 votes: it prefers staying in 1 although module 0 is set to
  // prefer switching there by far.
  agent.tables()[0].q(0, 1, 1) = 1000;
  const std::int32_t one = 1;
  for (int i = 0; i < 20; ++i) {
    CHECK(agent.greedy(std::span<const std::int32_t>(&one, 1)) == 0);
  }
}

// ---- Episode contexts (lanes) ----------------------------------------------------------

namespace {

// Steps lane k of `agent` on worlds[k], K lanes in turn, `rounds` times: lane 0 is the episode
// in the agent, lane k > 0 waits in contexts[k - 1] and is swapped in for its step. A lane
// begins its next episode right after one ends, in the lane. The actions taken, lane by lane.
template <class Agent, class World>
std::vector<std::int32_t> run_lanes(Agent& agent, std::vector<World>& worlds, int rounds) {
  std::vector<typename Agent::EpisodeContext> contexts;
  for (std::size_t k = 1; k < worlds.size(); ++k) {
    contexts.push_back(agent.episode_context());
  }
  std::vector<std::int32_t> actions;
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t k = 0; k < worlds.size(); ++k) {
      if (k > 0) {
        agent.swap_episode(contexts[k - 1]);
      }
      World& env = worlds[k];
      if (!agent.in_episode()) {
        agent.begin_episode(env.reset());
      }
      const std::int32_t a = agent.act();
      actions.push_back(a);
      bool truncated = false;
      const bool terminated = env.step(a, truncated);
      agent.observe(env.obs, terminated);
      if (truncated && !terminated) {
        agent.begin_episode(env.reset());
      }
      if (k > 0) {
        agent.swap_episode(contexts[k - 1]);
      }
    }
  }
  return actions;
}

// The same lanes as K plain agents, one per lane, which hand each other what lanes share (the
// tables, the step count, the RNG) before each step: what lanes mean, written without them.
template <class Agent, class World>
std::vector<std::int32_t> run_lanes_by_hand(std::vector<Agent>& agents, std::vector<World>& worlds,
                                            int rounds) {
  std::vector<std::int32_t> actions;
  std::size_t last = 0;
  for (int r = 0; r < rounds; ++r) {
    for (std::size_t k = 0; k < worlds.size(); ++k) {
      Agent& agent = agents[k];
      if (k != last) {
        agent.tables() = agents[last].tables();
        agent.rng() = agents[last].rng();
        agent.set_steps(agents[last].steps());
        last = k;
      }
      World& env = worlds[k];
      if (!agent.in_episode()) {
        agent.begin_episode(env.reset());
      }
      const std::int32_t a = agent.act();
      actions.push_back(a);
      bool truncated = false;
      const bool terminated = env.step(a, truncated);
      agent.observe(env.obs, terminated);
      if (truncated && !terminated) {
        agent.begin_episode(env.reset());
      }
    }
  }
  agents[0].tables() = agents[last].tables();
  agents[0].rng() = agents[last].rng();
  agents[0].set_steps(agents[last].steps());
  return actions;
}

template <class Modules, class World>
void check_lanes_match_agents_by_hand(const Modules& modules, const ObservationLayout& layout,
                                      const AgentConfig& config, int lanes, int rounds) {
  ModularAgent agent(modules, layout, config);
  std::vector<World> worlds;
  std::vector<World> hand_worlds;
  std::vector<ModularAgent<Modules>> by_hand;
  for (int k = 0; k < lanes; ++k) {
    worlds.emplace_back(std::uint64_t(10 + k));
    hand_worlds.emplace_back(std::uint64_t(10 + k));
    by_hand.emplace_back(modules, layout, config);
  }
  const std::vector<std::int32_t> actions = run_lanes(agent, worlds, rounds);
  CHECK(actions == run_lanes_by_hand(by_hand, hand_worlds, rounds));
  REQUIRE(agent.tables().size() == by_hand[0].tables().size());
  for (std::size_t g = 0; g < agent.tables().size(); ++g) {
    CHECK(bitwise_equal(agent.tables()[g], by_hand[0].tables()[g]));
  }
  CHECK(agent.rng() == by_hand[0].rng());
  CHECK(agent.steps() == std::uint64_t(lanes) * std::uint64_t(rounds));
  // What the statistics count per transition is the lanes' sum (the float sums are in
  // another order, so only the counts are compared).
  ArbitrationStats sum;
  for (const auto& a : by_hand) {
    sum.steps += a.arbitration_stats().steps;
    sum.greedy_steps += a.arbitration_stats().greedy_steps;
    sum.losses_above += a.arbitration_stats().losses_above;
    sum.penalties += a.arbitration_stats().penalties;
    sum.surprises += a.arbitration_stats().surprises;
  }
  CHECK(agent.arbitration_stats().steps == sum.steps);
  CHECK(agent.arbitration_stats().greedy_steps == sum.greedy_steps);
  CHECK(agent.arbitration_stats().losses_above == sum.losses_above);
  CHECK(agent.arbitration_stats().penalties == sum.penalties);
  CHECK(agent.arbitration_stats().surprises == sum.surprises);
  CHECK((agent.arbitration_stats().greedy_steps > 0) == config.arbitration.enabled);
}

// The grid with transition rewards (TransitionModules): the same world.
using TransitionGrid = Grid;

}  // namespace

TEST_CASE("lanes: K interleaved episodes are K agents that share tables, steps and RNG") {
  for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                              LearnerKind::global_greedy, LearnerKind::mean}) {
    INFO(learner_name(learner));
    AgentConfig config = grid_config(4);
    config.learner.kind = learner;
    check_lanes_match_agents_by_hand<GridModules, Grid>(GridModules{}, Task::layout(), config, 3,
                                                        1500);
    AgentConfig measured = config;
    measured.arbitration.enabled = true;
    measured.arbitration.warmup = 200;
    measured.arbitration.surprise_threshold = 0.0;
    check_lanes_match_agents_by_hand<GridModules, Grid>(GridModules{}, Task::layout(), measured, 4,
                                                        1000);
  }
  SECTION("transition rewards: each lane reads its own observation before the transition") {
    check_lanes_match_agents_by_hand<TransitionModules, TransitionGrid>(
        TransitionModules{}, Task::layout(), grid_config(5), 3, 1500);
    check_lanes_match_agents_by_hand<TransitionRun, TransitionGrid>(TransitionRun{}, Task::layout(),
                                                                    grid_config(5), 3, 1500);
  }
  SECTION("relabelling: each lane keeps its own episode's static slots") {
    AgentConfig relabelled = grid_config(6);
    relabelled.relabel = true;
    check_lanes_match_agents_by_hand<test::relabel::Static, test::relabel::World>(
        test::relabel::Static{}, test::relabel::layout(), relabelled, 3, 1500);
    check_lanes_match_agents_by_hand<test::relabel::Dynamic, test::relabel::World>(
        test::relabel::Dynamic{}, test::relabel::layout(), relabelled, 3, 1500);
  }
}

TEST_CASE("lanes: one lane through a context is the plain agent bit for bit") {
  AgentConfig measured = grid_config(7);
  measured.arbitration.enabled = true;
  measured.arbitration.warmup = 0;
  measured.arbitration.surprise_threshold = 0.0;
  AgentConfig merging = measured;
  merging.merge.enabled = true;
  merging.arbitration.loss_threshold = 0.0;
  for (const AgentConfig& config : {grid_config(7), measured, merging}) {
    INFO("statistics " << config.arbitration.enabled << ", merging " << config.merge.enabled);
    ModularAgent plain(GridModules{}, Task::layout(), config);
    const std::vector<std::int32_t> expected = run(plain, 3, 3000);
    // Lane 1 only: every step swaps its episode in and out again, lane 0 idle.
    ModularAgent laned(GridModules{}, Task::layout(), config);
    std::vector<Grid> worlds{Grid(99), Grid(3)};
    auto context = laned.episode_context();
    laned.swap_episode(context);
    Grid& env = worlds[1];
    laned.begin_episode(env.reset());
    laned.swap_episode(context);
    std::vector<std::int32_t> actions;
    for (int i = 0; i < 3000; ++i) {
      CHECK_FALSE(laned.in_episode());
      laned.swap_episode(context);
      // A round trip with a second, fresh context changes nothing either.
      auto other = laned.episode_context();
      laned.swap_episode(other);
      CHECK_FALSE(laned.in_episode());
      laned.swap_episode(other);
      const std::int32_t a = laned.act();
      actions.push_back(a);
      bool truncated = false;
      const bool terminated = env.step(a, truncated);
      laned.observe(env.obs, terminated);
      if (terminated || truncated) {
        laned.begin_episode(env.reset());
      }
      laned.swap_episode(context);
    }
    CHECK(actions == expected);
    for (std::size_t g = 0; g < 2; ++g) {
      CHECK(bitwise_equal(plain.tables()[g], laned.tables()[g]));
    }
    CHECK(plain.rng() == laned.rng());
    CHECK(plain.arbitration_stats() == laned.arbitration_stats());
    CHECK(plain.merged_modules().size() == laned.merged_modules().size());
    CHECK(plain.merge_stats() == laned.merge_stats());
    if (config.merge.enabled) {
      CHECK_FALSE(plain.merged_modules().empty());
    }
  }
}

TEST_CASE("lanes: merging with several lanes is deterministic, and a swap allocates nothing") {
  AgentConfig merging = grid_config(8);
  merging.arbitration.enabled = true;
  merging.arbitration.warmup = 0;
  merging.arbitration.surprise_threshold = 0.0;
  merging.arbitration.loss_threshold = 0.0;
  merging.merge.enabled = true;
  ModularAgent a(GridModules{}, Task::layout(), merging);
  ModularAgent b(GridModules{}, Task::layout(), merging);
  std::vector<Grid> worlds_a{Grid(1), Grid(2), Grid(3)};
  std::vector<Grid> worlds_b{Grid(1), Grid(2), Grid(3)};
  const std::vector<std::int32_t> actions = run_lanes(a, worlds_a, 1500);
  CHECK(actions == run_lanes(b, worlds_b, 1500));
  CHECK_FALSE(a.merged_modules().empty());
  CHECK(a.merged_modules().size() == b.merged_modules().size());
  CHECK(a.rng() == b.rng());
  CHECK(a.merge_stats() == b.merge_stats());

  // A context swapped out before a merged module exists sees it inactive when it comes back.
  ModularAgent c(GridModules{}, Task::layout(), merging);
  auto waiting = c.episode_context();
  Grid env(4);
  c.swap_episode(waiting);
  c.begin_episode(env.reset());
  c.swap_episode(waiting);
  std::vector<Grid> others{Grid(5)};
  run_lanes(c, others, 2000);
  REQUIRE_FALSE(c.merged_modules().empty());
  c.swap_episode(waiting);
  CHECK(c.in_episode());
  for (std::size_t j = 0; j < c.merged_modules().size(); ++j) {
    CHECK_FALSE(c.merged_voting(j));
  }
  bool truncated = false;
  c.observe(env.obs, env.step(c.act(), truncated));  // and it steps on
  c.swap_episode(waiting);

  // Swapping allocates nothing (merging off: no merged module can appear).
  ModularAgent d(GridModules{}, Task::layout(), grid_config(9));
  auto lane = d.episode_context();
  Grid grid(6);
  d.begin_episode(grid.reset());
  const std::uint64_t before = allocations.load();
  for (int i = 0; i < 1000; ++i) {
    d.swap_episode(lane);
    d.swap_episode(lane);
  }
  CHECK(allocations.load() == before);
}

TEST_CASE("lanes: a context of another agent is refused") {
  // One type, two shapes: the dynamic agent's case (one type for every spec).
  AgentConfig config = grid_config(1);
  config.learner.gamma = 0.5;
  ModularAgent<test::RangedModules> two(test::conflict_task(), {{"s", 1, 0}}, config);
  ModularAgent<test::RangedModules> three(test::two_goals_on_a_line(), {{"s", 6, 0}}, config);
  auto from_three = three.episode_context();
  CHECK_THROWS_WITH(two.swap_episode(from_three),
                    Catch::Contains("the context was made for another agent (3 modules; this one "
                                    "has 2)"));
  CHECK_FALSE(two.in_episode());
  CHECK_FALSE(from_three.in_episode());
}
