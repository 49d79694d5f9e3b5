// Each learner converges on small MDPs to the values value iteration computes here.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include <rewardc/learner.hpp>
#include <rewardc/modular_agent.hpp>

#include "test_mdp.hpp"

using namespace rewardc;
using namespace rewardc::test;

namespace {

AgentConfig config_for(LearnerKind kind, double gamma, StepSizeKind step, double alpha,
                       ExplorationConfig exploration) {
  AgentConfig c;
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner = {kind, gamma, step, alpha};
  c.exploration = exploration;
  c.seed = 17;
  return c;
}

const ExplorationConfig random_behaviour =
    ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));

// Three states: from 0 action 0 goes to 1, action 1 to 2; from 1 and 2 both go back to 0.
// Module 1 likes reaching 1 (+1); module 2 dislikes it (-2) and likes 2 (+0.5). By hand, with
// gamma 1/2: the total prefers 2, V*(0) = 0.5 + V*(0) / 4 = 2/3, Q*(1, .) = 1/3; alone,
// module 1 has V(0) = 4/3 and module 2 has V(0) = 2/3, so local Q-learning's sum at state 1
// is 2/3 + 1/3 = 1, an over-estimate of 2/3.
Mdp conflict() {
  Mdp m{3, 2, std::vector<double>(18, 0.0), std::vector<bool>(3, false)};
  auto set = [&](int s, int a, int n) { m.p[std::size_t((s * 2 + a) * 3 + n)] = 1; };
  set(0, 0, 1);
  set(0, 1, 2);
  set(1, 0, 0);
  set(1, 1, 0);
  set(2, 0, 0);
  set(2, 1, 0);
  return m;
}
const RewardFn likes_one = [](int n, int) { return n == 1 ? 1.0 : 0.0; };
const RewardFn likes_two = [](int n, int) { return (n == 1 ? -2.0 : 0.0) + (n == 2 ? 0.5 : 0.0); };
const RewardFn total = [](int n, int a) { return likes_one(n, a) + likes_two(n, a); };

}  // namespace

TEST_CASE("a TD step by hand") {
  LearnerConfig c{LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.1};
  float q = 0;
  std::uint32_t n = 0;
  td_update(c, q, n, 10.0);
  CHECK(q == 1.0f);
  CHECK(n == 1);
  // 1/n: the running mean of the targets 2, 4, 6 is 2, 3, 4.
  c.step_size = StepSizeKind::inverse_visits;
  q = 123;
  n = 0;
  td_update(c, q, n, 2.0);
  CHECK(q == 2.0f);
  td_update(c, q, n, 4.0);
  CHECK(q == 3.0f);
  td_update(c, q, n, 6.0);
  CHECK(q == 4.0f);
  CHECK(n == 3);
  const std::vector<float> next{1, 7, 3};
  CHECK(td_target(c, 1.0, false, next.data(), 3, 2) == Approx(1 + 0.9 * 7));
  c.kind = LearnerKind::sarsa;
  CHECK(td_target(c, 1.0, false, next.data(), 3, 2) == Approx(1 + 0.9 * 3));
  c.kind = LearnerKind::global_greedy;
  CHECK(td_target(c, 1.0, false, next.data(), 3, 0) == Approx(1 + 0.9 * 1));
  // The mean over the three actions, (1 + 7 + 3) / 3, whatever the next action.
  c.kind = LearnerKind::mean;
  CHECK(td_target(c, 1.0, false, next.data(), 3, 0) == Approx(1 + 0.9 * 11.0 / 3.0));
  CHECK(td_target(c, 1.0, false, next.data(), 3, 2) == Approx(1 + 0.9 * 11.0 / 3.0));
  CHECK(bootstrap_value<LearnerKind::mean>(next.data(), std::integral_constant<std::int32_t, 3>{},
                                           1) == Approx(11.0 / 3.0));
  CHECK(td_target(c, 1.0, true, next.data(), 3, 0) == 1.0);
  CHECK(learner_name(LearnerKind::mean) == "mean");
  CHECK(parse_learner("mean") == LearnerKind::mean);
  CHECK(td_target(c, 1.0, true, next.data(), 3, 0) == 1.0);
  CHECK_THROWS_AS((LearnerConfig{LearnerKind::q_learning, 1.5}.validate()), std::invalid_argument);
}

TEST_CASE("Q-learning converges on a deterministic chain") {
  const Mdp mdp = chain(6);
  const RewardFn reward = [](int n, int) { return n == 5 ? 1.0 : 0.0; };
  const auto expected = value_iteration(mdp, reward, 0.9);
  // By hand: Q*(4, right) = 1 and Q*(s, right) = 0.9^(4 - s).
  REQUIRE(expected[4 * 2 + 1] == Approx(1.0));
  REQUIRE(expected[0 * 2 + 1] == Approx(std::pow(0.9, 4)));
  ModularAgent agent(
      MdpModules{6, 2, {reward}}, {{"s", 6, 0}},
      config_for(LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.5, random_behaviour));
  train(agent, mdp, 0, 20000, 100, 1);
  const QTable& t = agent.tables()[0];
  for (int s = 0; s < 5; ++s) {
    for (int a = 0; a < 2; ++a) {
      CHECK(t.q(0, std::uint64_t(s), a) == Approx(expected[std::size_t(s * 2 + a)]).margin(1e-4));
    }
  }
  // The terminal state is never left, so never updated.
  CHECK(t.q(0, 5, 0) == 0.0f);
  CHECK(t.q(0, 5, 1) == 0.0f);
}

TEST_CASE("Q-learning with 1/n step sizes converges on a stochastic two-state MDP") {
  // Switching (action 1) succeeds with probability 0.7 and costs 0.2; being in state 1 pays 1.
  Mdp mdp{2, 2, std::vector<double>(8, 0.0), {false, false}};
  auto set = [&](int s, int a, int n, double p) { mdp.p[std::size_t((s * 2 + a) * 2 + n)] = p; };
  set(0, 0, 0, 1);
  set(1, 0, 1, 1);
  set(0, 1, 1, 0.7);
  set(0, 1, 0, 0.3);
  set(1, 1, 0, 0.7);
  set(1, 1, 1, 0.3);
  const RewardFn reward = [](int n, int a) { return (n == 1 ? 1.0 : 0.0) - (a == 1 ? 0.2 : 0.0); };
  const auto expected = value_iteration(mdp, reward, 0.5);
  // By hand: staying in 1 forever is worth 1 / (1 - 0.5) = 2.
  REQUIRE(expected[1 * 2 + 0] == Approx(2.0));
  ModularAgent agent(
      MdpModules{2, 2, {reward}}, {{"s", 2, 0}},
      config_for(LearnerKind::q_learning, 0.5, StepSizeKind::inverse_visits, 0, random_behaviour));
  train(agent, mdp, 0, 200000, 50, 2);
  const QTable& t = agent.tables()[0];
  std::uint64_t visits = 0;
  for (int s = 0; s < 2; ++s) {
    for (int a = 0; a < 2; ++a) {
      CHECK(t.q(0, std::uint64_t(s), a) == Approx(expected[std::size_t(s * 2 + a)]).margin(0.02));
      visits += t.visits(0, std::uint64_t(s), a);
    }
  }
  CHECK(visits == 200000);
}

TEST_CASE("Sarsa with decaying epsilon learns the optimal chain policy and its values") {
  const Mdp mdp = chain(6);
  const RewardFn reward = [](int n, int a) { return (n == 5 ? 1.0 : 0.0) - (a == 0 ? 0.05 : 0.0); };
  const auto expected = value_iteration(mdp, reward, 0.9);
  ModularAgent agent(
      MdpModules{6, 2, {reward}}, {{"s", 6, 0}},
      config_for(LearnerKind::sarsa, 0.9, StepSizeKind::constant, 0.5,
                 ExplorationConfig::epsilon_greedy(Schedule::linear(1.0, 0.0, 15000))));
  train(agent, mdp, 0, 20000, 100, 3);
  const QTable& t = agent.tables()[0];
  for (int s = 0; s < 5; ++s) {
    // Greedy is "right" everywhere, and on-policy values match the optimum along it.
    CHECK(t.q(0, std::uint64_t(s), 1) > t.q(0, std::uint64_t(s), 0));
    CHECK(t.q(0, std::uint64_t(s), 1) == Approx(expected[std::size_t(s * 2 + 1)]).margin(1e-3));
    std::int32_t obs = s;
    CHECK(agent.greedy(std::span<const std::int32_t>(&obs, 1)) == 1);
  }
}

TEST_CASE("Sarsa bootstraps on the action actually taken next") {
  // gamma 1, alpha 1: Q(0, a) becomes r + Q(1, a') exactly, for the a' the agent chose.
  const RewardFn reward = [](int, int) { return 0.0; };
  ModularAgent agent(
      MdpModules{2, 2, {reward}}, {{"s", 2, 0}},
      config_for(LearnerKind::sarsa, 1.0, StepSizeKind::constant, 1.0, random_behaviour));
  agent.tables()[0].q(0, 1, 0) = 10;
  agent.tables()[0].q(0, 1, 1) = 20;
  for (int i = 0; i < 20; ++i) {
    std::int32_t s = 0;
    agent.begin_episode(std::span<const std::int32_t>(&s, 1));
    const std::int32_t a = agent.act();
    s = 1;
    const std::int32_t next = agent.observe(std::span<const std::int32_t>(&s, 1), false);
    CHECK(agent.tables()[0].q(0, 0, a) == (next == 0 ? 10.0f : 20.0f));
  }
}

TEST_CASE(
    "global-greedy bootstrapping converges to the total's Q*, local Q-learning over-estimates") {
  const Mdp mdp = conflict();
  const auto q_total = value_iteration(mdp, total, 0.5);
  const auto q_one = value_iteration(mdp, likes_one, 0.5);
  const auto q_two = value_iteration(mdp, likes_two, 0.5);
  REQUIRE(q_total[1 * 2 + 0] == Approx(1.0 / 3));
  REQUIRE(q_one[1 * 2 + 0] + q_two[1 * 2 + 0] == Approx(1.0));

  ModularAgent global(
      MdpModules{3, 2, {likes_one, likes_two}}, {{"s", 3, 0}},
      config_for(LearnerKind::global_greedy, 0.5, StepSizeKind::constant, 0.5, random_behaviour));
  train(global, mdp, 0, 20000, 20, 4);
  ModularAgent local(
      MdpModules{3, 2, {likes_one, likes_two}}, {{"s", 3, 0}},
      config_for(LearnerKind::q_learning, 0.5, StepSizeKind::constant, 0.5, random_behaviour));
  train(local, mdp, 0, 20000, 20, 4);

  // Under global greedy each module learns its share of the optimal policy (go to 2).
  const std::vector<int> optimal{1, 0, 0};
  const auto share_one = evaluate_policy(mdp, likes_one, 0.5, optimal);
  const auto share_two = evaluate_policy(mdp, likes_two, 0.5, optimal);
  const QTable& g = global.tables()[0];
  const QTable& l = local.tables()[0];
  for (int s = 0; s < 3; ++s) {
    for (int a = 0; a < 2; ++a) {
      const auto i = std::size_t(s * 2 + a);
      const auto us = std::uint64_t(s);
      CHECK(double(g.q(0, us, a)) + double(g.q(1, us, a)) == Approx(q_total[i]).margin(1e-4));
      CHECK(g.q(0, us, a) == Approx(share_one[i]).margin(1e-4));
      CHECK(g.q(1, us, a) == Approx(share_two[i]).margin(1e-4));
      // Local Q-learning: each module its own optimum, whatever the other wants.
      CHECK(l.q(0, us, a) == Approx(q_one[i]).margin(1e-4));
      CHECK(l.q(1, us, a) == Approx(q_two[i]).margin(1e-4));
    }
  }
  CHECK(double(l.q(0, 1, 0)) + double(l.q(1, 1, 0)) > q_total[2] + 0.6);
}

TEST_CASE("the mean learner converges to the random policy's values whatever the behaviour") {
  // HRA's heads: each module learns Q^rand of its own reward, from greedy behaviour as from
  // random. By hand on `conflict` with gamma 1/2, module 1: Q(1, .) = Q(2, .) = V(0) / 2 and
  // V(0) = (1 + V(0)/4 + V(0)/4) / 2, so V(0) = 2/3 and Q(0, 0) = 1 + 1/6, Q(0, 1) = 1/6.
  const Mdp mdp = conflict();
  const auto q_one = evaluate_random_policy(mdp, likes_one, 0.5);
  const auto q_two = evaluate_random_policy(mdp, likes_two, 0.5);
  REQUIRE(q_one[0] == Approx(7.0 / 6.0));
  REQUIRE(q_one[1] == Approx(1.0 / 6.0));
  for (const double epsilon : {1.0, 0.3}) {
    ModularAgent agent(MdpModules{3, 2, {likes_one, likes_two}}, {{"s", 3, 0}},
                       config_for(LearnerKind::mean, 0.5, StepSizeKind::constant, 0.5,
                                  ExplorationConfig::epsilon_greedy(Schedule::constant(epsilon))));
    train(agent, mdp, 0, 20000, 20, 4);
    const QTable& t = agent.tables()[0];
    for (int s = 0; s < 3; ++s) {
      for (int a = 0; a < 2; ++a) {
        const auto i = std::size_t(s * 2 + a);
        CHECK(t.q(0, std::uint64_t(s), a) == Approx(q_one[i]).margin(1e-4));
        CHECK(t.q(1, std::uint64_t(s), a) == Approx(q_two[i]).margin(1e-4));
      }
    }
  }
}

TEST_CASE("learner: one name table, in enum order, both ways") {
  for (std::size_t k = 0; k < learner_names.size(); ++k) {
    CHECK(learner_name(LearnerKind(k)) == learner_names[k]);
    CHECK(parse_learner(learner_names[k]) == LearnerKind(k));
  }
  CHECK(learner_name(LearnerKind::q_learning) == "q");
  CHECK_FALSE(parse_learner("q_learning"));
}
