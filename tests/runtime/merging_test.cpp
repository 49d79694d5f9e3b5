// Module merging in ModularAgent: the sparse table, what detection marks and why, a merged
// module taking over where it is active while its constituents go on learning, the bound,
// restoring, the errors; with nothing marked, merging changes no action, table or draw.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <rewardc/checkpoint.hpp>
#include <rewardc/modular_agent.hpp>

#include "ranged_tasks.hpp"
#include "test_mdp.hpp"

using namespace rewardc;
using rewardc::test::conflict_task;
using rewardc::test::one_state;
using rewardc::test::penalty_task;
using rewardc::test::RangedModules;

namespace {

using Agent = ModularAgent<RangedModules>;

AgentConfig merge_config(ArbiterKind arbiter, LearnerKind learner, std::uint64_t warmup) {
  AgentConfig c;
  c.arbiter = arbiter;
  c.learner = {learner, 0.5, StepSizeKind::constant, 0.5};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  c.arbitration.enabled = true;
  c.arbitration.warmup = warmup;
  c.merge.enabled = true;
  return c;
}

void set_fixed_rows(Agent& agent, const std::array<std::array<float, 2>, 2>& q) {
  for (std::int64_t i = 0; i < 2; ++i) {
    for (std::int32_t a = 0; a < 2; ++a) {
      agent.tables()[0].q(i, 0, a) = q[std::size_t(i)][std::size_t(a)];
    }
  }
}

}  // namespace

TEST_CASE("sparse Q-table: rows by key in insertion order, growing past its slots") {
  SparseQTable t(3);
  CHECK(t.find({0, 1, 2}) == SparseQTable::none);
  for (std::uint64_t s = 0; s < 1000; ++s) {
    const std::array<float, 3> row{float(s), float(s) + 0.5f, -float(s)};
    CHECK(t.insert({std::uint32_t(s % 3), s, s * 7}, row) == std::uint32_t(s));
  }
  CHECK(t.rows() == 1000);
  for (std::uint64_t s = 0; s < 1000; ++s) {
    const std::uint32_t r = t.find({std::uint32_t(s % 3), s, s * 7});
    REQUIRE(r == std::uint32_t(s));
    CHECK(t.row(r)[1] == float(s) + 0.5f);
    CHECK(t.visit_row(r)[2] == 0u);
    CHECK(t.key(r) == MergedKey{std::uint32_t(s % 3), s, s * 7});
  }
  // A key differing in any one field is another key.
  CHECK(t.find({1, 0, 0}) == SparseQTable::none);
  CHECK(t.find({0, 3, 20}) == SparseQTable::none);
  CHECK(t.find({0, 3, 21}) == 3u);
  const std::array<float, 2> short_row{0, 0};
  CHECK_THROWS_WITH(t.insert({9, 9, 9}, short_row), Catch::Contains("a sparse Q-table row of 2"));
  CHECK_THROWS_AS(SparseQTable(0), std::invalid_argument);
}

TEST_CASE("merging: a loss marks the state, and the merged module takes over there") {
  // The values below are these learners' fixed points by hand; the mean's differ (its own
  // convergence is in learner_test.cpp).
  for (LearnerKind learner :
       {LearnerKind::q_learning, LearnerKind::sarsa, LearnerKind::global_greedy}) {
    INFO(learner_name(learner));
    Agent agent(conflict_task(), {{"s", 1, 0}},
                merge_config(ArbiterKind::nearest_neighbor, learner, 10));
    set_fixed_rows(agent, {{{2.0f, 1.0f}, {-3.0f, 0.0f}}});
    // Within the warm-up nothing is marked.
    test::train(agent, one_state, 0, 10, 1000, 1);
    CHECK(agent.merged_modules().empty());
    const std::array<std::int32_t, 1> s{0};
    CHECK(agent.greedy(s) == 0);  // nearest neighbor follows module 0
    // (Sarsa and global greedy bootstrap on action 0, so their Q1(0) has moved towards -6.)
    const std::array<float, 2> sum{agent.tables()[0].q(0, 0, 0) + agent.tables()[0].q(1, 0, 0),
                                   agent.tables()[0].q(0, 0, 1) + agent.tables()[0].q(1, 0, 1)};
    // Step 11's choice (made after step 10) is judged: module 1 loses 0.5 of its scale under
    // Q-learning, more under the others.
    test::train(agent, one_state, 0, 1, 1000, 1);
    REQUIRE(agent.merged_modules().size() == 1);
    const MergedModule& m = agent.merged_modules()[0];
    CHECK(m.first == 0);
    CHECK(m.second == 1);
    CHECK(m.trigger == MergeTrigger::loss);
    if (learner == LearnerKind::q_learning) {
      CHECK(m.discrepancy == 0.5);
    } else {
      CHECK(m.discrepancy > 0.5);
    }
    CHECK(m.marks == 1);
    CHECK(m.loss_marks == 1);
    CHECK(m.created_step == 11);
    REQUIRE(agent.merged_table().rows() == 1);
    CHECK(agent.merged_table().key(0) == MergedKey{0, 0, 0});
    // Its row started as the constituents' summed rows ((2 - 3, 1 + 0) under Q-learning); the
    // merged module was not active on step 11, and action 0 is not taken after it.
    const float* row = agent.merged_q_values(0, s);
    REQUIRE(row != nullptr);
    CHECK(row[0] == sum[0]);
    CHECK(row[1] == sum[1]);
    if (learner == LearnerKind::q_learning) {
      CHECK(row[0] == -1.0f);
      CHECK(sum[1] == 1.0f);
    }
    // Where it is active it alone votes: action 1, which the summed reward wants.
    CHECK(agent.greedy(s) == 1);
    test::train(agent, one_state, 0, 200, 1000, 1);
    CHECK(agent.merged_modules().size() == 1);
    CHECK(agent.merged_table().rows() == 1);
    // It learned the summed reward's values, (-2 + 0.5 x 0, 0): exact at alpha 0.5 to float
    // rounding after 200 halvings of the error.
    CHECK(agent.merged_q_values(0, s)[1] == Approx(0.0).margin(1e-6));
    CHECK(agent.greedy(s) == 1);
    // The constituents went on learning from the actions taken (action 1).
    // Q0(1) = 0 + 0.5 max Q0 stays 1 under Q-learning; Sarsa and global greedy bootstrap on
    // action 1 and take it to 0. Q1(1) = 0 + 0.5 x 0 = 0 under each.
    CHECK(agent.tables()[0].q(0, 0, 1) ==
          Approx(learner == LearnerKind::q_learning ? 1.0 : 0.0).margin(1e-6));
    CHECK(agent.tables()[0].q(1, 0, 1) == Approx(0.0).margin(1e-6));
    CHECK(agent.tables()[0].visits(0, 0, 1) > 190);
    CHECK(agent.tables()[0].visits(1, 0, 1) > 190);
    CHECK(agent.merge_stats().decided_steps > 190);
  }
}

TEST_CASE("merging: an unforeseen penalty marks the state for its module and the decider") {
  Agent agent(penalty_task(), {{"s", 1, 0}},
              merge_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 0));
  set_fixed_rows(agent, {{{2.0f, 1.0f}, {-6.0f, -7.0f}}});
  test::train(agent, one_state, 0, 1, 1000, 1);
  REQUIRE(agent.merged_modules().size() == 1);
  const MergedModule& m = agent.merged_modules()[0];
  CHECK(m.trigger == MergeTrigger::surprise);
  CHECK(m.discrepancy == -2.0);  // the spec reward 1 - 3
  CHECK(m.surprise_marks == 1);
  CHECK(m.loss_marks == 0);
  // Greatest mass: module 1 decides too, and foresees it (-6 < -0.1 x 4): nothing to merge.
  Agent gm(penalty_task(), {{"s", 1, 0}},
           merge_config(ArbiterKind::greatest_mass, LearnerKind::q_learning, 0));
  set_fixed_rows(gm, {{{2.0f, 1.0f}, {-6.0f, -7.0f}}});
  test::train(gm, one_state, 0, 100, 1000, 1);
  CHECK(gm.merged_modules().empty());
}

TEST_CASE("merging: the bound on merged states refuses marks and counts them") {
  // conflict_task's rewards on every cell of a line of 6 (action 0 moves left, 1 right, the
  // last cell ends the episode): nearest neighbor follows module 0 left, losing module 1
  // half its scale in each cell it learns; once merged there, the agent moves right.
  RangedModules m = conflict_task();
  m.state_count = 6;
  const test::Mdp line = test::chain(6);
  auto run = [&](std::uint64_t bound) {
    AgentConfig c = merge_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 100);
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
    c.merge.max_merged_states = bound;
    c.seed = 5;
    Agent agent(m, {{"s", 6, 0}}, c);
    test::train(agent, line, 2, 20000, 40, 3);
    return agent;
  };
  Agent free = run(1000);
  REQUIRE(free.merged_modules().size() == 1);
  const std::uint64_t marks = free.merged_modules()[0].marks;
  CHECK(marks >= 2);
  CHECK(marks <= 5);  // the non-terminal cells
  CHECK(free.merge_stats().refused_marks == 0);
  Agent bounded = run(1);
  REQUIRE(bounded.merged_modules().size() == 1);
  CHECK(bounded.merged_modules()[0].marks == 1);
  CHECK(bounded.merged_table().rows() == 1);
  CHECK(bounded.merge_stats().refused_marks > 0);
  CHECK(bounded.merge_stats().first_refused_step > 100);
}

TEST_CASE("merging with nothing marked changes no action, table or draw") {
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
      off.arbitration.enabled = true;
      off.arbitration.warmup = 1'000'000;  // never judged, so never marked
      AgentConfig on = off;
      on.merge.enabled = true;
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
      CHECK(b.merged_modules().empty());
      for (std::int32_t s = 0; s < 6; ++s) {
        const std::array<std::int32_t, 1> obs{s};
        Rng ta_rng(1, 2), tb_rng(1, 2);
        CHECK(a.greedy(obs, ta_rng) == b.greedy(obs, tb_rng));
      }
    }
  }
}

TEST_CASE("merging is deterministic: the same seed, the same merged modules and rows") {
  RangedModules m;
  m.state_count = 6;
  m.actions = 2;
  m.rewards = {[](int n, int) { return n == 0 ? 1.0 : 0.0; },
               [](int n, int) { return n == 5 ? 1.0 : 0.0; },
               [](int, int a) { return a == 0 ? -0.25 : -0.5; }};
  m.ranges = {{0.0, 1.0}, {0.0, 1.0}, {-0.5, -0.25}};
  const test::Mdp line = test::chain(6);
  for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                              LearnerKind::global_greedy, LearnerKind::mean}) {
    INFO(learner_name(learner));
    AgentConfig c = merge_config(ArbiterKind::greatest_mass, learner, 50);
    c.learner.gamma = 0.9;
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
    c.arbitration.surprise_threshold = 0.0;
    c.seed = 9;
    Agent a(m, {{"s", 6, 0}}, c);
    Agent b(m, {{"s", 6, 0}}, c);
    test::train(a, line, 2, 20000, 40, 3);
    test::train(b, line, 2, 20000, 40, 3);
    REQUIRE(!a.merged_modules().empty());
    CHECK(std::vector<MergedModule>(a.merged_modules().begin(), a.merged_modules().end()) ==
          std::vector<MergedModule>(b.merged_modules().begin(), b.merged_modules().end()));
    const SparseQTable& ta = a.merged_table();
    const SparseQTable& tb = b.merged_table();
    REQUIRE(ta.rows() == tb.rows());
    CHECK(std::memcmp(ta.values().data(), tb.values().data(), ta.values().size_bytes()) == 0);
    CHECK(std::memcmp(ta.visit_counts().data(), tb.visit_counts().data(),
                      ta.visit_counts().size_bytes()) == 0);
    CHECK(a.rng() == b.rng());
    CHECK(a.merge_stats() == b.merge_stats());
  }
}

TEST_CASE("merging: restoring merged modules checks that they fit the agent") {
  AgentConfig c = merge_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 0);
  Agent source(conflict_task(), {{"s", 1, 0}}, c);
  set_fixed_rows(source, {{{2.0f, 1.0f}, {-3.0f, 0.0f}}});
  test::train(source, one_state, 0, 5, 1000, 1);
  REQUIRE(source.merged_modules().size() == 1);
  const std::vector<MergedModule> merged(source.merged_modules().begin(),
                                         source.merged_modules().end());
  const std::array<std::int32_t, 1> s{0};

  Agent target(conflict_task(), {{"s", 1, 0}}, c);
  target.restore_merged(merged, source.merged_table());
  CHECK(target.merged_modules().size() == 1);
  CHECK(target.merged_q_values(0, s)[0] == source.merged_q_values(0, s)[0]);
  CHECK(target.greedy(s) == 1);

  auto refused = [&](std::vector<MergedModule> m, SparseQTable t, const char* why) {
    Agent fresh(conflict_task(), {{"s", 1, 0}}, c);
    CHECK_THROWS_WITH(fresh.restore_merged(std::move(m), std::move(t)), Catch::Contains(why));
    CHECK(fresh.merged_modules().empty());
  };
  std::vector<MergedModule> bad = merged;
  bad[0].second = 2;
  refused(bad, source.merged_table(), "joins modules 0 and 2");
  bad = merged;
  bad[0].marks = 2;
  refused(bad, source.merged_table(), "says 2 marked states and has 1 rows");
  refused({}, source.merged_table(), "a merged row of merged module 0; there are 0");
  bad = merged;
  bad.push_back(merged[0]);
  refused(bad, source.merged_table(), "join the same two modules");
  SparseQTable wide(3);
  const std::array<float, 3> row{0, 0, 0};
  wide.insert({0, 0, 0}, row);
  refused(merged, wide, "merged rows of 3 actions");
  SparseQTable far(2);
  const std::array<float, 2> row2{0, 0};
  far.insert({0, 0, 1}, row2);
  refused(merged, far, "at a state its constituents do not have");
  AgentConfig no_merge = c;
  no_merge.merge.enabled = false;
  Agent plain(conflict_task(), {{"s", 1, 0}}, no_merge);
  CHECK_THROWS_WITH(plain.restore_merged(merged, source.merged_table()),
                    Catch::Contains("this agent does not merge"));
}

TEST_CASE("merging refuses what it cannot do") {
  AgentConfig c = merge_config(ArbiterKind::greatest_mass, LearnerKind::q_learning, 0);
  AgentConfig unmeasured = c;
  unmeasured.arbitration.enabled = false;
  CHECK_THROWS_WITH(Agent(conflict_task(), {{"s", 1, 0}}, unmeasured),
                    Catch::Contains("merging needs the arbitration statistics"));
  AgentConfig unbounded = c;
  unbounded.merge.max_merged_states = 0;
  CHECK_THROWS_WITH(Agent(conflict_task(), {{"s", 1, 0}}, unbounded),
                    Catch::Contains("a bound on merged states of at least 1"));
  RangedModules lone = conflict_task();
  lone.rewards.resize(1);
  CHECK_THROWS_WITH(Agent(lone, {{"s", 1, 0}}, c), Catch::Contains("at least two modules"));
  Agent agent(conflict_task(), {{"s", 1, 0}}, c);
  const std::array<std::int32_t, 1> s{0};
  CHECK_THROWS_AS(agent.merged_q_values(0, s), std::out_of_range);
}

TEST_CASE(
    "merging: checkpoints carry merged modules, and refuse them to an agent that does not merge") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("rewardc_merging_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "merged.ckpt").string();
  RangedModules m = conflict_task();
  m.state_count = 6;
  const test::Mdp line = test::chain(6);
  AgentConfig c = merge_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 100);
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
  c.seed = 5;
  Agent trained(m, {{"s", 6, 0}}, c);
  test::train(trained, line, 2, 5000, 40, 3);
  REQUIRE(trained.merged_table().rows() >= 2);
  save_checkpoint(trained, file, 42);

  Agent restored(m, {{"s", 6, 0}}, c);
  load_checkpoint(restored, file, 42);
  auto same = [](const Agent& a, const Agent& b) {
    const SparseQTable& ta = a.merged_table();
    const SparseQTable& tb = b.merged_table();
    return std::vector<MergedModule>(a.merged_modules().begin(), a.merged_modules().end()) ==
               std::vector<MergedModule>(b.merged_modules().begin(), b.merged_modules().end()) &&
           std::equal(ta.keys().begin(), ta.keys().end(), tb.keys().begin(), tb.keys().end()) &&
           std::memcmp(ta.values().data(), tb.values().data(), ta.values().size_bytes()) == 0 &&
           ta.values().size() == tb.values().size() &&
           std::memcmp(ta.visit_counts().data(), tb.visit_counts().data(),
                       ta.visit_counts().size_bytes()) == 0 &&
           a.rng() == b.rng() && a.steps() == b.steps();
  };
  CHECK(same(trained, restored));
  // Both go on alike, merging further.
  test::train(trained, line, 2, 3000, 40, 4);
  test::train(restored, line, 2, 3000, 40, 4);
  CHECK(same(trained, restored));

  AgentConfig off = c;
  off.merge.enabled = false;
  Agent plain(m, {{"s", 6, 0}}, off);
  CHECK_THROWS_WITH(load_checkpoint(plain, file, 42),
                    Catch::Contains("and this agent does not merge (merging is off)"));
  CHECK(plain.steps() == 0);  // untouched
  AgentConfig tight = c;
  tight.merge.max_merged_states = 1;
  Agent small(m, {{"s", 6, 0}}, tight);
  CHECK_THROWS_WITH(load_checkpoint(small, file, 42),
                    Catch::Contains("merged states; the bound is 1"));
  fs::remove_all(dir);
}

TEST_CASE("merging: a merged module grows along the way it leads, unless growth is off") {
  // conflict_task's rewards on a line of 6: once merged where nearest neighbor went left, the
  // merged module moves right, into cells no judgement marked.
  RangedModules m = conflict_task();
  m.state_count = 6;
  const test::Mdp line = test::chain(6);
  auto run = [&](bool grow) {
    AgentConfig c = merge_config(ArbiterKind::nearest_neighbor, LearnerKind::q_learning, 100);
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
    c.merge.grow = grow;
    c.seed = 5;
    Agent agent(m, {{"s", 6, 0}}, c);
    test::train(agent, line, 2, 20000, 40, 3);
    REQUIRE(agent.merged_modules().size() == 1);
    return agent.merged_modules()[0];
  };
  const MergedModule grown = run(true);
  const MergedModule fixed = run(false);
  CHECK(fixed.growth_marks == 0);
  CHECK(fixed.marks == fixed.loss_marks + fixed.surprise_marks);
  CHECK(grown.marks == grown.loss_marks + grown.surprise_marks + grown.growth_marks);
  CHECK(grown.growth_marks > 0);
  // Cells 0 .. 4: the terminal cell is never marked.
  CHECK(grown.marks <= 5);
}
