// The dynamic module set: groups and families, mixed-radix indices, module rewards that sum to
// the spec's reward (split terms included), and the runtime agent running on it.
#include <catch2/catch.hpp>

#include <array>
#include <bit>
#include <string>
#include <utility>

#include "analyzer/decompose/separability.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/modular_agent.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/spec_generator.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;

namespace {

// Every module's reward, summed over groups and members, plus the dropped constants.
double modules_total(DynamicModules& modules, const Decomposition& d,
                     std::span<const std::int32_t> obs, std::int32_t action) {
  double total = d.constant_offset;
  for (std::int32_t g = 0; g < modules.group_count(); ++g) {
    for (std::int64_t i = 0; i < modules.family_size(g); ++i) {
      total += modules.reward(g, i, obs, action);
    }
  }
  return total;
}

std::vector<std::int32_t> random_observation(const Model& model, SplitMix64& rng) {
  std::vector<std::int32_t> obs;
  for (const Slot& slot : model.slots) {
    obs.push_back(slot.domain.low + static_cast<std::int32_t>(rng.below(slot.domain.size())));
  }
  return obs;
}

}  // namespace

TEST_CASE("dynamic modules: the grid world is one group of ten members", "[dynamic]") {
  auto r = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
  DynamicModules modules(r.model, *r.decomposition);
  REQUIRE(modules.group_count() == 1);
  CHECK(modules.family_size(0) == 10);
  CHECK(modules.states(0) == 800);
  CHECK(modules.action_count() == 4);
  CHECK(modules.achievement_slot(0, 3) == 2 + 3);
  CHECK(modules.layout().size() == 12);
  CHECK(modules.layout()[4].name == "visited[2]");
  // x = 7, y = 11, visited[3] = 1: ((7 * 20) + 11) * 2 + 1 for member 3, + 0 for member 4
  std::vector<std::int32_t> obs(12, 0);
  obs[0] = 7;
  obs[1] = 11;
  obs[2 + 3] = 1;
  CHECK(modules.index(0, 3, obs) == 303);
  CHECK(modules.index(0, 4, obs) == 302);
  CHECK(modules.reward(0, 3, obs, 0) == 1.0 / 10);
  CHECK(modules.reward(0, 4, obs, 0) == 0.0);
  // The analysis's range, which the arbitration statistics scale by.
  CHECK(modules.reward_range(0, 7).low == 0.0);
  CHECK(modules.reward_range(0, 7).high == 1.0 / 10);
}

TEST_CASE("dynamic modules give each module the analysis's reward range", "[dynamic]") {
  auto r = require_analysis(read_source_file("examples/sid.rwd"));
  DynamicModules modules(r.model, *r.decomposition);
  REQUIRE(modules.group_count() == 3);
  const std::array<std::pair<double, double>, 3> ranges{{{0, 1}, {-10, 0}, {-20, 20}}};
  for (std::int32_t g = 0; g < 3; ++g) {
    const rewardc::RewardRange range = modules.reward_range(g, 0);
    CHECK(range.low == ranges[static_cast<std::size_t>(g)].first);
    CHECK(range.high == ranges[static_cast<std::size_t>(g)].second);
  }
}

TEST_CASE("dynamic modules sum to the reward, split and pinned pieces included", "[dynamic]") {
  const char* specs[] = {
      "examples/gridworld_latched.rwd",
      "examples/sid.rwd",
      "examples/fruit.rwd",
  };
  std::vector<std::string> texts;
  for (const char* path : specs) {
    texts.push_back(read_source_file(path));
  }
  texts.push_back(
      "task t;\naction stay, go;\nsensor a : bool;\nsensor b : 0 .. 3;\nsensor c : -2 .. 2;\n"
      "reward = (if a then b + 1 else b) + c * 3 + (if action == stay then c else 0) + 4;\n");
  for (const std::string& text : texts) {
    auto r = require_analysis(text);
    DynamicModules modules(r.model, *r.decomposition);
    Evaluator evaluator(r.model);
    SplitMix64 rng(1);
    for (int k = 0; k < 2000; ++k) {
      std::vector<std::int32_t> obs = random_observation(r.model, rng);
      auto action = static_cast<std::int32_t>(rng.below(modules.action_count()));
      double expected = evaluator.reward(obs, action);
      INFO(r.model.task << " sample " << k);
      CHECK(modules_total(modules, *r.decomposition, obs, action) == Approx(expected));
      for (std::int32_t g = 0; g < modules.group_count(); ++g) {
        for (std::int64_t i = 0; i < modules.family_size(g); ++i) {
          CHECK(modules.index(g, i, obs) < modules.states(g));
        }
      }
    }
  }
}

TEST_CASE("the runtime's agent runs on dynamic modules", "[dynamic]") {
  auto r = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
  rewardc::GridWorld world;
  rewardc::AgentConfig config;
  config.arbiter = rewardc::ArbiterKind::nearest_neighbor;
  config.seed = 3;
  config.stream = 1;
  rewardc::ModularAgent agent(DynamicModules(r.model, *r.decomposition), world.layout(), config);
  std::int32_t action = agent.begin_episode(world.reset(3));
  double total = 0;
  for (int step = 0; step < 5000; ++step) {
    rewardc::StepResult result = world.step(action);
    total += result.reward;
    if (result.terminated || result.truncated) {
      agent.observe(result.observation, result.terminated);
      action = agent.begin_episode(world.reset(100 + static_cast<std::uint64_t>(step)));
    } else {
      action = agent.observe(result.observation, false);
    }
  }
  CHECK(total > 0);  // it found goals
  CHECK(agent.steps() == 5000);

  // Built against an environment of another spec, it refuses and names the slot.
  rewardc::GridWorld small(rewardc::GridWorldConfig{5, 3, 100});
  CHECK_THROWS_WITH(
      rewardc::ModularAgent(DynamicModules(r.model, *r.decomposition), small.layout(), config),
      Catch::Contains("observation slot 0"));
}

namespace {

// Every module's reward from its table against the interpreter's, on random observations and
// every action, and on random transitions (a random observation before): the same double, bit
// for bit. Returns how many modules were tabulated.
std::size_t check_tables_match_interpreter(const Model& model, const Decomposition& d,
                                           std::uint64_t seed) {
  DynamicModules tabulated(model, d);
  DynamicModules interpreted(model, d, DynamicModules::Rewards::interpreted);
  SplitMix64 rng(seed);
  auto same = [](double got, double want) {
    return std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(want);
  };
  for (int sample = 0; sample < 200; ++sample) {
    const std::vector<std::int32_t> obs = random_observation(model, rng);
    const std::vector<std::int32_t> previous = random_observation(model, rng);
    for (std::int32_t a = 0; a < tabulated.action_count(); ++a) {
      for (std::int32_t g = 0; g < tabulated.group_count(); ++g) {
        for (std::int64_t i = 0; i < tabulated.family_size(g); ++i) {
          INFO("group " << g << " member " << i << " action " << a);
          REQUIRE(same(tabulated.reward(g, i, obs, a), interpreted.reward(g, i, obs, a)));
          REQUIRE(same(tabulated.transition_reward(g, i, previous, obs, a),
                       interpreted.transition_reward(g, i, previous, obs, a)));
        }
      }
    }
  }
  std::size_t count = 0;
  for (std::size_t k = 0; k < d.modules.size(); ++k) {
    CHECK_FALSE(interpreted.reward_tabulated(k));
    count += tabulated.reward_tabulated(k) ? 1 : 0;
  }
  return count;
}

}  // namespace

TEST_CASE("dynamic modules: reward tables give the interpreter's values on the examples",
          "[dynamic]") {
  // The goals of gridworld to fruit_relabel read prev (became), and key_door's keys: their
  // tables are over the transition. Every example's modules read few enough slots to be
  // tabulated.
  for (const char* name :
       {"gridworld_latched", "gridworld_all", "sid", "sid_coupled", "sid_passing", "taxi",
        "robot_battery", "gridworld", "weighted_grid", "gridworld_step_cost", "fruit",
        "fruit_step_cost", "fruit_relabel", "key_door"}) {
    INFO(name);
    auto r = require_analysis(read_source_file(std::string("examples/") + name + ".rwd"));
    const std::size_t tabulated = check_tables_match_interpreter(r.model, *r.decomposition, 1);
    CHECK(tabulated == r.decomposition->modules.size());
  }
  // The fruit modules' tables (the latched form): eaten[i] alone, two values each.
  auto fruit = require_analysis(
      "task fruit_latched;\nsensor x : 0 .. 9 depends on x;\nsensor y : 0 .. 9 depends on y;\n"
      "sensor present[i : 10] : bool depends on present[i];\n"
      "sensor eaten[i : 10] : bool latched depends on x, y, present[i];\n"
      "action up, down, left, right;\nreward = sum(i : 0 .. 9) eaten[i];\n");
  DynamicModules modules(fruit.model, *fruit.decomposition);
  CHECK(modules.reward_tabulated(4));
  std::vector<std::int32_t> obs(22, 0);
  CHECK(modules.reward(0, 4, obs, 0) == 0.0);
  obs[12 + 4] = 1;
  CHECK(modules.reward(0, 4, obs, 3) == 1.0);
  CHECK(modules.reward(0, 5, obs, 3) == 0.0);
}

TEST_CASE("dynamic modules: reward tables match the interpreter on generated specs", "[dynamic]") {
  std::size_t tabulated = 0;
  std::size_t modules = 0;
  for (std::uint64_t seed = 1; seed <= 40; ++seed) {
    INFO("seed " << seed);
    auto r = rewardc::testing::run_analysis(rewardc::testing::generate_spec(seed, "generated"));
    if (!r.decomposition) {
      continue;
    }
    tabulated += check_tables_match_interpreter(r.model, *r.decomposition, seed);
    modules += r.decomposition->modules.size();
  }
  CHECK(modules > 40);
  CHECK(tabulated > modules / 2);
}

TEST_CASE("dynamic modules: a reward over more values than a table holds is interpreted",
          "[dynamic]") {
  // 5,000 values of x: past max_tabulated_per_module; y's table has 8 x 3 actions.
  auto r = require_analysis(
      "task t;\nsensor x : 0 .. 4999;\nsensor y : 0 .. 7;\naction a, b, c;\n"
      "reward = x / 7 + (if y > 3 and action == b then y * 0.3 else 0);\n");
  REQUIRE(r.decomposition->modules.size() == 2);
  DynamicModules modules(r.model, *r.decomposition);
  CHECK(DynamicModules::max_tabulated_per_module < 5000);
  std::size_t x_module = r.decomposition->modules[0].reward_slots == std::vector<SlotId>{0} ? 0 : 1;
  CHECK_FALSE(modules.reward_tabulated(x_module));
  CHECK(modules.reward_tabulated(1 - x_module));
  CHECK(check_tables_match_interpreter(r.model, *r.decomposition, 3) == 1);
}

TEST_CASE(
    "dynamic modules: transition rewards, tabulated or interpreted, sum to the reward of "
    "the transition",
    "[dynamic]") {
  auto r = require_analysis(read_source_file("tests/codegen/specs/transition.rwd"));
  const Decomposition& d = *r.decomposition;
  const bool tabulate = GENERATE(true, false);
  INFO((tabulate ? "tabulated" : "interpreted"));
  DynamicModules modules(
      r.model, d,
      tabulate ? DynamicModules::Rewards::tabulated : DynamicModules::Rewards::interpreted);
  TermEvaluator terms(r.model, d.terms, d.pin_values);
  Evaluator evaluator(r.model);
  STATIC_REQUIRE(rewardc::HasTransitionRewards<DynamicModules>);
  CHECK(modules.reads_previous());
  std::size_t reading_previous = 0;
  for (std::size_t k = 0; k < d.modules.size(); ++k) {
    // Tables over the transition: every module of the transition spec reads prev.
    CHECK(modules.reward_tabulated(k) == tabulate);
    reading_previous += d.modules[k].previous_slots.empty() ? 0 : 1;
  }
  CHECK(reading_previous == d.modules.size());
  SplitMix64 rng(5);
  std::size_t mismatches = 0;
  std::size_t moved = 0;
  for (int n = 0; n < 5000; ++n) {
    const std::vector<std::int32_t> previous = random_observation(r.model, rng);
    const std::vector<std::int32_t> next = random_observation(r.model, rng);
    const auto action = static_cast<std::int32_t>(rng.below(4));
    double total = d.constant_offset;
    bool same = true;
    for (std::int32_t g = 0; g < modules.group_count(); ++g) {
      for (std::int64_t i = 0; i < modules.family_size(g); ++i) {
        const double v = modules.transition_reward(g, i, previous, next, action);
        const Module& m = d.modules[static_cast<std::size_t>(modules.module_index(g, i))];
        const double expected = terms.module_at(m, next, action, previous);
        same = same && std::bit_cast<std::uint64_t>(v) == std::bit_cast<std::uint64_t>(expected);
        total += v;
      }
    }
    const double reward = evaluator.reward(next, action, previous);
    moved += reward != evaluator.reward(next, action) ? 1 : 0;
    if (!same || total != Approx(reward)) {
      ++mismatches;
    }
  }
  CHECK(mismatches == 0);
  // The pairs are transitions the previous observation changes the reward of.
  CHECK(moved > 1000);
}

namespace {

// Every value of the slots `slots` (in order, the last fastest), each written into obs, calling
// f() at each.
template <class F>
void for_each_value(const Model& model, const std::vector<SlotId>& slots, std::size_t at,
                    std::vector<std::int32_t>& obs, F&& f) {
  if (at == slots.size()) {
    f();
    return;
  }
  const Domain& domain = model.slots[static_cast<std::size_t>(slots[at])].domain;
  for (std::int32_t v = domain.low; v <= domain.high; ++v) {
    obs[static_cast<std::size_t>(slots[at])] = v;
    for_each_value(model, slots, at + 1, obs, f);
  }
}

// Every module that reads prev has a table over the transition, and it holds the interpreter's
// value, bit for bit, for every transition it covers: every value of the module's reward
// slots on the observation reached, of its previous slots on the one before, and every
// action, the other slots drawn at random (a table ignores them). The module's reward on one
// observation reads it as its own predecessor, as the interpreter does. Returns how many
// modules read prev.
std::size_t check_transition_tables(const std::string& path) {
  INFO(path);
  auto r = require_analysis(read_source_file(path));
  const Model& model = r.model;
  const Decomposition& d = *r.decomposition;
  DynamicModules modules(model, d);
  TermEvaluator terms(model, d.terms, d.pin_values);
  SplitMix64 rng(11);
  std::size_t reading_previous = 0;
  std::size_t transitions = 0;
  for (std::int32_t g = 0; g < modules.group_count(); ++g) {
    for (std::int64_t i = 0; i < modules.family_size(g); ++i) {
      const auto k = static_cast<std::size_t>(modules.module_index(g, i));
      const Module& m = d.modules[k];
      if (m.previous_slots.empty()) {
        continue;
      }
      ++reading_previous;
      INFO("module " << k);
      REQUIRE(modules.reward_tabulated(k));
      std::vector<std::int32_t> next = random_observation(model, rng);
      std::vector<std::int32_t> previous = random_observation(model, rng);
      for_each_value(model, m.reward_slots, 0, next, [&] {
        for_each_value(model, m.previous_slots, 0, previous, [&] {
          for (std::int32_t a = 0; a < modules.action_count(); ++a) {
            const double got = modules.transition_reward(g, i, previous, next, a);
            const double want = terms.module_at(m, next, a, previous);
            REQUIRE(std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(want));
            ++transitions;
          }
        });
        for (std::int32_t a = 0; a < modules.action_count(); ++a) {
          const double got = modules.reward(g, i, next, a);
          const double want = terms.module_at(m, next, a);
          REQUIRE(std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(want));
        }
      });
    }
  }
  CHECK(transitions > 0);
  return reading_previous;
}

}  // namespace

TEST_CASE(
    "dynamic modules: a module that reads prev is tabulated over the transition, the "
    "interpreter's values bit for bit",
    "[dynamic]") {
  // fruit's ten modules pay became(eaten[i]); the transition spec's read prev everywhere.
  CHECK(check_transition_tables("examples/fruit.rwd") == 10);
  CHECK(check_transition_tables("tests/codegen/specs/transition.rwd") >= 3);
  // Its table counts the previous slots among its values: x - prev(x) over 100 values of x is
  // 10,000 transitions, past max_tabulated_per_module, and interpreted; over 60 it fits.
  for (const std::int32_t high : {99, 59}) {
    auto r = require_analysis("task t;\nsensor x : 0 .. " + std::to_string(high) +
                              " depends on x;\naction a, b;\nreward = x - prev(x);\n");
    REQUIRE(r.decomposition->modules.size() == 1);
    DynamicModules modules(r.model, *r.decomposition);
    const std::uint64_t transitions = std::uint64_t(high + 1) * std::uint64_t(high + 1);
    CHECK(modules.reward_tabulated(0) == (transitions <= DynamicModules::max_tabulated_per_module));
    CHECK(check_tables_match_interpreter(r.model, *r.decomposition, 4) ==
          (modules.reward_tabulated(0) ? 1 : 0));
  }
}

TEST_CASE("dynamic modules: an index is the mixed radix of the module's sensors, in two parts",
          "[dynamic]") {
  // Against the mixed radix computed here digit by digit (the first sensor most significant,
  // each less its domain's low), on every example: the group's shared part plus the member's own
  // is that index, and in the fruit world the shared part is the position, read once a group.
  for (const char* file : {"examples/fruit.rwd", "examples/gridworld_latched.rwd",
                           "examples/sid.rwd", "examples/taxi.rwd", "examples/key_door.rwd",
                           "examples/robot_battery.rwd", "examples/weighted_grid.rwd"}) {
    auto r = require_analysis(read_source_file(file));
    DynamicModules modules(r.model, *r.decomposition);
    SplitMix64 rng(21);
    for (int round = 0; round < 200; ++round) {
      const std::vector<std::int32_t> obs = random_observation(r.model, rng);
      for (std::int32_t g = 0; g < modules.group_count(); ++g) {
        const std::uint64_t shared = modules.shared_index(g, obs);
        for (std::int64_t i = 0; i < modules.family_size(g); ++i) {
          const Module& m =
              r.decomposition->modules[static_cast<std::size_t>(modules.module_index(g, i))];
          std::uint64_t expected = 0;
          for (const SensorUse& use : m.sensors) {
            const Domain& d = r.model.slots[static_cast<std::size_t>(use.slot)].domain;
            expected = expected * static_cast<std::uint64_t>(d.size()) +
                       static_cast<std::uint64_t>(obs[static_cast<std::size_t>(use.slot)] - d.low);
          }
          INFO(file << " group " << g << " member " << i);
          REQUIRE(modules.index(g, i, obs) == expected);
          REQUIRE(modules.member_index(g, i, obs, shared) == expected);
        }
      }
    }
  }
  auto fruit = require_analysis(read_source_file("examples/fruit.rwd"));
  DynamicModules modules(fruit.model, *fruit.decomposition);
  REQUIRE(modules.group_count() == 1);
  REQUIRE(modules.family_size(0) == 10);
  std::vector<std::int32_t> obs(fruit.model.slots.size(), 0);
  const std::uint64_t at_origin = modules.shared_index(0, obs);
  obs[2 + 4] = 1;   // present[4]: one member's own
  obs[12 + 4] = 1;  // eaten[4]
  CHECK(modules.shared_index(0, obs) == at_origin);
  obs[0] = 3;  // x
  CHECK(modules.shared_index(0, obs) != at_origin);
}
