// Generated headers, several in one translation unit: rewards bit for bit equal to the
// evaluator's and the dynamic module set's, named access, the layout, mangled names, and the
// generated agent learning exactly like the dynamic agent.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/decompose/residual_regions.hpp"
#include "analyzer/decompose/separability.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/report/approximation_view.hpp"
#include "codegen/header.hpp"
#include "codegen_constructs.hpp"
#include "codegen_families.hpp"
#include "codegen_fruit.hpp"
#include "codegen_fruit_relabel.hpp"
#include "codegen_grid.hpp"
#include "codegen_gridworld.hpp"
#include "codegen_gridworld_all.hpp"
#include "codegen_language.hpp"
#include "codegen_names.hpp"
#include "codegen_ranges.hpp"
#include "codegen_sid.hpp"
#include "codegen_sid_coupled.hpp"
#include "codegen_taxi.hpp"
#include "codegen_transition.hpp"
#include "rewardc/fruit.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/sid.hpp"
#include "rewardc/taxi.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/run_command.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;

namespace {

struct Generated {
  const char* spec;
  double (*reward)(const std::int32_t*, int);
  double (*module_reward)(int, const std::int32_t*, int);
  int module_count;
  int slot_count;
  int action_count;
  rewardc::ObservationLayout (*layout)();
  rewardc::RewardRange (*module_reward_range)(int);
};

const Generated generated[] = {
    {"examples/gridworld_latched.rwd", gen_grid::reward, gen_grid::module_reward,
     gen_grid::module_count, gen_grid::slot_count, gen_grid::action_count, gen_grid::layout,
     gen_grid::module_reward_range},
    {"examples/sid.rwd", gen_sid::reward, gen_sid::module_reward, gen_sid::module_count,
     gen_sid::slot_count, gen_sid::action_count, gen_sid::layout, gen_sid::module_reward_range},
    {"examples/fruit.rwd", gen_fruit::reward, gen_fruit::module_reward, gen_fruit::module_count,
     gen_fruit::slot_count, gen_fruit::action_count, gen_fruit::layout,
     gen_fruit::module_reward_range},
    {"examples/fruit_relabel.rwd", gen_fruit_relabel::reward, gen_fruit_relabel::module_reward,
     gen_fruit_relabel::module_count, gen_fruit_relabel::slot_count,
     gen_fruit_relabel::action_count, gen_fruit_relabel::layout,
     gen_fruit_relabel::module_reward_range},
    {"tests/codegen/specs/names.rwd", class_::reward, class_::module_reward, class_::module_count,
     class_::slot_count, class_::action_count, class_::layout, class_::module_reward_range},
    {"tests/codegen/specs/constructs.rwd", constructs::reward, constructs::module_reward,
     constructs::module_count, constructs::slot_count, constructs::action_count, constructs::layout,
     constructs::module_reward_range},
    {"tests/codegen/specs/ranges.rwd", ranges::reward, ranges::module_reward, ranges::module_count,
     ranges::slot_count, ranges::action_count, ranges::layout, ranges::module_reward_range},
    {"tests/codegen/specs/language.rwd", language::reward, language::module_reward,
     language::module_count, language::slot_count, language::action_count, language::layout,
     language::module_reward_range},
    {"tests/codegen/specs/grid.rwd", grid::reward, grid::module_reward, grid::module_count,
     grid::slot_count, grid::action_count, grid::layout, grid::module_reward_range},
    {"tests/codegen/specs/families.rwd", families::reward, families::module_reward,
     families::module_count, families::slot_count, families::action_count, families::layout,
     families::module_reward_range},
    // The one-observation forms of a spec that reads prev: without a predecessor.
    {"tests/codegen/specs/transition.rwd", transition::reward, transition::module_reward,
     transition::module_count, transition::slot_count, transition::action_count, transition::layout,
     transition::module_reward_range},
};

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// Calls `check(observation, action)` on every state and action when there are at most 2^16,
// else on 10^4 seeded random ones.
template <typename Check>
void for_states(const Model& model, Check check) {
  std::int64_t points = static_cast<std::int64_t>(model.actions.size());
  for (const Slot& slot : model.slots) {
    points = points > (1 << 16) ? points : points * slot.domain.size();
  }
  std::vector<std::int32_t> obs(model.slots.size());
  if (points <= (1 << 16)) {
    for (std::int64_t p = 0; p < points; ++p) {
      std::int64_t rest = p / static_cast<std::int64_t>(model.actions.size());
      for (std::size_t s = model.slots.size(); s-- > 0;) {
        obs[s] = model.slots[s].domain.low +
                 static_cast<std::int32_t>(rest % model.slots[s].domain.size());
        rest /= model.slots[s].domain.size();
      }
      check(obs, static_cast<std::int32_t>(p % static_cast<std::int64_t>(model.actions.size())));
    }
    return;
  }
  SplitMix64 rng(11);
  for (int k = 0; k < 10'000; ++k) {
    for (std::size_t s = 0; s < model.slots.size(); ++s) {
      obs[s] = model.slots[s].domain.low +
               static_cast<std::int32_t>(rng.below(model.slots[s].domain.size()));
    }
    check(obs,
          static_cast<std::int32_t>(rng.below(static_cast<std::int64_t>(model.actions.size()))));
  }
}

}  // namespace

TEST_CASE("docs/codegen.md quotes the example program that the build runs", "[codegen]") {
  // The program is built and run as the test "docs: codegen.md's example trains ...".
  const std::string program = read_source_file("docs/examples/train_gridworld.cpp");
  const std::string doc = read_source_file("docs/codegen.md");
  const std::string body = program.substr(program.find("#include <cstdint>"));
  CHECK_THAT(doc, Catch::Contains("```cpp\n" + body + "```\n"));
}

TEST_CASE("the header counts sensors as check does and slots as observations hold them",
          "[codegen]") {
  // sensor_count was the slot count: 12 for the grid world, whose check says 3 sensors.
  STATIC_REQUIRE(gen_grid::sensor_count == 3);
  STATIC_REQUIRE(gen_grid::slot_count == 12);
  STATIC_REQUIRE(gen_sid::sensor_count == 4);
  auto r = require_analysis(read_source_file("examples/sid.rwd"));
  CHECK(gen_sid::sensor_count == static_cast<int>(r.model.sensors.size()));
  CHECK(gen_sid::slot_count == static_cast<int>(r.model.slots.size()));
}

TEST_CASE("the header's training record is what the dynamic agent records", "[codegen]") {
  auto r = require_analysis(read_source_file("examples/sid.rwd"));
  CHECK(gen_sid::reward_fingerprint == reward_fingerprint(r.model));
  rewardc::AgentConfig config = gen_sid::default_config();
  config.learner.gamma = 0.8;
  const rewardc::TrainingRecord record = gen_sid::training_record(config);
  CHECK(record.approximate == std::optional<bool>(false));
  CHECK(record.reward_fingerprint == std::optional<std::uint64_t>(gen_sid::reward_fingerprint));
  CHECK(record.learner.gamma == 0.8);
  CHECK(record.arbiter == config.arbiter);
}

TEST_CASE("generated rewards equal the evaluator's bit for bit", "[codegen]") {
  for (const Generated& g : generated) {
    DYNAMIC_SECTION(g.spec) {
      auto r = require_analysis(read_source_file(g.spec));
      const Decomposition& d = *r.decomposition;
      REQUIRE(g.module_count == static_cast<int>(d.modules.size()));
      REQUIRE(g.slot_count == static_cast<int>(r.model.slots.size()));
      REQUIRE(g.action_count == static_cast<int>(r.model.actions.size()));
      CHECK_FALSE(rewardc::layout_mismatch(g.layout(), observation_layout(r.model)));
      Evaluator evaluator(r.model);
      DynamicModules modules(r.model, d);
      std::size_t mismatches = 0;
      for_states(r.model, [&](const std::vector<std::int32_t>& obs, std::int32_t action) {
        double expected = evaluator.reward(obs, action);
        double total = d.constant_offset;
        bool same = same_bits(g.reward(obs.data(), action), expected);
        int k = 0;
        for (std::int32_t group = 0; group < modules.group_count(); ++group) {
          for (std::int64_t i = 0; i < modules.family_size(group); ++i, ++k) {
            double m = modules.reward(group, i, obs, action);
            same = same && same_bits(g.module_reward(k, obs.data(), action), m);
            total += m;
          }
        }
        if (!same || total != Approx(expected)) {
          ++mismatches;
        }
      });
      CHECK(mismatches == 0);
      CHECK_THROWS_AS(g.module_reward(g.module_count, std::vector<std::int32_t>(64).data(), 0),
                      std::out_of_range);
    }
  }
}

TEST_CASE("generated transition rewards equal the evaluator's bit for bit", "[codegen]") {
  auto r = require_analysis(read_source_file("tests/codegen/specs/transition.rwd"));
  const Decomposition& d = *r.decomposition;
  REQUIRE(transition::module_count == static_cast<int>(d.modules.size()));
  // Every module reads prev here, so each struct takes the previous observation, the agent's
  // module set offers transition rewards, and the goals, became(visited[i]) / N, are
  // achievements paid once.
  STATIC_REQUIRE(transition::Module0::reads_previous);
  STATIC_REQUIRE(transition::Module1::reads_previous);
  STATIC_REQUIRE(rewardc::HasTransitionRewards<transition::Modules>);
  STATIC_REQUIRE(rewardc::HasPayOnceAchievements<transition::Modules>);
  REQUIRE(std::any_of(d.modules.begin(), d.modules.end(),
                      [](const Module& m) { return m.achievement && m.achievement_pays_once; }));
  STATIC_REQUIRE(!rewardc::HasTransitionRewards<gen_grid::Modules>);
  Evaluator evaluator(r.model);
  DynamicModules modules(r.model, d);
  SplitMix64 rng(23);
  std::vector<std::int32_t> previous(r.model.slots.size());
  std::vector<std::int32_t> next(r.model.slots.size());
  std::size_t mismatches = 0;
  std::size_t differs = 0;
  for (int n = 0; n < 20'000; ++n) {
    for (std::size_t s = 0; s < r.model.slots.size(); ++s) {
      const Domain& domain = r.model.slots[s].domain;
      previous[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
      // Half the pairs differ in one slot only, as most steps do.
      next[s] = previous[s];
    }
    const std::size_t moved =
        static_cast<std::size_t>(rng.below(static_cast<std::int64_t>(next.size())));
    next[moved] = r.model.slots[moved].domain.low +
                  static_cast<std::int32_t>(rng.below(r.model.slots[moved].domain.size()));
    if (n % 2 == 1) {
      for (std::size_t s = 0; s < r.model.slots.size(); ++s) {
        const Domain& domain = r.model.slots[s].domain;
        next[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
      }
    }
    const auto action = static_cast<std::int32_t>(rng.below(transition::action_count));
    const double expected = evaluator.reward(next, action, previous);
    differs += expected != evaluator.reward(next, action) ? 1 : 0;
    bool same = same_bits(transition::reward(next.data(), action, previous.data()), expected);
    int k = 0;
    for (std::int32_t g = 0; g < modules.group_count(); ++g) {
      for (std::int64_t i = 0; i < modules.family_size(g); ++i, ++k) {
        const double m = modules.transition_reward(g, i, previous, next, action);
        same = same &&
               same_bits(transition::module_reward(k, next.data(), action, previous.data()), m) &&
               same_bits(transition::Modules::transition_reward(g, i, previous, next, action), m);
      }
    }
    mismatches += same ? 0 : 1;
  }
  CHECK(mismatches == 0);
  // The previous observation mattered: these pairs are no diagonal.
  CHECK(differs > 5000);
  CHECK_THROWS_AS(
      transition::module_reward(transition::module_count, next.data(), 0, previous.data()),
      std::out_of_range);
}

TEST_CASE("generated reward ranges are the analysis's, member by member", "[codegen]") {
  for (const Generated& g : generated) {
    DYNAMIC_SECTION(g.spec) {
      auto r = require_analysis(read_source_file(g.spec));
      const Decomposition& d = *r.decomposition;
      REQUIRE(g.module_count == static_cast<int>(d.modules.size()));
      for (int k = 0; k < g.module_count; ++k) {
        INFO("module " << d.modules[static_cast<std::size_t>(k)].name);
        const rewardc::RewardRange range = g.module_reward_range(k);
        CHECK(same_bits(range.low, d.modules[static_cast<std::size_t>(k)].reward_low));
        CHECK(same_bits(range.high, d.modules[static_cast<std::size_t>(k)].reward_high));
      }
      CHECK_THROWS_AS(g.module_reward_range(g.module_count), std::out_of_range);
      CHECK_THROWS_AS(g.module_reward_range(-1), std::out_of_range);
    }
  }
  // ranges.rwd's families: g's ranges are 0 .. i + 1 (an expression), h's -(i + 1)^2 / 4 .. 0
  // (a table), k's one shared range; all three are constant expressions.
  STATIC_REQUIRE(ranges::Modules::group_count() == 3);
  STATIC_REQUIRE(ranges::Module0::reward_range(0).high == 1.0);
  STATIC_REQUIRE(ranges::Module0::reward_range(5).high == 6.0);
  STATIC_REQUIRE(ranges::Module1::reward_range(2).low == -2.25);
  STATIC_REQUIRE(ranges::Module1::reward_ranges.size() == 6);
  STATIC_REQUIRE(ranges::Module2::reward_range(4).high == 0.5);
  STATIC_REQUIRE(gen_sid::Modules::reward_range(2, 0).low == -20.0);
}

TEST_CASE("members that differ in factors of the binder are one type of the spec's size",
          "[codegen]") {
  // families.rwd: (i + 1) * a[i], b[i] / (i + 1), (i - 1.5) * c[i] / 4 and 0.1 * d[i], one
  // family each; d's members each see all of d (16 states), one element as their reward.
  STATIC_REQUIRE(families::Modules::group_count() == 4);
  STATIC_REQUIRE(families::Module0::family_size == 4);
  STATIC_REQUIRE(families::Module3::family_size == 4);
  STATIC_REQUIRE(families::Module3::states == 16);
  CHECK(families::Module1::reward_range(3).high == 0.25);
  CHECK(families::Module2::reward_range(0).low == -0.75);
  CHECK(families::Module2::reward_range(3).high == 0.75);
  // The header grows with N only in its constants' digits: no member is written out.
  auto header = [](const std::string& reward, int n) {
    auto r = require_analysis(
        fmt::format("task weighted;\nconst N = {};\nsensor x : 0 .. 9;\n"
                    "sensor visited[N] : bool latched depends on x;\naction left, right;\n"
                    "reward = {};\n",
                    n, reward));
    return rewardc::codegen::generate_header(r.model, *r.decomposition, {}).size();
  };
  for (const std::string reward :
       {"sum(i : 0 .. N-1) (i + 1) * visited[i]", "sum(i : 0 .. N-1) visited[i] / (i + 1)",
        "sum(i : 0 .. N-1) -(i + 1) * visited[i] / N"}) {
    INFO(reward);
    std::size_t small = header(reward, 10);
    std::size_t large = header(reward, 10000);
    CHECK(large >= small);
    CHECK(large - small < 64);
    CHECK(large <= header("sum(i : 0 .. N-1) visited[i]", 10000) * 3 / 2);
  }
}

TEST_CASE("a family over two binders is one type, indexed as the dynamic module set does",
          "[codegen]") {
  // grid.rwd: seen[r][c] over the whole 4 x 4 grid, heat[r][c] over its inner 2 x 2 box.
  STATIC_REQUIRE(grid::Modules::group_count() == 2);
  STATIC_REQUIRE(grid::Module0::family_size == 16);
  STATIC_REQUIRE(grid::Module1::family_size == 4);
  STATIC_REQUIRE(grid::Module0::achievement_slot(7) == 1 + 7);  // seen[1][3]
  auto r = require_analysis(read_source_file("tests/codegen/specs/grid.rwd"));
  DynamicModules modules(r.model, *r.decomposition);
  SplitMix64 rng(3);
  std::vector<std::int32_t> obs(r.model.slots.size());
  for (int k = 0; k < 100; ++k) {
    for (std::size_t s = 0; s < obs.size(); ++s) {
      obs[s] = r.model.slots[s].domain.low +
               static_cast<std::int32_t>(rng.below(r.model.slots[s].domain.size()));
    }
    for (std::int64_t m = 0; m < 16; ++m) {
      CHECK(grid::Module0::index(obs, m) == modules.index(0, m, obs));
    }
    for (std::int64_t m = 0; m < 4; ++m) {
      CHECK(grid::Module1::index(obs, m) == modules.index(1, m, obs));
    }
  }
  CHECK(grid::Module1::reward_range(1).high == 1.5);  // r = 1, c = 2: 3 * 2 / 4
  CHECK(grid::Module1::reward_range(3).high == 2.0);  // r = 2, c = 2
}

TEST_CASE("generated headers name sensors, actions and members, mangled where needed",
          "[codegen]") {
  std::vector<std::int32_t> slots(class_::slot_count, 0);
  slots[0] = 1;  // default
  slots[1] = 2;  // __hidden
  slots[2] = 3;  // layout
  slots[3] = 1;  // _Tmp = new
  class_::Observation o(slots.data());
  CHECK(o.default_());
  CHECK(o.rwd_9_9hidden() == 2);
  CHECK(o.layout_() == 3);
  CHECK(o.rwd_9Tmp() == class_::enums::rwd_9Tmp::new_);
  CHECK(static_cast<int>(class_::Action::switch_) == 1);
  CHECK(class_::action_names[0] == "case");
  // data * 2 + __hidden + [_Tmp == new] + [action == case] = 4 * 2 + 2 + 1 + 1
  CHECK(class_::reward(slots.data(), static_cast<int>(class_::Action::case_)) == 12);
  CHECK(class_::detail::let_data_(slots.data(), 0) == 4);

  std::vector<std::int32_t> sid(gen_sid::slot_count, 0);
  sid[3] = 1;   // road[0][0]
  sid[18] = 3;  // light = red
  gen_sid::Observation s(sid.data());
  CHECK(s.road(0, 0));
  CHECK_FALSE(s.road(-1, 0));
  CHECK(s.light() == gen_sid::enums::light::red);
  CHECK(s.obst(1, 2) == gen_sid::enums::obst::none);
  CHECK(gen_sid::reward(sid.data(), 0) == 1 - 20);
}

TEST_CASE("a family is one type; the default configuration follows the analysis", "[codegen]") {
  STATIC_REQUIRE(gen_grid::Module0::family_size == 10);
  STATIC_REQUIRE(gen_grid::Module0::states == 800);
  STATIC_REQUIRE(gen_grid::Module0::achievement);
  STATIC_REQUIRE(gen_grid::Module0::achievement_slot(7) == 9);
  STATIC_REQUIRE(gen_grid::Modules::group_count() == 1);
  STATIC_REQUIRE(gen_sid::Modules::group_count() == 3);
  CHECK(gen_grid::default_config().arbiter == rewardc::ArbiterKind::nearest_neighbor);
  CHECK(gen_sid::default_config().arbiter == rewardc::ArbiterKind::greatest_mass);
  CHECK(gen_fruit::default_config().learner.kind == rewardc::LearnerKind::sarsa);
  auto r = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
  std::vector<std::int32_t> obs(12, 0);
  obs[0] = 7;
  obs[1] = 11;
  obs[5] = 1;
  DynamicModules modules(r.model, *r.decomposition);
  for (std::int64_t m = 0; m < 10; ++m) {
    CHECK(gen_grid::Module0::index(obs, m) == modules.index(0, m, obs));
  }
}

namespace {

using Dynamic = rewardc::ModularAgent<DynamicModules>;

// Trains a generated and a dynamic agent side by side on two copies of one environment and
// returns the number of steps where they chose differently (0) after checking their tables.
template <typename GeneratedAgent, typename Env>
void run_side_by_side(GeneratedAgent& gen, Dynamic& dyn, Env& env_gen, Env& env_dyn, int steps) {
  std::int32_t a_gen = gen.begin_episode(env_gen.reset(5));
  std::int32_t a_dyn = dyn.begin_episode(env_dyn.reset(5));
  int differences = 0;
  std::uint64_t episode = 5;
  for (int step = 0; step < steps && differences == 0; ++step) {
    differences += a_gen != a_dyn ? 1 : 0;
    rewardc::StepResult rg = env_gen.step(a_gen);
    rewardc::StepResult rd = env_dyn.step(a_dyn);
    if (rg.terminated || rg.truncated) {
      gen.observe(rg.observation, rg.terminated);
      dyn.observe(rd.observation, rd.terminated);
      ++episode;
      a_gen = gen.begin_episode(env_gen.reset(episode));
      a_dyn = dyn.begin_episode(env_dyn.reset(episode));
    } else {
      a_gen = gen.observe(rg.observation, false);
      a_dyn = dyn.observe(rd.observation, false);
    }
  }
  CHECK(differences == 0);
  REQUIRE(gen.tables().size() == dyn.tables().size());
  for (std::size_t t = 0; t < gen.tables().size(); ++t) {
    const auto& qg = gen.tables()[t].values();
    const auto& qd = dyn.tables()[t].values();
    REQUIRE(qg.size() == qd.size());
    CHECK(std::memcmp(qg.data(), qd.data(), sizeof(float) * static_cast<std::size_t>(qg.size())) ==
          0);
    CHECK(std::ranges::equal(gen.tables()[t].visit_counts(), dyn.tables()[t].visit_counts()));
  }
  CHECK(gen.rng().state() == dyn.rng().state());
}

}  // namespace

TEST_CASE("the generated agent learns bit for bit like the dynamic agent", "[codegen]") {
  auto grid = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
  for (auto arbiter : {rewardc::ArbiterKind::nearest_neighbor, rewardc::ArbiterKind::greatest_mass,
                       rewardc::ArbiterKind::min_worst_loss}) {
    for (auto learner : {rewardc::LearnerKind::q_learning, rewardc::LearnerKind::sarsa,
                         rewardc::LearnerKind::global_greedy, rewardc::LearnerKind::mean}) {
      DYNAMIC_SECTION("grid world, arbiter " << static_cast<int>(arbiter) << ", learner "
                                             << static_cast<int>(learner)) {
        rewardc::AgentConfig config = gen_grid::default_config();
        config.arbiter = arbiter;
        config.learner.kind = learner;
        config.learner.step_size = learner == rewardc::LearnerKind::sarsa
                                       ? rewardc::StepSizeKind::inverse_visits
                                       : rewardc::StepSizeKind::constant;
        config.seed = 17;
        config.stream = 1;
        rewardc::GridWorld env_gen;
        rewardc::GridWorld env_dyn;
        auto gen = gen_grid::make_agent(env_gen.layout(), config);
        Dynamic dyn(DynamicModules(grid.model, *grid.decomposition), env_dyn.layout(), config);
        run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
      }
    }
  }
  SECTION("SID, greatest mass") {
    auto sid = require_analysis(read_source_file("examples/sid.rwd"));
    rewardc::AgentConfig config = gen_sid::default_config();
    config.seed = 3;
    config.stream = 2;
    rewardc::SidWorld env_gen;
    rewardc::SidWorld env_dyn;
    auto gen = gen_sid::make_agent(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(sid.model, *sid.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
  }
  SECTION("the grid world, with merging and the statistics compiled out") {
    rewardc::AgentConfig config = gen_grid::default_config();
    config.seed = 41;
    rewardc::GridWorld env_gen;
    rewardc::GridWorld env_dyn;
    auto gen = gen_grid::make_agent<rewardc::learning_only>(env_gen.layout(), config);
    static_assert(!std::is_same_v<decltype(gen), gen_grid::Agent>);
    Dynamic dyn(DynamicModules(grid.model, *grid.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
  }
}

TEST_CASE("a generated agent with transition rewards learns bit for bit like the dynamic agent",
          "[codegen]") {
  auto spec = require_analysis(read_source_file("tests/codegen/specs/transition.rwd"));
  rewardc::GridWorldConfig world;
  world.size = 5;
  world.goals = 4;
  world.step_cap = 200;
  for (auto arbiter :
       {rewardc::ArbiterKind::nearest_neighbor, rewardc::ArbiterKind::greatest_mass}) {
    for (auto learner : {rewardc::LearnerKind::q_learning, rewardc::LearnerKind::sarsa,
                         rewardc::LearnerKind::global_greedy, rewardc::LearnerKind::mean}) {
      DYNAMIC_SECTION("arbiter " << static_cast<int>(arbiter) << ", learner "
                                 << static_cast<int>(learner)) {
        rewardc::AgentConfig config = transition::default_config();
        config.arbiter = arbiter;
        config.learner.kind = learner;
        config.seed = 29;
        config.stream = 2;
        rewardc::GridWorld env_gen(world);
        rewardc::GridWorld env_dyn(world);
        auto gen = transition::make_agent(env_gen.layout(), config);
        Dynamic dyn(DynamicModules(spec.model, *spec.decomposition), env_dyn.layout(), config);
        run_side_by_side(gen, dyn, env_gen, env_dyn, 50'000);
        // Read on the state reached alone, became(visited[i]) would be 0 on every step and
        // x - prev(x) too: the goals' and the x module's values would never rise above 0.
        for (std::size_t t : {std::size_t{0}, std::size_t{1}}) {
          CHECK(std::ranges::any_of(gen.tables()[t].values(), [](float q) { return q > 0.0f; }));
        }
      }
    }
  }
  SECTION("with merging and the statistics compiled out") {
    rewardc::AgentConfig config = transition::default_config();
    config.seed = 30;
    rewardc::GridWorld env_gen(world);
    rewardc::GridWorld env_dyn(world);
    auto gen = transition::make_agent<rewardc::learning_only>(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(spec.model, *spec.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 50'000);
  }
}

TEST_CASE("a generated agent that pays the step cost to one module learns like the dynamic agent",
          "[codegen]") {
  // The taxi's -1 a step is paid to the module that sees the episode's end (pass == dest) alone:
  // the header names its group, and both agents pay it there and nowhere else.
  auto taxi = require_analysis(read_source_file("examples/taxi.rwd"));
  REQUIRE(taxi.decomposition->constant_payer >= 0);
  STATIC_REQUIRE(rewardc::HasConstantPayer<gen_taxi::Modules>);
  DynamicModules modules(taxi.model, *taxi.decomposition);
  CHECK(gen_taxi::Modules::constant_payer() == modules.constant_payer());
  CHECK(taxi.decomposition->modules[std::size_t(taxi.decomposition->constant_payer)].name ==
        "pass, dest");
  for (auto arbiter :
       {rewardc::ArbiterKind::nearest_neighbor, rewardc::ArbiterKind::greatest_mass}) {
    DYNAMIC_SECTION("arbiter " << static_cast<int>(arbiter)) {
      rewardc::AgentConfig config = gen_taxi::default_config();
      config.arbiter = arbiter;
      config.seed = 17;
      rewardc::TaxiWorld env_gen;
      rewardc::TaxiWorld env_dyn;
      auto gen = gen_taxi::make_agent(env_gen.layout(), config);
      Dynamic dyn(modules, env_dyn.layout(), config);
      run_side_by_side(gen, dyn, env_gen, env_dyn, 50'000);
      // Counted from k / (1 - gamma), the payer's values rise above 0 where it delivers; the
      // penalty module, paid no cost, never does (its rewards are 0 or -10).
      const auto payer = std::size_t(gen_taxi::Modules::constant_payer());
      CHECK(std::ranges::any_of(gen.tables()[payer].values(), [](float q) { return q > 0.0f; }));
      CHECK(
          std::ranges::none_of(gen.tables()[1 - payer].values(), [](float q) { return q > 0.0f; }));
    }
  }
}

TEST_CASE("a pay-once achievement's struct says pays_once", "[codegen]") {
  // The analysis marks became(visited[i]) / N as achievements paid once; with the marks taken
  // off by hand, no struct says pays_once.
  auto spec = require_analysis(read_source_file("tests/codegen/specs/transition.rwd"));
  rewardc::codegen::HeaderOptions options;
  const std::string header =
      rewardc::codegen::generate_header(spec.model, *spec.decomposition, options);
  CHECK_THAT(header, Catch::Contains("  static constexpr bool pays_once = true;\n"));
  CHECK_THAT(header, Catch::Contains("Paid c on the transition that achieves it"));
  CHECK_THAT(header, Catch::Contains("  static constexpr bool reads_previous = true;\n"));
  CHECK_THAT(header, Catch::Contains("// Reads x on the observation before the transition too"));
  Decomposition d = *spec.decomposition;
  for (Module& m : d.modules) {
    m.achievement_pays_once = false;
  }
  const std::string latched = rewardc::codegen::generate_header(spec.model, d, options);
  CHECK_THAT(latched, !Catch::Contains("pays_once"));
}

TEST_CASE("an agent type without merging or statistics refuses what needs them", "[codegen]") {
  rewardc::GridWorld env;
  rewardc::AgentConfig measured = gen_grid::default_config();
  measured.arbitration.enabled = true;
  CHECK_THROWS_WITH(gen_grid::make_agent<rewardc::learning_only>(env.layout(), measured),
                    Catch::Contains("arbitration statistics") && Catch::Contains("compiled out"));
  rewardc::AgentConfig merging = measured;
  merging.merge.enabled = true;
  CHECK_THROWS_WITH(gen_grid::make_agent<rewardc::learning_only>(env.layout(), merging),
                    Catch::Contains("merging") && Catch::Contains("compiled out"));
  // Statistics without merging is a type of its own.
  constexpr rewardc::AgentFeatures stats_only{.arbitration = true, .merging = false};
  CHECK_THROWS_WITH(gen_grid::make_agent<stats_only>(env.layout(), merging),
                    Catch::Contains("merging"));
  auto lean = gen_grid::make_agent<stats_only>(env.layout(), measured);
  CHECK(lean.merged_modules().empty());
  CHECK_THROWS_AS(lean.merged_voting(0), std::out_of_range);
  CHECK_THROWS_WITH(lean.preactivate(0, 1, {}), Catch::Contains("compiled without"));
  // A checkpoint's merged section does not fit it.
  rewardc::SparseQTable table(gen_grid::Task::action_count);
  CHECK_FALSE(lean.merged_fit_error({}, table));
  const std::vector<rewardc::MergedModule> one{rewardc::MergedModule{}};
  const std::optional<std::string> why = lean.merged_fit_error(one, table);
  REQUIRE(why);
  CHECK_THAT(*why, Catch::Contains("1 merged modules") && Catch::Contains("without merging"));
}

TEST_CASE("a generated agent measures its arbitration exactly as the dynamic agent does",
          "[codegen]") {
  // The statistics scale by each module's reward range, which the header now carries; the
  // same seed must give the same counts, sums included, bit for bit.
  for (auto arbiter : {rewardc::ArbiterKind::nearest_neighbor, rewardc::ArbiterKind::greatest_mass,
                       rewardc::ArbiterKind::min_worst_loss}) {
    rewardc::AgentConfig config;
    config.arbiter = arbiter;
    config.seed = 23;
    config.stream = 1;
    config.arbitration.enabled = true;
    config.arbitration.warmup = 2000;
    DYNAMIC_SECTION("SID (penalties), arbiter " << static_cast<int>(arbiter)) {
      auto sid = require_analysis(read_source_file("examples/sid.rwd"));
      rewardc::SidWorld env_gen;
      rewardc::SidWorld env_dyn;
      auto gen = gen_sid::make_agent(env_gen.layout(), config);
      Dynamic dyn(DynamicModules(sid.model, *sid.decomposition), env_dyn.layout(), config);
      run_side_by_side(gen, dyn, env_gen, env_dyn, 30'000);
      CHECK(gen.arbitration_stats() == dyn.arbitration_stats());
      CHECK(gen.reward_scale() == dyn.reward_scale());
      CHECK(gen.penalties_possible());
      // Something was measured, and SID's obstacles and lights penalize.
      CHECK(gen.arbitration_stats().greedy_steps > 10'000);
      CHECK(gen.arbitration_stats().penalties > 0);
      CHECK(gen.arbitration_stats().relative_loss > 0);
    }
    DYNAMIC_SECTION("grid world (no penalty possible), arbiter " << static_cast<int>(arbiter)) {
      auto grid = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
      rewardc::GridWorld env_gen;
      rewardc::GridWorld env_dyn;
      // Figure 1's step size, so that the values grow past the relevance threshold.
      rewardc::AgentConfig grid_config = config;
      grid_config.learner.alpha = 0.5;
      auto gen = gen_grid::make_agent(env_gen.layout(), grid_config);
      Dynamic dyn(DynamicModules(grid.model, *grid.decomposition), env_dyn.layout(), grid_config);
      run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
      CHECK(gen.arbitration_stats() == dyn.arbitration_stats());
      CHECK(gen.reward_scale() == dyn.reward_scale());
      CHECK_FALSE(gen.penalties_possible());
      CHECK(gen.arbitration_stats().greedy_steps > 10'000);
      CHECK(gen.arbitration_stats().relative_loss > 0);
    }
  }
}

namespace {

// The merged modules and their rows, bit for bit.
template <class GeneratedAgent>
void check_same_merges(const GeneratedAgent& gen, const Dynamic& dyn) {
  const auto& mg = gen.merged_modules();
  const auto& md = dyn.merged_modules();
  REQUIRE(mg.size() == md.size());
  CHECK(std::equal(mg.begin(), mg.end(), md.begin()));
  const rewardc::SparseQTable& tg = gen.merged_table();
  const rewardc::SparseQTable& td = dyn.merged_table();
  REQUIRE(tg.rows() == td.rows());
  CHECK(std::equal(tg.keys().begin(), tg.keys().end(), td.keys().begin()));
  CHECK(std::memcmp(tg.values().data(), td.values().data(), tg.values().size_bytes()) == 0);
  CHECK(std::memcmp(tg.visit_counts().data(), td.visit_counts().data(),
                    tg.visit_counts().size_bytes()) == 0);
  CHECK(gen.merge_stats() == dyn.merge_stats());
}

}  // namespace

TEST_CASE("a generated agent merges exactly as the dynamic agent does", "[codegen]") {
  rewardc::AgentConfig config;
  config.seed = 29;
  config.stream = 1;
  config.arbitration.enabled = true;
  config.arbitration.warmup = 2000;
  config.merge.enabled = true;
  SECTION("SID, nearest neighbor: merges by reward surprise") {
    config.arbiter = rewardc::ArbiterKind::nearest_neighbor;
    auto sid = require_analysis(read_source_file("examples/sid.rwd"));
    rewardc::SidWorld env_gen;
    rewardc::SidWorld env_dyn;
    auto gen = gen_sid::make_agent(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(sid.model, *sid.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 30'000);
    check_same_merges(gen, dyn);
    REQUIRE(!dyn.merged_modules().empty());
    CHECK(dyn.merged_modules()[0].surprise_marks > 0);
    CHECK(dyn.merged_modules()[0].growth_marks > 0);
  }
  SECTION("grid world, greatest mass: merges by loss") {
    config.arbiter = rewardc::ArbiterKind::greatest_mass;
    config.learner.alpha = 0.5;
    auto grid = require_analysis(read_source_file("examples/gridworld_latched.rwd"));
    rewardc::GridWorld env_gen;
    rewardc::GridWorld env_dyn;
    auto gen = gen_grid::make_agent(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(grid.model, *grid.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
    check_same_merges(gen, dyn);
    REQUIRE(dyn.merged_modules().size() > 1);
    CHECK(dyn.merged_modules()[0].loss_marks > 0);
  }
}

TEST_CASE("a header exports the residual pairs and pre-activates with them", "[codegen]") {
  // Module of a sees a, b; module of c sees b, c. A hand-made approximate split over them, its
  // residual where (a, c) is (0, 1) or (1, 0).
  auto r = require_analysis(R"(task tiny;
sensor a : 0 .. 1 depends on a, b;
sensor b : 1 .. 3 depends on b;
sensor c : bool depends on c, b;
action go, stay;
reward = a + 2 * c;
)");
  const std::string plain = rewardc::codegen::generate_header(r.model, *r.decomposition, {});
  // Without residual pairs, nothing of them: headers are as before.
  CHECK(plain.find("residual") == std::string::npos);
  rewardc::analyzer::Decomposition d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  rewardc::analyzer::ApproximateSplit split;
  split.applied = true;
  split.parts.resize(2);
  split.parts[0].module = 1;
  split.parts[1].module = 0;
  rewardc::analyzer::ResidualPair pair;
  pair.parts = {0, 1};
  pair.slots = {0, 2};
  pair.region = {1, 2};
  pair.max_abs = 0.5;
  split.pairs.push_back(pair);
  d.approximation.enabled = true;
  d.approximation.splits.push_back(split);
  const std::string header = rewardc::codegen::generate_header(r.model, d, {});
  const auto& m0 = d.modules[0].sensors;
  const auto& m1 = d.modules[1].sensors;
  auto slots = [](const auto& sensors) {
    std::string text;
    for (const auto& use : sensors) {
      text += (text.empty() ? "" : ", ") + std::to_string(use.slot);
    }
    return text;
  };
  CHECK_THAT(header, Catch::Contains("#include <rewardc/residual_region.hpp>\n"));
  CHECK_THAT(header, Catch::Contains("// Split 0, pair 0: modules 0 and 1.\n"));
  CHECK_THAT(header, Catch::Contains(fmt::format(
                         "inline constexpr std::array<std::int32_t, {}> first_sensors_0{{{}}};\n",
                         m0.size(), slots(m0))));
  CHECK_THAT(header, Catch::Contains(fmt::format(
                         "inline constexpr std::array<std::int32_t, {}> second_sensors_0{{{}}};\n",
                         m1.size(), slots(m1))));
  CHECK_THAT(header,
             Catch::Contains("inline constexpr std::array<std::int32_t, 2> slots_0{0, 2};\n"));
  CHECK_THAT(header, Catch::Contains(
                         "inline constexpr std::array<std::uint64_t, 2> region_0{1ULL, 2ULL};\n"));
  CHECK_THAT(header, Catch::Contains("inline constexpr std::array<rewardc::ResidualRegion, 1> "
                                     "residual_regions{{\n"));
  CHECK_THAT(header, Catch::Contains("inline std::vector<rewardc::PreactivationOutcome> "
                                     "preactivate(Agent& agent) {\n"));
}

TEST_CASE("an approximate agent: generated modules and learning equal the dynamic agent's",
          "[codegen][approximate]") {
  auto approximate = [](const char* path) {
    auto front = rewardc::testing::run_front_end(read_source_file(path), path, {});
    REQUIRE(front.model);
    rewardc::grammar::Diagnostics diagnostics;
    std::optional<Approximated> a = decompose_approximately(*front.model, {}, diagnostics);
    REQUIRE(a);
    return std::move(*a);
  };
  auto check_modules = [](const Approximated& a, auto module_reward, auto reward, int count,
                          double constants) {
    REQUIRE(count == static_cast<int>(a.decomposition.modules.size()));
    Evaluator evaluator(a.model);
    DynamicModules modules(a.model, a.decomposition);
    std::size_t mismatches = 0;
    double worst = 0;
    for_states(a.model, [&](const std::vector<std::int32_t>& obs, std::int32_t action) {
      // The header's reward() is the spec's; its modules are the fitted ones.
      bool same = same_bits(reward(obs.data(), action), evaluator.reward(obs, action));
      int k = 0;
      double sum = constants;
      for (std::int32_t group = 0; group < modules.group_count(); ++group) {
        for (std::int64_t i = 0; i < modules.family_size(group); ++i, ++k) {
          same = same && same_bits(module_reward(k, obs.data(), action),
                                   modules.reward(group, i, obs, action));
          sum += module_reward(k, obs.data(), action);
        }
      }
      mismatches += same ? 0 : 1;
      worst = std::max(worst, std::abs(reward(obs.data(), action) - sum));
    });
    CHECK(mismatches == 0);
    // The header's sentence: the modules' sum plus constant_offset plus fit_constant differs
    // from reward() by the residual (these fits enumerate every state, so it is a bound).
    const ApproximationCounts counts = approximation_counts(a.decomposition);
    REQUIRE_FALSE(counts.sampled);
    CHECK(worst <= counts.max_abs + 1e-9);
  };
  SECTION("equation 6") {
    Approximated a = approximate("examples/gridworld_all.rwd");
    check_modules(a, gen_grid_all::module_reward, gen_grid_all::reward, gen_grid_all::module_count,
                  gen_grid_all::constant_offset + gen_grid_all::fit_constant);
    CHECK(gen_grid_all::fingerprint == fingerprint(a.model, a.decomposition));
    // The fitted model's reward is the spec's: the dynamic agent records the same.
    auto spec = require_analysis(read_source_file("examples/gridworld_all.rwd"));
    CHECK(gen_grid_all::reward_fingerprint == reward_fingerprint(spec.model));
    CHECK(gen_grid_all::reward_fingerprint == reward_fingerprint(a.model));
    CHECK(gen_grid_all::training_record(gen_grid_all::default_config()).approximate ==
          std::optional<bool>(true));
    rewardc::AgentConfig config = gen_grid_all::default_config();
    config.seed = 17;
    rewardc::GridWorld env_gen;
    rewardc::GridWorld env_dyn;
    auto gen = gen_grid_all::make_agent(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(a.model, a.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
  }
  SECTION("SID with a coupled term") {
    Approximated a = approximate("examples/sid_coupled.rwd");
    check_modules(a, gen_sid_coupled::module_reward, gen_sid_coupled::reward,
                  gen_sid_coupled::module_count,
                  gen_sid_coupled::constant_offset + gen_sid_coupled::fit_constant);
    rewardc::AgentConfig config = gen_sid_coupled::default_config();
    config.seed = 3;
    rewardc::SidWorld env_gen;
    rewardc::SidWorld env_dyn;
    auto gen = gen_sid_coupled::make_agent(env_gen.layout(), config);
    Dynamic dyn(DynamicModules(a.model, a.decomposition), env_dyn.layout(), config);
    run_side_by_side(gen, dyn, env_gen, env_dyn, 100'000);
  }
}

TEST_CASE("a generated approximate agent pre-activates and merges exactly as the dynamic agent",
          "[codegen][approximate]") {
  // Equation 6's 45 residual pairs of 1600 states: a bound of 5000 takes three, and leaves 200
  // states for run-time merging.
  auto front = rewardc::testing::run_front_end(read_source_file("examples/gridworld_all.rwd"),
                                               "examples/gridworld_all.rwd", {});
  REQUIRE(front.model);
  rewardc::grammar::Diagnostics diagnostics;
  std::optional<Approximated> a = decompose_approximately(*front.model, {}, diagnostics);
  REQUIRE(a);
  rewardc::AgentConfig config = gen_grid_all::default_config();
  config.seed = 23;
  config.arbitration.enabled = true;
  config.arbitration.warmup = 2000;
  config.merge.enabled = true;
  config.merge.max_merged_states = 5000;
  rewardc::GridWorld env_gen;
  rewardc::GridWorld env_dyn;
  auto gen = gen_grid_all::make_agent(env_gen.layout(), config);
  Dynamic dyn(DynamicModules(a->model, a->decomposition), env_dyn.layout(), config);
  const std::vector<rewardc::PreactivationOutcome> by_gen = gen_grid_all::preactivate(gen);
  // The dynamic agent's regions as rewardc run builds them (driver/run_preactivation.cpp).
  const std::vector<ResidualPairRegion> pairs = residual_pair_regions(a->decomposition);
  std::vector<rewardc::ResidualRegion> regions;
  for (const ResidualPairRegion& p : pairs) {
    regions.push_back(p.view());
  }
  const std::vector<rewardc::PreactivationOutcome> by_dyn =
      rewardc::preactivate_residuals(dyn, regions);
  REQUIRE(by_gen.size() == 45);
  REQUIRE(by_dyn.size() == 45);
  std::size_t applied = 0;
  for (std::size_t i = 0; i < by_gen.size(); ++i) {
    CHECK(by_gen[i].states == by_dyn[i].states);
    CHECK(by_gen[i].applied == by_dyn[i].applied);
    CHECK(by_gen[i].room == by_dyn[i].room);
    CHECK(by_gen[i].added == by_dyn[i].added);
    applied += by_gen[i].applied ? 1 : 0;
  }
  CHECK(applied == 3);
  check_same_merges(gen, dyn);
  REQUIRE(gen.merged_modules().size() == 3);
  CHECK(gen.merged_modules()[2].residual_marks == 1600);
  run_side_by_side(gen, dyn, env_gen, env_dyn, 50'000);
  check_same_merges(gen, dyn);
}

TEST_CASE("a generated agent relabels exactly as the dynamic agent does", "[codegen]") {
  // The header names each member's static slot as the analysis does, and defaults to the
  // RELABEL, REPLAY and LEARNER it was compiled with.
  STATIC_REQUIRE(gen_fruit_relabel::Module0::relabels);
  STATIC_REQUIRE(gen_fruit_relabel::Module0::relabel_slot(0) == 2);
  STATIC_REQUIRE(gen_fruit_relabel::Module0::relabel_slot(7) == 9);
  STATIC_REQUIRE(gen_fruit_relabel::Module0::achievement_slot(7) == 19);
  CHECK(gen_fruit_relabel::default_config().relabel);
  CHECK_FALSE(gen_fruit::default_config().relabel);
  CHECK(gen_fruit_relabel::default_config().learner.kind == rewardc::LearnerKind::mean);
  // REPLAY 2: rewardc compile --replay 2.
  CHECK(gen_fruit_relabel::default_config().replay == 2);
  CHECK(gen_fruit::default_config().replay == 0);
  auto fruit = require_analysis(read_source_file("examples/fruit_relabel.rwd"));
  DynamicModules modules(fruit.model, *fruit.decomposition);
  for (std::int64_t i = 0; i < 10; ++i) {
    CHECK(modules.relabel_slot(0, i) == gen_fruit_relabel::Modules::relabel_slot(0, i));
  }
  for (auto learner : {rewardc::LearnerKind::q_learning, rewardc::LearnerKind::mean}) {
    for (auto arbiter :
         {rewardc::ArbiterKind::nearest_neighbor, rewardc::ArbiterKind::greatest_mass}) {
      DYNAMIC_SECTION("fruit, learner " << static_cast<int>(learner) << ", arbiter "
                                        << static_cast<int>(arbiter)) {
        rewardc::AgentConfig config = gen_fruit_relabel::default_config();
        config.learner.kind = learner;
        config.arbiter = arbiter;
        config.learner.gamma = 0.99;
        config.learner.alpha = 0.5;
        config.seed = 11;
        config.stream = 3;
        rewardc::FruitConfig world;
        world.sensors = rewardc::FruitSensors::visited;
        rewardc::FruitWorld env_gen(world);
        rewardc::FruitWorld env_dyn(world);
        auto gen = gen_fruit_relabel::make_agent(env_gen.layout(), config);
        Dynamic dyn(DynamicModules(fruit.model, *fruit.decomposition), env_dyn.layout(), config);
        run_side_by_side(gen, dyn, env_gen, env_dyn, 50'000);
        // Relabelling learned rows no real transition reached: a fruit's value where it is
        // present, in an episode where it was not.
        rewardc::AgentConfig plain = config;
        plain.relabel = false;
        rewardc::FruitWorld env_a(world);
        rewardc::FruitWorld env_b(world);
        auto without = gen_fruit_relabel::make_agent(env_a.layout(), plain);
        auto with = gen_fruit_relabel::make_agent(env_b.layout(), config);
        std::int32_t a = without.begin_episode(env_a.reset(1));
        std::int32_t b = with.begin_episode(env_b.reset(1));
        for (int step = 0; step < 300; ++step) {
          auto ra = env_a.step(a);
          auto rb = env_b.step(b);
          if (ra.terminated || ra.truncated) {
            break;
          }
          a = without.observe(ra.observation, false);
          b = with.observe(rb.observation, false);
        }
        const auto changed = [](const auto& table) {
          return std::ranges::count_if(table.values(), [](float q) { return q != 0.0f; });
        };
        const auto changed_without = changed(without.tables()[0]);
        const auto changed_with = changed(with.tables()[0]);
        CHECK(changed_with > changed_without);
      }
    }
  }
}
