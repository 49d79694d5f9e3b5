// The agent's objective is the spec's: a dynamic modular agent and a monolithic agent that
// learns from the reference evaluator's reward, trained to convergence on small deterministic
// corridors, prefer the same actions where the spec's achievement or constant term decides.
// Both cases failed before: an achievement paid once was outweighed by a per-step penalty,
// and a constant step cost reached no module.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/modular_agent.hpp"
#include "rewardc/monolithic_agent.hpp"
#include "tests/support/analysis.hpp"

using namespace rewardc;
using rewardc::testing::require_analysis;

namespace {

constexpr std::int32_t go_left = 0;
constexpr std::int32_t go_right = 1;
constexpr double discount = 0.9;

// A corridor x in 0 .. 5, `left` and `right` one step (a wall stays put). Observation: x,
// then (with_goal) a latched bit set on reaching x = 5. With `exits`, reaching 0 or 5
// terminates the episode; otherwise episodes are truncated after 20 steps.
struct Corridor {
  bool with_goal = false;
  bool exits = false;
  std::array<std::int32_t, 2> obs{};
  int t = 0;
  Rng rng{7};

  std::span<const std::int32_t> view() const { return {obs.data(), with_goal ? 2u : 1u}; }
  std::span<const std::int32_t> reset() {
    obs = {std::int32_t(1 + rng.below(4)), 0};  // x in 1 .. 4, goal not reached
    t = 0;
    return view();
  }
  // Returns (terminated, truncated).
  std::pair<bool, bool> step(std::int32_t action) {
    obs[0] = action == go_right ? std::min(obs[0] + 1, 5) : std::max(obs[0] - 1, 0);
    if (with_goal && obs[0] == 5) {
      obs[1] = 1;
    }
    ++t;
    const bool terminated = exits && (obs[0] == 0 || obs[0] == 5);
    return {terminated, !terminated && t >= 20};
  }
};

AgentConfig config(LearnerKind learner) {
  AgentConfig c;
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner = {learner, discount, StepSizeKind::constant, 1.0};
  // Random behaviour: every (state, action) is tried; deterministic moves and alpha 1 make
  // the tables converge to the fixed point exactly.
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  c.seed = 11;
  return c;
}

// Trains the modular agent (observe(next, terminated)) or the monolithic agent
// (observe(next, the spec's reward, terminated)) for `steps` transitions.
template <class Agent, class Observe>
void train(Agent& agent, Corridor env, std::int64_t steps, Observe observe) {
  std::int64_t done = 0;
  while (done < steps) {
    agent.begin_episode(env.reset());
    while (true) {
      const std::int32_t action = agent.act();
      const auto [terminated, truncated] = env.step(action);
      ++done;
      observe(agent, env.view(), action, terminated);
      if (terminated || truncated) {
        break;
      }
    }
  }
}

struct Trained {
  std::array<std::int32_t, 5> modular{};     // greedy action at x = 0 .. 4 (goal not reached)
  std::array<std::int32_t, 5> monolithic{};  // the same for the monolithic agent
};

Trained train_both(const std::string& spec, Corridor env, LearnerKind learner) {
  auto r = require_analysis(spec);
  analyzer::DynamicModules modules(r.model, *r.decomposition);
  const ObservationLayout layout = analyzer::observation_layout(r.model);
  ModularAgent modular(modules, layout, config(learner));
  MonolithicAgent monolithic(layout, 2, config(LearnerKind::q_learning));
  analyzer::Evaluator evaluator(r.model);
  constexpr std::int64_t steps = 40000;
  train(modular, env, steps, [](auto& a, Observation next, std::int32_t, bool terminated) {
    a.observe(next, terminated);
  });
  train(monolithic, env, steps,
        [&](auto& a, Observation next, std::int32_t action, bool terminated) {
          a.observe(next, evaluator.reward(next, action), terminated);
        });
  Trained out;
  Rng ties(1);
  for (std::int32_t x = 0; x < 5; ++x) {
    const std::array<std::int32_t, 2> obs{x, 0};
    const Observation view(obs.data(), env.with_goal ? 2u : 1u);
    out.modular[std::size_t(x)] = modular.greedy(view, ties);
    out.monolithic[std::size_t(x)] = monolithic.greedy(view, ties);
  }
  return out;
}

}  // namespace

TEST_CASE("an achievement next to a per-step penalty: modular and monolithic agree",
          "[objective]") {
  // The goal pays 1 on every step once reached (eval and reward() say so); the mud at x = 3
  // and 4 costs 2 a step. From x = 2 the spec's return going right is -2 - 0.9 * 2 + 0.81 *
  // 1 / (1 - 0.9) = 4.3 > 0: cross the mud. A goal module paid once saw -3.8 + 0.81 < 0 and
  // stayed left of the mud for ever.
  const std::string spec =
      "task mud;\n"
      "sensor x : 0 .. 5;\n"
      "sensor goal : bool latched depends on x;\n"
      "action left, right;\n"
      "reward = (if goal then 1 else 0) - (if x == 3 or x == 4 then 2 else 0);\n";
  auto r = require_analysis(spec);
  REQUIRE(r.decomposition->modules.size() == 2);
  REQUIRE(std::count_if(r.decomposition->modules.begin(), r.decomposition->modules.end(),
                        [](const analyzer::Module& m) { return m.achievement; }) == 1);
  // Global greedy: each module learns the value of the arbiter's policy, so their sum is the
  // total's Q*. Local Q-learning would let each module assume its own best policy (the mud
  // module's never crosses the mud), a different error that the issue is not about.
  {
    const Trained t = train_both(spec, {.with_goal = true}, LearnerKind::global_greedy);
    CHECK(t.monolithic ==
          std::array<std::int32_t, 5>{go_right, go_right, go_right, go_right, go_right});
    CHECK(t.modular == t.monolithic);
  }
}

TEST_CASE("a constant step cost where episodes end: modular and monolithic agree", "[objective]") {
  // Exits at both ends; the right one pays 1. With a cost of 0.5 a step, from x = 1 the left
  // exit (-0.5) beats the right one (-0.5 (1 + 0.9 + 0.81 + 0.729) + 0.729 = -0.99); from
  // x = 2 the right one wins (-0.545 against -0.95). Without the cost the agent would walk
  // right from x = 1, as the modules did when the constant reached none of them.
  const std::string spec =
      "task exits;\n"
      "sensor x : 0 .. 5;\n"
      "action left, right;\n"
      "reward = (if x == 5 then 1 else 0) - 0.5;\n";
  auto r = require_analysis(spec);
  REQUIRE(r.decomposition->constant_offset == -0.5);
  CHECK_THAT(r.diagnostics, Catch::Contains("the agent pays it to every module on each step the "
                                            "module learns"));
  for (LearnerKind learner : {LearnerKind::global_greedy, LearnerKind::q_learning}) {
    INFO("learner " << int(learner));
    const Trained t = train_both(spec, {.exits = true}, learner);
    // x = 0 is an exit; no episode is ever in it, so its actions stay untried.
    CHECK(std::array{t.monolithic[1], t.monolithic[2], t.monolithic[3], t.monolithic[4]} ==
          std::array<std::int32_t, 4>{go_left, go_right, go_right, go_right});
    CHECK(std::array{t.modular[1], t.modular[2], t.modular[3], t.modular[4]} ==
          std::array{t.monolithic[1], t.monolithic[2], t.monolithic[3], t.monolithic[4]});
  }
}

TEST_CASE("an achievement module's terminal value is c / (1 - gamma)", "[objective]") {
  const std::string spec =
      "task goal;\n"
      "sensor x : 0 .. 5;\n"
      "sensor goal : bool latched depends on x;\n"
      "action left, right;\n"
      "reward = if goal then 2 else 0;\n";
  auto r = require_analysis(spec);
  REQUIRE(r.decomposition->modules.size() == 1);
  REQUIRE(r.decomposition->modules[0].achievement);
  const ObservationLayout layout = analyzer::observation_layout(r.model);
  AgentConfig c = config(LearnerKind::q_learning);
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  analyzer::DynamicModules modules(r.model, *r.decomposition);
  const std::array<std::int32_t, 2> before{4, 0};
  const std::array<std::int32_t, 2> reached{5, 1};
  // R is read on the observation reached, so the transition that sets `goal` pays 2 and so
  // does every later one: 2 / (1 - 0.9) = 20, also when the environment ends the episode
  // there (the module cannot tell an end from another state; see modular_agent.hpp).
  const float expected = float(2.0 / (1.0 - discount));
  for (bool terminated : {false, true}) {
    ModularAgent agent(modules, layout, c);
    agent.begin_episode(before);
    agent.override_action(go_right);
    agent.observe(reached, terminated);
    CHECK(agent.module_q_values(0, before)[std::size_t(go_right)] == expected);
  }
  c.learner.gamma = 1.0;
  CHECK_THROWS_WITH(ModularAgent(modules, layout, c), Catch::Contains("gamma 1"));
}

TEST_CASE("a pay-once achievement module's terminal value is c, and gamma 1 is allowed",
          "[objective]") {
  // became(goal) pays 2 on the transition that sets goal and 0 on every other. Until the
  // analyzer says so, the module is made a pay-once achievement by hand.
  const std::string spec =
      "task goal;\n"
      "sensor x : 0 .. 5;\n"
      "sensor goal : bool latched depends on x;\n"
      "action left, right;\n"
      "reward = 2 * became(goal);\n";
  auto r = require_analysis(spec);
  REQUIRE(r.decomposition->modules.size() == 1);
  analyzer::Decomposition d = *r.decomposition;
  analyzer::Module& m = d.modules[0];
  REQUIRE(m.previous_slots == std::vector<analyzer::SlotId>{1});
  m.achievement = true;
  m.achievement_slot = 1;
  const ObservationLayout layout = analyzer::observation_layout(r.model);
  const std::array<std::int32_t, 2> before{4, 0};
  const std::array<std::int32_t, 2> reached{5, 1};
  const std::array<std::int32_t, 2> after{4, 1};
  for (bool pays_once : {true, false}) {
    m.achievement_pays_once = pays_once;
    analyzer::DynamicModules modules(r.model, d);
    CHECK(modules.achievement_pays_once(0) == pays_once);
    CHECK(modules.reward_tabulated(0));  // over the transition: reached and previous digits
    CHECK(modules.transition_reward(0, 0, before, reached, go_right) == 2.0);
    CHECK(modules.transition_reward(0, 0, reached, after, go_left) == 0.0);
    CHECK(modules.reward(0, 0, reached, go_right) == 0.0);  // no predecessor: prev reads it
    for (double gamma : {discount, 1.0}) {
      INFO("pays once " << pays_once << ", gamma " << gamma);
      AgentConfig c = config(LearnerKind::q_learning);
      c.learner.gamma = gamma;
      c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
      if (!pays_once && gamma == 1.0) {
        CHECK_THROWS_WITH(ModularAgent(modules, layout, c), Catch::Contains("gamma 1"));
        continue;
      }
      for (bool terminated : {false, true}) {
        ModularAgent agent(modules, layout, c);
        agent.begin_episode(before);
        agent.override_action(go_right);
        agent.observe(reached, terminated);
        // Alpha 1: the target itself. Paid once, c; latched (the latched reading of the same
        // module), c / (1 - gamma).
        const float expected = pays_once ? 2.0f : float(2.0 / (1.0 - gamma));
        CHECK(agent.module_q_values(0, before)[std::size_t(go_right)] == expected);
        CHECK_FALSE(agent.module_voting(0));
      }
    }
  }
}

TEST_CASE("a module pays a step cost on each of its steps, up to its own goal", "[objective]") {
  // One achievement module: its goal's transition pays 2 / (1 - gamma) for the latched reward and
  // the cost's end value -gamma k / (1 - gamma); counted from k / (1 - gamma), as the agent
  // counts values, that is the spec's r + k with the cost of every later step removed.
  const std::string spec =
      "task goal;\n"
      "sensor x : 0 .. 5;\n"
      "sensor goal : bool latched depends on x;\n"
      "action left, right;\n"
      "reward = (if goal then 2 else 0) - 0.5;\n";
  auto r = require_analysis(spec);
  REQUIRE(r.decomposition->modules.size() == 1);
  REQUIRE(r.decomposition->constant_offset == -0.5);
  const ObservationLayout layout = analyzer::observation_layout(r.model);
  AgentConfig c = config(LearnerKind::q_learning);
  analyzer::DynamicModules modules(r.model, *r.decomposition);
  const std::array<std::int32_t, 2> start{3, 0};
  const std::array<std::int32_t, 2> before{4, 0};
  const std::array<std::int32_t, 2> reached{5, 1};
  ModularAgent agent(modules, layout, c);
  agent.begin_episode(before);
  agent.override_action(go_right);
  agent.observe(reached, false);
  const double end_value = 0.9 * 0.5 / (1.0 - 0.9);
  CHECK(agent.module_q_values(0, before)[std::size_t(go_right)] ==
        float(2.0 / (1.0 - 0.9) + end_value));
  // A step that ends nothing pays nothing in this form (0 + gamma * max Q(s') with Q(s') 0).
  agent.begin_episode(start);
  agent.override_action(go_left);
  agent.observe(std::array<std::int32_t, 2>{2, 0}, false);
  CHECK(agent.module_q_values(0, start)[std::size_t(go_left)] == 0.0f);
  // Truncated and terminated differ only at the end: a terminal step pays the end value.
  ModularAgent ending(modules, layout, c);
  ending.begin_episode(start);
  ending.override_action(go_left);
  ending.observe(std::array<std::int32_t, 2>{2, 0}, true);
  CHECK(ending.module_q_values(0, start)[std::size_t(go_left)] == float(end_value));
  // At gamma 1 the module is paid k on every step.
  AgentConfig undiscounted = c;
  undiscounted.learner.gamma = 1.0;
  const std::string plain =
      "task walk;\n"
      "sensor x : 0 .. 5 depends on x;\n"
      "action left, right;\n"
      "reward = (if x == 5 then 1 else 0) - 0.5;\n";
  auto w = require_analysis(plain);
  analyzer::DynamicModules walk(w.model, *w.decomposition);
  ModularAgent each_step(walk, analyzer::observation_layout(w.model), undiscounted);
  each_step.begin_episode(std::array<std::int32_t, 1>{3});
  each_step.override_action(go_left);
  each_step.observe(std::array<std::int32_t, 1>{2}, false);
  CHECK(each_step.module_q_values(0, std::array<std::int32_t, 1>{3})[std::size_t(go_left)] ==
        -0.5f);
}

TEST_CASE("a module that sees the episode's end is paid the step cost alone", "[objective]") {
  // The x module sees the end (x == 5); the mud module does not. The cost is the x module's
  // alone: the modules' rewards then sum to the spec's on every transition, and the mud module,
  // which cannot tell when the end comes, keeps values that do not depend on it.
  const std::string spec =
      "task pay;\n"
      "sensor x : 0 .. 5 depends on x;\n"
      "sensor mud : bool depends on mud;\n"
      "action left, right;\n"
      "reward = (if x == 5 then 1 else 0) - 2 * mud - 0.5;\n"
      "terminates when x == 5;\n";
  auto r = require_analysis(spec);
  const analyzer::Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  REQUIRE(d.constant_payer >= 0);
  const auto payer = std::size_t(d.constant_payer);
  CHECK(d.modules[payer].name == "x");
  const analyzer::PaymentRule rule = analyzer::constant_payment(d);
  CHECK(rule.exact);
  CHECK_THAT(rule.rule, Catch::StartsWith("exact: module 'x' alone is paid it"));
  CHECK_THAT(r.diagnostics, Catch::Contains("the agent pays it to module 'x' alone"));

  analyzer::DynamicModules modules(r.model, d);
  REQUIRE(modules.constant_payer() == std::int32_t(payer));
  const ObservationLayout layout = analyzer::observation_layout(r.model);
  ModularAgent agent(modules, layout, config(LearnerKind::q_learning));
  const std::array<std::int32_t, 2> before{4, 1};
  agent.begin_episode(before);
  agent.override_action(go_right);
  agent.observe(std::array<std::int32_t, 2>{5, 1}, true);
  // The x module: 1 and the cost's end value -gamma k / (1 - gamma); the mud module: -2 alone
  // (before the payer, it was paid the end value too).
  const double end_value = 0.9 * 0.5 / (1.0 - 0.9);
  CHECK(agent.module_q_values(std::int32_t(payer), before)[std::size_t(go_right)] ==
        float(1.0 + end_value));
  CHECK(agent.module_q_values(std::int32_t(1 - payer), before)[std::size_t(go_right)] == -2.0f);
}

TEST_CASE("no module is the payer where none sees the end and learns to it", "[objective]") {
  auto payer_of = [](const std::string& spec) {
    auto r = require_analysis(spec);
    return r.decomposition->constant_payer;
  };
  const std::string head =
      "task nopay;\n"
      "sensor x : 0 .. 5 depends on x;\n"
      "sensor mud : bool depends on mud;\n"
      "action left, right;\n"
      "reward = (if x == 5 then 1 else 0) - 2 * mud - 0.5;\n";
  // No declared end: none can see it.
  CHECK(payer_of(head) == -1);
  // The end reads what no module sees whole.
  CHECK(payer_of(head + "terminates when x == 5 and mud;\n") == -1);
  // 'terminates never' reads nothing: the first lone module that is no achievement pays.
  CHECK(payer_of(head + "terminates never;\n") == 0);
  // The module that sees the end is an achievement: it stops at its goal, so it cannot pay
  // the costs until the end.
  CHECK(payer_of("task goal;\n"
                 "sensor x : 0 .. 5;\n"
                 "sensor goal : bool latched depends on x;\n"
                 "action left, right;\n"
                 "reward = goal - 0.5;\n"
                 "terminates when goal;\n") == -1);
  // Family members would each pay.
  CHECK(payer_of("task fam;\n"
                 "sensor x[i : 2] : 0 .. 3 depends on x[i];\n"
                 "action left, right;\n"
                 "reward = sum(i : 0 .. 1) (if x[i] == 3 then 1 else 0) - 0.5;\n"
                 "terminates never;\n") == -1);
  // No constant terms: nothing to pay.
  CHECK(payer_of("task free;\n"
                 "sensor x : 0 .. 5 depends on x;\n"
                 "action left, right;\n"
                 "reward = (if x == 5 then 1 else 0);\n"
                 "terminates when x == 5;\n") == -1);
}

namespace {

// examples/gridworld_latched.rwd with a step cost of `cost`.
std::string costly_grid(double cost) {
  return "task gridcost;\n"
         "const N = 10;\n"
         "const SIZE = 20;\n"
         "sensor x : 0 .. SIZE-1;\n"
         "sensor y : 0 .. SIZE-1;\n"
         "sensor visited[N] : bool latched depends on x, y;\n"
         "action up, down, left, right;\n"
         "reward = sum(i : 0 .. N-1) visited[i] / N - " +
         std::to_string(cost) + ";\n";
}

// Trains as `rewardc run SPEC --env gridworld --seed SEED` does (one world, reset with the
// seed) and returns the greedy episode's length after training (the step cap if it fails).
std::int32_t greedy_length_after(const std::string& spec, AgentConfig c, std::uint64_t seed,
                                 std::int64_t steps) {
  auto r = require_analysis(spec);
  GridWorld world;
  c.seed = seed;
  ModularAgent agent(analyzer::DynamicModules(r.model, *r.decomposition), world.layout(), c);
  std::int32_t action = agent.begin_episode(world.reset(seed));
  for (std::int64_t t = 0; t < steps; ++t) {
    const StepResult step = world.step(action);
    action = agent.observe(step.observation, step.terminated);
    if (step.terminated || step.truncated) {
      action = agent.begin_episode(world.reset(seed));
    }
  }
  Observation obs = world.reset(seed);
  Rng ties(seed);
  for (std::int32_t t = 1;; ++t) {
    const StepResult step = world.step(agent.greedy(obs, ties));
    if (step.terminated) {
      return t;
    }
    if (step.truncated) {
      return world.config().step_cap;
    }
    obs = step.observation;
  }
}

}  // namespace

TEST_CASE("the grid world with a step cost: the greedy episode finishes as without it",
          "[objective]") {
  // The case at smoke size (bench/step_cost.sh runs the whole matrix): under the rule
  // before, a cost of 0.1 or more reached no goal in 1,000 steps on any seed.
  for (const bool fast : {false, true}) {
    // rewardc run's defaults, and its --alpha 1 --epsilon 0.3.
    AgentConfig c;
    c.arbiter = ArbiterKind::nearest_neighbor;
    c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, fast ? 1.0 : 0.1};
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(fast ? 0.3 : 0.1));
    for (const std::uint64_t seed : {1u, 2u}) {
      INFO("alpha " << c.learner.alpha << ", seed " << seed);
      const std::int32_t without = greedy_length_after(costly_grid(0), c, seed, 300'000);
      REQUIRE(without < 1000);
      for (const double cost : {1.0}) {
        INFO("cost " << cost);
        const std::int32_t with = greedy_length_after(costly_grid(cost), c, seed, 300'000);
        CHECK(with < 1000);
        CHECK(double(with) <= 1.1 * double(without));
      }
    }
  }
}
