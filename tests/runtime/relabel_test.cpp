// Relabelled learning (AgentConfig::relabel): the counterfactual updates computed by hand,
// generated = run-time bit for bit, no draw and no choice changed, the refusals, and what it
// learns that the agent without it cannot.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include <rewardc/fruit.hpp>
#include <rewardc/modular_agent.hpp>
#include <rewardc/monolithic_agent.hpp>

#include "relabel_world.hpp"
#include "test_mdp.hpp"
#include "tests/support/tables.hpp"

using namespace rewardc;
using rewardc::test::bitwise_equal;
using rewardc::test::total_visits;
namespace rl = rewardc::test::relabel;
using Catch::Matchers::Contains;

namespace {

static_assert(HasRelabelSlots<rl::Static> && FixedRelabelSlots<rl::Static>);
static_assert(rl::Static::relabel_slot(0, 1) == 3);
static_assert(rl::Static::relabel_slot(1, 0) == -1);
static_assert(HasRelabelSlots<rl::Dynamic> && !FixedShape<rl::Dynamic>);
static_assert(!HasRelabelSlots<test::MdpModules>);

// A module type that says relabels = false reads as one without it.
struct Quiet : rl::StepCost {
  static constexpr bool relabels = false;
};
static_assert(StaticModules<rl::Task, Quiet>::relabel_slot(0, 0) == -1);

float updated(float old, double alpha, double target) {
  return float(double(old) + alpha * (target - double(old)));
}

template <class Agent>
std::vector<std::int32_t> run(Agent& agent, std::uint64_t seed, int steps) {
  rl::World env(seed);
  return test::run_steps(agent, env, steps);
}

// One module over x in {0, 1} and a static colour c in {-1, 0, 1}; reward c + 2 where x is 1.
struct Colour {
  static constexpr std::uint64_t states = 2 * 3;
  static constexpr std::int64_t family_size = 1;
  static constexpr bool achievement = false;
  static constexpr bool relabels = true;
  static constexpr std::int32_t relabel_slot(std::int64_t) { return 1; }
  static constexpr std::uint64_t state_of(std::int32_t x, std::int32_t c) {
    return std::uint64_t(x * 3 + c + 1);
  }
  static std::uint64_t index(Observation obs, std::int64_t) { return state_of(obs[0], obs[1]); }
  static double reward(Observation obs, std::int32_t, std::int64_t) {
    return obs[0] == 1 ? double(obs[1] + 2) : 0.0;
  }
};
struct ColourTask {
  static constexpr std::int32_t action_count = 2;
  static ObservationLayout layout() { return {{"x", 2, 0}, {"c", 3, -1}}; }
};
using ColourModules = StaticModules<ColourTask, Colour>;

// The same module paid on the transition: prev(c) + 2 on a step from x = 0 to x = 1, else 0.
struct ColourStep : Colour {
  static constexpr bool reads_previous = true;
  static double reward(Observation previous, Observation obs, std::int32_t, std::int64_t) {
    return previous[0] == 0 && obs[0] == 1 ? double(previous[1] + 2) : 0.0;
  }
};
using ColourStepModules = StaticModules<ColourTask, ColourStep>;
static_assert(HasTransitionRewards<ColourStepModules>);

}  // namespace

TEST_CASE("relabel: one transition updates the counterfactual rows as computed by hand") {
  const double alpha = 0.2;
  const double gamma = 0.9;
  const std::uint64_t start0 = rl::Goal::state_of(1, 3, 0, 0);  // goal 0 absent
  const std::uint64_t start1 = rl::Goal::state_of(1, 3, 1, 0);  // goal 1 present
  const std::uint64_t cf_start0 = rl::Goal::state_of(1, 3, 1, 0);
  const std::uint64_t cf_start1 = rl::Goal::state_of(1, 3, 0, 0);
  for (bool relabel : {false, true}) {
    INFO("relabel " << relabel);
    AgentConfig c = rl::config(1, relabel);
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
    ModularAgent agent(rl::Static{}, rl::layout(), c);
    QTable& goals = agent.tables()[0];
    // Goal 1's next rows: the real one (present[1] = 1) and the relabelled one.
    goals.q(1, rl::Goal::state_of(0, 3, 1, 0), 1) = 3;
    goals.q(1, rl::Goal::state_of(0, 3, 0, 0), 0) = 5;
    const std::array<std::int32_t, 6> start{1, 3, 0, 1, 0, 0};
    agent.begin_episode(start);
    agent.override_action(2);  // left, onto goal 0's cell, which holds no goal
    const std::array<std::int32_t, 6> next{0, 3, 0, 1, 1, 0};
    // Goal 0 is done; goal 1's real next row decides, relabelled or not.
    CHECK(agent.observe(next, false) == 1);

    // The real updates. Goal 0 achieved visited[0] with reward 0: terminal, 0.
    CHECK(goals.q(0, start0, 2) == 0.0f);
    CHECK(goals.visits(0, start0, 2) == 1);
    CHECK(goals.q(1, start1, 2) == updated(0, alpha, gamma * 3));
    CHECK(goals.visits(1, start1, 2) == 1);
    CHECK(agent.tables()[1].q(0, 0, 2) == updated(0, alpha, -0.01));
    if (relabel) {
      // Goal 0 as if present: the achievement's latched reward, 1 / (1 - gamma), terminal.
      CHECK(goals.q(0, cf_start0, 2) == updated(0, alpha, 1.0 / (1.0 - gamma)));
      CHECK(goals.q(0, cf_start0, 2) == Approx(2.0));
      CHECK(goals.visits(0, cf_start0, 2) == 1);
      // Goal 1 as if absent: reward 0, and with goal 0 absent too every placed goal is
      // visited, so the relabelled transition ends there (the spec's condition on the
      // relabelled observation): no bootstrap on the relabelled next row's 5.
      CHECK(goals.q(1, cf_start1, 2) == 0.0f);
      CHECK(goals.visits(1, cf_start1, 2) == 1);
      CHECK(total_visits(goals) == 4);
    } else {
      CHECK(goals.q(0, cf_start0, 2) == 0.0f);
      CHECK(goals.visits(0, cf_start0, 2) == 0);
      CHECK(goals.q(1, cf_start1, 2) == 0.0f);
      CHECK(goals.visits(1, cf_start1, 2) == 0);
      CHECK(total_visits(goals) == 2);
    }
    // The step cost module relabels nothing.
    CHECK(total_visits(agent.tables()[1]) == 1);
    CHECK(agent.module_relabel_slot(0) == (relabel ? 2 : -1));
    CHECK(agent.module_relabel_slot(1) == (relabel ? 3 : -1));
    CHECK(agent.module_relabel_slot(2) == -1);
    CHECK_THROWS_AS(agent.module_relabel_slot(3), std::out_of_range);
  }
}

TEST_CASE("relabel: a slot of three values relabels both other values, for q and mean") {
  const double alpha = 0.2;
  const double gamma = 0.9;
  for (LearnerKind kind : {LearnerKind::q_learning, LearnerKind::mean}) {
    INFO(learner_name(kind));
    AgentConfig c = rl::config(1, true);
    c.learner.kind = kind;
    ModularAgent agent(ColourModules{}, ColourTask::layout(), c);
    QTable& t = agent.tables()[0];
    t.q(0, Colour::state_of(1, -1), 0) = 1;
    t.q(0, Colour::state_of(1, -1), 1) = 2;
    t.q(0, Colour::state_of(1, 1), 0) = 4;
    const std::array<std::int32_t, 2> start{0, 0};
    const std::array<std::int32_t, 2> next{1, 0};
    agent.begin_episode(start);
    agent.override_action(1);
    agent.observe(next, false);
    const bool q = kind == LearnerKind::q_learning;
    // Observed with c = 0: reward 2, the next row all 0.
    CHECK(t.q(0, Colour::state_of(0, 0), 1) == updated(0, alpha, 2.0));
    // c = -1: reward 1, next row (1, 2); c = 1: reward 3, next row (4, 0).
    CHECK(t.q(0, Colour::state_of(0, -1), 1) == updated(0, alpha, 1.0 + gamma * (q ? 2.0 : 1.5)));
    CHECK(t.q(0, Colour::state_of(0, 1), 1) == updated(0, alpha, 3.0 + gamma * (q ? 4.0 : 2.0)));
    for (std::int32_t colour : {-1, 0, 1}) {
      CHECK(t.visits(0, Colour::state_of(0, colour), 1) == 1);
      CHECK(t.visits(0, Colour::state_of(0, colour), 0) == 0);
    }
    CHECK(total_visits(t) == 3);
    // The next rows were only read.
    CHECK(t.visits(0, Colour::state_of(1, -1), 0) == 0);
    CHECK(t.q(0, Colour::state_of(1, 1), 0) == 4.0f);
  }
}

TEST_CASE("relabel: a transition reward reads the relabelled observation before it too") {
  const double alpha = 0.2;
  const double gamma = 0.9;
  AgentConfig c = rl::config(1, true);
  ModularAgent agent(ColourStepModules{}, ColourTask::layout(), c);
  QTable& t = agent.tables()[0];
  const std::array<std::int32_t, 2> start{0, 0};
  const std::array<std::int32_t, 2> next{1, 0};
  agent.begin_episode(start);
  agent.override_action(1);
  agent.observe(next, false);
  // Observed with c = 0: prev(c) + 2 = 2. Relabelled, prev(c) is the relabelled colour: 1 for
  // c = -1, 3 for c = 1 (the real previous observation would give 2 for both, and one read
  // on next alone 0).
  CHECK(t.q(0, Colour::state_of(0, 0), 1) == updated(0, alpha, 2.0));
  CHECK(t.q(0, Colour::state_of(0, -1), 1) == updated(0, alpha, 1.0));
  CHECK(t.q(0, Colour::state_of(0, 1), 1) == updated(0, alpha, 3.0));
  // From x = 1 on, the reward is 0 for every colour: the next transition bootstraps only.
  t.q(0, Colour::state_of(1, -1), 0) = 10;
  agent.override_action(0);
  agent.observe(next, false);
  CHECK(t.q(0, Colour::state_of(1, -1), 0) == updated(10, alpha, gamma * 10));
  CHECK(t.q(0, Colour::state_of(1, 1), 0) == 0.0f);
  CHECK(total_visits(t) == 6);
}

TEST_CASE("relabel: the generated and the run-time module set learn bit for bit alike") {
  for (LearnerKind kind : {LearnerKind::q_learning, LearnerKind::mean}) {
    for (ArbiterKind arbiter :
         {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
      INFO(learner_name(kind) << " " << arbiter_name(arbiter));
      AgentConfig c = rl::config(3, true);
      c.learner.kind = kind;
      c.arbiter = arbiter;
      ModularAgent generated(rl::Static{}, rl::layout(), c);
      ModularAgent dynamic(rl::Dynamic{}, rl::layout(), c);
      ModularAgent again(rl::Static{}, rl::layout(), c);
      // The arbitration statistics only read: relabelled and measured learns the same.
      AgentConfig measured_config = c;
      measured_config.arbitration.enabled = true;
      measured_config.arbitration.warmup = 10;
      ModularAgent measured(rl::Static{}, rl::layout(), measured_config);
      const auto actions = run(generated, 5, 4000);
      CHECK(run(dynamic, 5, 4000) == actions);
      CHECK(run(again, 5, 4000) == actions);
      CHECK(run(measured, 5, 4000) == actions);
      for (std::size_t g = 0; g < 2; ++g) {
        CHECK(bitwise_equal(generated.tables()[g], dynamic.tables()[g]));
        CHECK(bitwise_equal(generated.tables()[g], again.tables()[g]));
        CHECK(bitwise_equal(generated.tables()[g], measured.tables()[g]));
      }
      CHECK(generated.rng() == dynamic.rng());
      CHECK(generated.rng() == measured.rng());
      CHECK(measured.arbitration_stats().steps == 3990);

      // And it is not the agent without relabelling.
      AgentConfig off = c;
      off.relabel = false;
      ModularAgent plain(rl::Static{}, rl::layout(), off);
      run(plain, 5, 4000);
      CHECK(total_visits(plain.tables()[0]) < total_visits(generated.tables()[0]));
    }
  }
}

TEST_CASE("relabel: it draws nothing, and greedy reads the tables as without it") {
  // Epsilon 1: every action is a draw, whatever the values; relabelling adds none.
  AgentConfig random = rl::config(7, true);
  random.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  AgentConfig random_off = random;
  random_off.relabel = false;
  ModularAgent on(rl::Static{}, rl::layout(), random);
  ModularAgent off(rl::Static{}, rl::layout(), random_off);
  CHECK(run(on, 2, 3000) == run(off, 2, 3000));
  CHECK(on.rng() == off.rng());
  CHECK(on.steps() == off.steps());
  // The real updates visit the same rows; relabelling adds the counterfactual ones.
  const QTable& a = on.tables()[0];
  const QTable& b = off.tables()[0];
  for (std::size_t i = 0; i < a.visit_counts().size(); ++i) {
    CHECK(a.visit_counts()[i] >= b.visit_counts()[i]);
  }
  CHECK(total_visits(a) > total_visits(b));
  CHECK(bitwise_equal(on.tables()[1], off.tables()[1]));

  // Greedy over every observation, from the relabelled agent's tables, as the agent without.
  ModularAgent trained(rl::Static{}, rl::layout(), rl::config(7, true));
  run(trained, 3, 5000);
  ModularAgent reader(rl::Static{}, rl::layout(), rl::config(7, false));
  reader.tables() = trained.tables();
  Rng ties_a(4);
  Rng ties_b(4);
  int compared = 0;
  for (std::int32_t x = 0; x < 4; ++x) {
    for (std::int32_t y = 0; y < 4; ++y) {
      for (std::int32_t bits = 0; bits < 16; ++bits) {
        const std::array<std::int32_t, 6> obs{
            x, y, bits & 1, (bits >> 1) & 1, (bits >> 2) & 1, (bits >> 3) & 1};
        CHECK(trained.greedy(obs, ties_a) == reader.greedy(obs, ties_b));
        ++compared;
      }
    }
  }
  CHECK(compared == 256);
  CHECK(ties_a == ties_b);
}

namespace {
struct FarSlot : rl::Dynamic {
  std::int32_t relabel_slot(std::int32_t g, std::int64_t) const { return g == 0 ? 9 : -1; }
};
struct AchievementSlot : rl::Dynamic {
  std::int32_t relabel_slot(std::int32_t g, std::int64_t i) const {
    return g == 0 ? std::int32_t(4 + i) : -1;
  }
};
struct NoSlot : rl::Dynamic {
  std::int32_t relabel_slot(std::int32_t, std::int64_t) const { return -1; }
};
// One module over a static sensor of 65 values.
struct Wide {
  std::int32_t group_count() const { return 1; }
  std::int64_t family_size(std::int32_t) const { return 1; }
  std::uint64_t states(std::int32_t) const { return 65; }
  std::int32_t achievement_slot(std::int32_t, std::int64_t) const { return -1; }
  std::int32_t relabel_slot(std::int32_t, std::int64_t) const { return 0; }
  std::int32_t action_count() const { return 2; }
  ObservationLayout layout() const { return {{"n", 65, 0}}; }
  std::uint64_t index(std::int32_t, std::int64_t, Observation obs) const {
    return std::uint64_t(obs[0]);
  }
  double reward(std::int32_t, std::int64_t, Observation, std::int32_t) const { return 0; }
};
static_assert(ModuleSet<Wide> && HasRelabelSlots<Wide>);
// A relabel slot the state does not read (x, y, visited only): a broken promise of the module
// set, which the agent can see.
struct NotADigit : rl::Dynamic {
  std::uint64_t index(std::int32_t g, std::int64_t i, Observation obs) const {
    return g == 0 ? rl::Goal::state_of(obs[0], obs[1], 0, obs[std::size_t(4 + i)]) : 0;
  }
};
}  // namespace

TEST_CASE("relabel: what it refuses, with messages that say why") {
  for (LearnerKind kind : {LearnerKind::sarsa, LearnerKind::global_greedy}) {
    AgentConfig c = rl::config(1, true);
    c.learner.kind = kind;
    const std::string name(learner_name(kind));
    CHECK_THROWS_WITH(c.validate(), Contains("relabelling needs the q or the mean learner") &&
                                        Contains("not " + name));
    CHECK_THROWS_AS(ModularAgent(rl::Static{}, rl::layout(), c), std::invalid_argument);
    c.relabel = false;
    CHECK_NOTHROW(c.validate());
  }
  AgentConfig merging = rl::config(1, true);
  merging.arbitration.enabled = true;
  merging.merge.enabled = true;
  CHECK_THROWS_WITH(merging.validate(), Contains("merged modules are not relabelled"));
  CHECK_THROWS_AS(ModularAgent(rl::Static{}, rl::layout(), merging), std::invalid_argument);

  const AgentConfig c = rl::config(1, true);
  CHECK_THROWS_WITH(ModularAgent(NoSlot{}, rl::layout(), c),
                    "relabelling is on, and no module has a static sensor it can relabel");
  CHECK_THROWS_WITH((ModularAgent(StaticModules<rl::Task, rl::StepCost, Quiet>{}, rl::layout(), c)),
                    Contains("no module has a static sensor it can relabel"));
  test::MdpModules mdp;
  mdp.state_count = 2;
  mdp.actions = 2;
  mdp.rewards = {[](int, int) { return 0.0; }};
  CHECK_THROWS_WITH(ModularAgent(mdp, {{"s", 2, 0}}, c),
                    Contains("no module has a static sensor it can relabel"));
  CHECK_THROWS_WITH(ModularAgent(FarSlot{}, rl::layout(), c),
                    Contains("module 0: relabel slot 9 is not a slot of the layout"));
  CHECK_THROWS_WITH(ModularAgent(AchievementSlot{}, rl::layout(), c),
                    Contains("module 0: relabel slot 4 ('visited[0]') is its achievement slot"));
  CHECK_THROWS_WITH(
      ModularAgent(Wide{}, {{"n", 65, 0}}, c),
      Contains("module 0: relabel slot 0 ('n') has 65 values") && Contains("at most 64"));
  CHECK_THROWS_WITH(MonolithicAgent(rl::layout(), 4, c), Contains("monolithic agent"));
  CHECK_THROWS_WITH(ModularAgent(NotADigit{}, rl::layout(), c),
                    Contains("module 0: relabel slot 2 ('present[0]') is not a digit of its "
                             "state"));

  // Relabelling off, the same module sets are fine: the slots are read only when it is on.
  const AgentConfig off = rl::config(1, false);
  CHECK_NOTHROW(ModularAgent(FarSlot{}, rl::layout(), off));
  CHECK_NOTHROW(ModularAgent(AchievementSlot{}, rl::layout(), off));
  CHECK_NOTHROW(ModularAgent(Wide{}, {{"n", 65, 0}}, off));
  CHECK_NOTHROW(MonolithicAgent(rl::layout(), 4, off));
  CHECK_NOTHROW(ModularAgent(NotADigit{}, rl::layout(), off));
}

TEST_CASE("relabel: an environment that changes a static sensor within an episode is refused") {
  ModularAgent agent(rl::Dynamic{}, rl::layout(), rl::config(1, true));
  const std::array<std::int32_t, 6> start{1, 1, 0, 1, 0, 0};
  const std::array<std::int32_t, 6> moved{1, 2, 0, 1, 0, 0};
  const std::array<std::int32_t, 6> changed{1, 3, 1, 1, 0, 0};
  agent.begin_episode(start);
  agent.observe(moved, false);
  const std::uint64_t visits = total_visits(agent.tables()[0]);
  CHECK(visits == 4);  // two real updates, two relabelled
  CHECK_THROWS_AS(agent.observe(changed, false), std::logic_error);
  CHECK_THROWS_WITH(agent.observe(changed, false),
                    Contains("'present[0]' (slot 2)") && Contains("from 0 to 1"));
  // Checked before anything learns.
  CHECK(total_visits(agent.tables()[0]) == visits);
  CHECK(total_visits(agent.tables()[1]) == 1);
  // A new episode may have another value: the slot is static within an episode only.
  agent.begin_episode(changed);
  CHECK_NOTHROW(agent.observe(changed, false));
}

TEST_CASE("relabel: the value of a goal never present is learned only with relabelling") {
  // Goal 0 is never placed: its rows with present[0] = 1 are never a real state.
  for (bool relabel : {false, true}) {
    INFO("relabel " << relabel);
    ModularAgent agent(rl::Static{}, rl::layout(), rl::config(11, relabel));
    rl::World env(4);
    env.presence = {0.0, 1.0};
    test::run_steps(agent, env, 30000);
    const QTable& goals = agent.tables()[0];
    if (!relabel) {
      for (std::int32_t x = 0; x < 4; ++x) {
        for (std::int32_t y = 0; y < 4; ++y) {
          for (std::int32_t visited = 0; visited < 2; ++visited) {
            const std::uint64_t s = rl::Goal::state_of(x, y, 1, visited);
            for (std::int32_t a = 0; a < 4; ++a) {
              CHECK(goals.q(0, s, a) == 0.0f);
              CHECK(goals.visits(0, s, a) == 0);
            }
          }
        }
      }
      continue;
    }
    // Next to goal 0's cell, as if the goal were there: the step onto it is worth nearly the
    // achievement's 1 / (1 - gamma) = 10, and it is the module's best action.
    const auto best = [&](std::int32_t x, std::int32_t y) {
      const float* row = goals.row(0, rl::Goal::state_of(x, y, 1, 0));
      return std::int32_t(std::max_element(row, row + 4) - row);
    };
    CHECK(goals.q(0, rl::Goal::state_of(0, 2, 1, 0), 0) > 5.0f);  // up from (0, 2)
    CHECK(goals.q(0, rl::Goal::state_of(1, 3, 1, 0), 2) > 5.0f);  // left from (1, 3)
    CHECK(best(0, 2) == 0);
    CHECK(best(1, 3) == 2);
    // Farther away, less: discounted by the steps to go.
    const float near = goals.q(0, rl::Goal::state_of(0, 2, 1, 0), 0);
    const float far = *std::max_element(goals.row(0, rl::Goal::state_of(0, 0, 1, 0)),
                                        goals.row(0, rl::Goal::state_of(0, 0, 1, 0)) + 4);
    CHECK(far > 0.0f);
    CHECK(far < near);
  }
}

namespace {
// Fruit i's module on the fruit world's visited variant: reward present[i] * visited[i] over
// x, y, present[i], visited[i], which may relabel present[i].
struct Fruit {
  static constexpr std::uint64_t states = 10 * 10 * 2 * 2;
  static constexpr std::int64_t family_size = 10;
  static constexpr bool achievement = true;
  static constexpr std::int32_t achievement_slot(std::int64_t i) { return std::int32_t(12 + i); }
  static constexpr bool relabels = true;
  static constexpr std::int32_t relabel_slot(std::int64_t i) { return std::int32_t(2 + i); }
  static std::uint64_t index(Observation obs, std::int64_t i) {
    return std::uint64_t(((obs[0] * 10 + obs[1]) * 2 + obs[std::size_t(2 + i)]) * 2 +
                         obs[std::size_t(12 + i)]);
  }
  static double reward(Observation obs, std::int32_t, std::int64_t i) {
    return obs[std::size_t(2 + i)] != 0 && obs[std::size_t(12 + i)] != 0 ? 1.0 : 0.0;
  }
};
// The world's end as fruit_relabel.rwd declares it: every placed fruit visited.
inline constexpr std::array<std::int32_t, 20> fruit_end_slots = {
    2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21};
struct FruitTask {
  static constexpr std::int32_t action_count = 4;
  static ObservationLayout layout() {
    return FruitWorld(FruitConfig{1, 300, FruitSensors::visited}).layout();
  }
  static constexpr TerminationKind termination_kind = TerminationKind::when;
  static bool terminates(Observation obs) {
    for (std::size_t i = 0; i < 10; ++i) {
      if (obs[2 + i] != 0 && obs[12 + i] == 0) {
        return false;
      }
    }
    return true;
  }
  static constexpr const auto& termination_slots = fruit_end_slots;
};
using FruitModules = StaticModules<FruitTask, Fruit>;

// Trains on episodes 0 .. count - 1 of the one-fruit world (300 steps at most), each whole.
template <class Agent>
void train_episodes(Agent& agent, std::uint64_t count) {
  FruitWorld env(FruitConfig{1, 300, FruitSensors::visited});
  for (std::uint64_t episode = 0; episode < count; ++episode) {
    agent.begin_episode(env.reset(episode));
    while (true) {
      const StepResult r = env.step(agent.act());
      agent.observe(r.observation, r.terminated);
      if (r.terminated || r.truncated) {
        break;
      }
    }
  }
}

// Episodes the greedy agent finishes (its one fruit eaten) within 40 steps, of 200.
template <class Agent>
int greedy_finished(Agent& agent) {
  FruitWorld env(FruitConfig{1, 40, FruitSensors::visited});
  Rng ties(1);
  int finished = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    auto obs = env.reset(100000 + seed);
    bool done = false;
    while (!done) {
      const StepResult r = env.step(agent.greedy(obs, ties));
      obs = r.observation;
      finished += r.terminated ? 1 : 0;
      done = r.terminated || r.truncated;
    }
  }
  return finished;
}
}  // namespace

TEST_CASE("relabel: on the fruit world, each fruit's module learns from the episodes without it") {
  // One fruit an episode: each is absent from nine episodes in ten, in which only relabelling
  // teaches its module where it would be.
  int finished[2] = {0, 0};
  for (bool relabel : {false, true}) {
    AgentConfig c;
    c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.2};
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.2));
    c.seed = 5;
    c.relabel = relabel;
    ModularAgent agent(FruitModules{}, FruitTask::layout(), c);
    FruitWorld env(FruitConfig{1, 100, FruitSensors::visited});
    std::uint64_t episode = 0;
    agent.begin_episode(env.reset(episode));
    for (int step = 0; step < 20000; ++step) {
      const StepResult r = env.step(agent.act());
      agent.observe(r.observation, r.terminated);
      if (r.terminated || r.truncated) {
        agent.begin_episode(env.reset(++episode));
      }
    }
    finished[relabel ? 1 : 0] = greedy_finished(agent);
  }
  INFO("finished without relabelling " << finished[0] << ", with " << finished[1]);
  CHECK(finished[1] >= 190);  // 200 when written; 128 without relabelling
  CHECK(finished[0] + 40 < finished[1]);
}

TEST_CASE("relabel: with replay, the fruit world is learned in fewer episodes") {
  // A random behaviour for a few episodes, the relabelled agent with and without each episode
  // replayed once when it ends (AgentConfig::replay): the same updates, made again last first,
  // carry each fruit's value back along the whole episode.
  int finished[2] = {0, 0};
  for (std::int32_t replay : {0, 1}) {
    AgentConfig c;
    c.arbiter = ArbiterKind::greatest_mass;
    c.learner = {LearnerKind::mean, 0.99, StepSizeKind::constant, 0.1};
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
    c.seed = 7;
    c.relabel = true;
    c.replay = replay;
    ModularAgent agent(FruitModules{}, FruitTask::layout(), c);
    train_episodes(agent, 3);
    finished[replay] = greedy_finished(agent);
  }
  INFO("finished without replay " << finished[0] << ", with " << finished[1]);
  CHECK(finished[1] > finished[0] + 20);
}

TEST_CASE("relabel: on a one-fruit world the relabelled values are the exact ones") {
  // A bug once found here: with fruit i absent, eating the one fruit there is ends the episode;
  // with fruit i present it would go on. The relabelled update took the observed end, so module i's
  // values of moves into another fruit's cell were 5.8% low. Now it takes the end from the spec's
  // condition on the relabelled observation. Module i's exact value of a move to cell p, with
  // its fruit present and not yet eaten, is 100 gamma^d (d: the steps from p to fruit i's cell;
  // reaching it pays the latched 1 / (1 - gamma) = 100).
  const double gamma = 0.99;
  AgentConfig c;
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner = {LearnerKind::q_learning, gamma, StepSizeKind::constant, 1.0};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  c.seed = 3;
  c.relabel = true;
  ModularAgent agent(FruitModules{}, FruitTask::layout(), c);
  train_episodes(agent, 2000);
  const auto& cells = FruitWorld::fruit_cells;
  const QTable& table = agent.tables()[0];
  double worst = 0;
  int checked = 0;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    for (std::size_t j = 0; j < cells.size(); ++j) {
      if (j == i) {
        continue;
      }
      // Every move into fruit j's cell, from a neighbour, for module i.
      for (std::int32_t x = 0; x < 10; ++x) {
        for (std::int32_t y = 0; y < 10; ++y) {
          for (std::int32_t a = 0; a < 4; ++a) {
            const Cell from{x, y};
            const Cell to = grid_move(from, a, 10);
            if (!(to == cells[j]) || from == cells[j] || from == cells[i]) {
              continue;
            }
            const std::int32_t d = std::abs(to.x - cells[i].x) + std::abs(to.y - cells[i].y);
            const double exact = 100.0 * std::pow(gamma, d);
            const auto state = std::uint64_t(((x * 10 + y) * 2 + 1) * 2 + 0);
            const double learned = double(table.q(std::int64_t(i), state, a));
            worst = std::max(worst, std::fabs(learned - exact) / exact);
            ++checked;
          }
        }
      }
    }
  }
  INFO("moves checked " << checked << ", worst relative error " << worst);
  CHECK(checked > 200);
  CHECK(worst < 1e-5);  // float tables; 0.058 with the observed end
}

TEST_CASE("agent config: conflict() names the setting and the rule that validate() words") {
  AgentConfig c;
  CHECK_FALSE(c.conflict());
  c.merge.enabled = true;
  REQUIRE(c.conflict());
  CHECK(c.conflict()->setting == Setting::merge);
  CHECK(c.conflict()->rule == SettingRule::needs_statistics);
  CHECK_THROWS_WITH(c.validate(), Contains("merging needs the arbitration statistics"));
  c.arbitration.enabled = true;
  CHECK_FALSE(c.conflict());
  c.relabel = true;
  CHECK(c.conflict()->setting == Setting::relabel);
  CHECK(c.conflict()->rule == SettingRule::excludes_merge);
  c.learner.kind = LearnerKind::sarsa;
  CHECK(c.conflict()->rule == SettingRule::needs_q_or_mean);  // the learner is judged first
  c.relabel = false;
  c.learner.gamma = 1;
  CHECK(c.conflict()->setting == Setting::arbitration_stats);
  CHECK(c.conflict()->rule == SettingRule::needs_gamma_below_one);
  CHECK_THROWS_WITH(c.validate(), Contains("the arbitration statistics need a gamma below 1"));
  for (std::size_t k = 0; k < setting_names.size(); ++k) {
    CHECK(setting_name(Setting(k)) == setting_names[k]);
  }
  CHECK(setting_name(Setting::max_merged_states) == "max_merged_states");
}
