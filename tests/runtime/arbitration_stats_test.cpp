// ModularAgent's arbitration statistics: counted as hand-computed on one-state tasks whose
// tables sit at their fixed point, with the warm-up, exploring steps and each learner; and
// turned on, they change no action, table or draw.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include <rewardc/modular_agent.hpp>
#include <rewardc/monolithic_agent.hpp>

#include "ranged_tasks.hpp"
#include "test_mdp.hpp"

using namespace rewardc;
using rewardc::test::conflict_task;
using rewardc::test::penalty_task;
using rewardc::test::RangedModules;

namespace {

AgentConfig stats_config(ArbiterKind arbiter, LearnerKind learner, std::uint64_t warmup) {
  AgentConfig c;
  c.arbiter = arbiter;
  c.learner = {learner, 0.5, StepSizeKind::constant, 0.5};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  c.arbitration.enabled = true;
  c.arbitration.warmup = warmup;
  return c;
}

using Agent = ModularAgent<RangedModules>;

// Sets the tables to their fixed point and trains `steps` transitions, episodes of `cap`.
void train_at_fixed_point(Agent& agent, const std::array<std::array<float, 2>, 2>& q, int steps,
                          int cap) {
  for (std::int64_t i = 0; i < 2; ++i) {
    for (std::int32_t a = 0; a < 2; ++a) {
      agent.tables()[0].q(i, 0, a) = q[std::size_t(i)][std::size_t(a)];
    }
  }
  test::train(agent, test::one_state, 0, std::uint64_t(steps), cap, 1);
}

}  // namespace

TEST_CASE("arbitration statistics: the penalty each arbiter's deciders foresee or not") {
  const std::array<std::array<float, 2>, 2> q{{{2.0f, 1.0f}, {-6.0f, -7.0f}}};
  // The values below are these learners' fixed points by hand; the mean's differ (its own
  // convergence is in learner_test.cpp).
  for (LearnerKind learner :
       {LearnerKind::q_learning, LearnerKind::sarsa, LearnerKind::global_greedy}) {
    INFO(learner_name(learner));
    Agent nn(penalty_task(), {{"s", 1, 0}},
             stats_config(ArbiterKind::nearest_neighbor, learner, 10));
    train_at_fixed_point(nn, q, 100, 1000);
    CHECK(nn.tables()[0].q(1, 0, 0) == -6.0f);  // still at the fixed point
    const ArbitrationStats& s = nn.arbitration_stats();
    CHECK(s.steps == 90);  // steps 11 .. 100
    CHECK(s.greedy_steps == 90);
    CHECK(s.losses_above == 0);
    CHECK(s.relative_loss == 0.0);
    CHECK(s.penalties == 90);
    CHECK(s.surprises == 90);
    CHECK(nn.reward_scale() == 4.0);
    REQUIRE(nn.module_scales().size() == 2);
    CHECK(nn.module_scales()[1].reward == 4.0);
    CHECK(nn.module_scales()[1].value == 8.0);

    Agent gm(penalty_task(), {{"s", 1, 0}}, stats_config(ArbiterKind::greatest_mass, learner, 10));
    train_at_fixed_point(gm, q, 100, 1000);
    CHECK(gm.arbitration_stats().penalties == 90);
    CHECK(gm.arbitration_stats().surprises == 0);
  }
}

TEST_CASE("arbitration statistics: the loss of each arbiter's choice, step by step") {
  const std::array<std::array<float, 2>, 2> q{{{2.0f, 1.0f}, {-3.0f, 0.0f}}};
  Agent nn(conflict_task(), {{"s", 1, 0}},
           stats_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 0));
  // Episodes of 7 steps: the choice a truncated episode drops is not counted; the new
  // episode's first choice is.
  train_at_fixed_point(nn, q, 50, 7);
  const ArbitrationStats& s = nn.arbitration_stats();
  CHECK(s.steps == 50);
  CHECK(s.greedy_steps == 50);
  CHECK(s.losses_above == 50);  // 0.5 > 0.1
  CHECK(s.relative_loss == 25.0);
  CHECK(s.value_loss == 150.0);
  CHECK(s.worst_loss == 25.0);
  CHECK(s.penalties == 50);  // 1 - 3 = -2 < -0.1 x 3
  CHECK(s.surprises == 50);

  AgentConfig high = stats_config(ArbiterKind::greatest_mass, LearnerKind::q_learning, 0);
  high.arbitration.loss_threshold = 0.5;  // not above: the loss is 0.5 exactly
  Agent gm(conflict_task(), {{"s", 1, 0}}, high);
  train_at_fixed_point(gm, q, 50, 7);
  const ArbitrationStats& g = gm.arbitration_stats();
  CHECK(g.greedy_steps == 50);
  CHECK(g.losses_above == 0);
  CHECK(g.relative_loss == 25.0);  // module 0 gives up 1 of its 2
  CHECK(g.value_loss == 50.0);
  CHECK(g.penalties == 0);  // action 1 pays 0

  // Relevance: under nearest neighbor module 1 (values -3 and 0, scale 6) takes part while
  // its |-3| reaches the relevance times 6, and its loss goes with it.
  for (const auto& [relevance, loss] : {std::pair{0.5, 25.0}, {0.6, 0.0}}) {
    AgentConfig c = stats_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 0);
    c.arbitration.relevance = relevance;
    Agent agent(conflict_task(), {{"s", 1, 0}}, c);
    train_at_fixed_point(agent, q, 50, 7);
    CHECK(agent.arbitration_stats().relative_loss == loss);
  }
}

TEST_CASE("arbitration statistics: only the arbiter's own choices are measured") {
  const std::array<std::array<float, 2>, 2> q{{{2.0f, 1.0f}, {-3.0f, 0.0f}}};
  AgentConfig c = stats_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 0);
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  // Q* is a fixed point for every action, the exploring ones too: the tables stay put.
  Agent agent(conflict_task(), {{"s", 1, 0}}, c);
  train_at_fixed_point(agent, q, 2000, 2000);
  const ArbitrationStats& s = agent.arbitration_stats();
  CHECK(s.steps == 2000);
  // Uniform actions: about half of them are the arbiter's action 0.
  CHECK(s.greedy_steps > 800);
  CHECK(s.greedy_steps < 1200);
  CHECK(s.losses_above == s.greedy_steps);
  CHECK(s.relative_loss == 0.5 * double(s.greedy_steps));
  CHECK(s.penalties == s.greedy_steps);  // action 1 pays 0: only measured steps count
}

TEST_CASE("arbitration statistics change no action, table or draw") {
  // Two goals on a line of 6 cells, one at each end, and a step cost: every arbiter and
  // learner, with exploration, conflicts and achievements.
  RangedModules m = test::two_goals_on_a_line();
  const test::Mdp line = test::chain(6);
  for (ArbiterKind arbiter : test::every_arbiter) {
    for (LearnerKind learner : test::every_learner) {
      INFO(arbiter_name(arbiter) << " " << learner_name(learner));
      AgentConfig off;
      off.arbiter = arbiter;
      off.learner = {learner, 0.9, StepSizeKind::constant, 0.3};
      off.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.2));
      off.seed = 11;
      AgentConfig on = off;
      on.arbitration.enabled = true;
      on.arbitration.relevance = 0.0;
      on.arbitration.warmup = 0;
      on.arbitration.surprise_threshold = 0.0;
      Agent a(m, {{"s", 6, 0}}, off);
      Agent b(m, {{"s", 6, 0}}, on);
      test::train(a, line, 2, 5000, 30, 4);
      test::train(b, line, 2, 5000, 30, 4);
      const QTable& ta = a.tables()[0];
      const QTable& tb = b.tables()[0];
      CHECK(std::memcmp(ta.values().data(), tb.values().data(),
                        std::size_t(ta.values().size()) * sizeof(float)) == 0);
      CHECK(std::memcmp(ta.visit_counts().data(), tb.visit_counts().data(),
                        std::size_t(ta.visit_counts().size()) * sizeof(std::uint32_t)) == 0);
      CHECK(a.rng() == b.rng());
      CHECK(a.act() == b.act());
      CHECK(a.arbitration_stats() == ArbitrationStats{});
      CHECK(b.arbitration_stats().steps == 5000);
      CHECK(b.arbitration_stats().greedy_steps > 0);
      CHECK(b.arbitration_stats().penalties > 0);  // the step cost, at threshold 0
    }
  }
}

TEST_CASE("arbitration statistics refuse what they cannot measure") {
  AgentConfig c = stats_config(ArbiterKind::greatest_mass, LearnerKind::q_learning, 0);
  // A module set without reward ranges.
  test::MdpModules plain;
  plain.state_count = 1;
  plain.actions = 2;
  plain.rewards = {[](int, int) { return 1.0; }};
  try {
    ModularAgent agent(plain, {{"s", 1, 0}}, c);
    FAIL("the agent measured without reward ranges");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), Catch::Contains("need each module's reward range"));
  }
  AgentConfig off = c;
  off.arbitration.enabled = false;
  CHECK_NOTHROW(ModularAgent(plain, {{"s", 1, 0}}, off));
  // Gamma 1: no value scale.
  AgentConfig undiscounted = c;
  undiscounted.learner.gamma = 1.0;
  CHECK_THROWS_WITH(Agent(penalty_task(), {{"s", 1, 0}}, undiscounted),
                    Catch::Contains("need a gamma below 1"));
  // Thresholds outside [0, 1].
  for (double bad : {-0.1, 1.5, std::nan("")}) {
    for (int which = 0; which < 3; ++which) {
      AgentConfig wrong = c;
      double& field = which == 0   ? wrong.arbitration.relevance
                      : which == 1 ? wrong.arbitration.loss_threshold
                                   : wrong.arbitration.surprise_threshold;
      field = bad;
      CHECK_THROWS_WITH(Agent(penalty_task(), {{"s", 1, 0}}, wrong),
                        Catch::Contains("must be in [0, 1]"));
    }
  }
  // A monolithic agent has no arbiter to measure.
  CHECK_THROWS_WITH(MonolithicAgent({{"s", 1, 0}}, 2, c), Catch::Contains("has no arbiter"));
}
