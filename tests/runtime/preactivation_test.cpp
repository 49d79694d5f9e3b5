// Pre-activation: merged modules active before training where an approximation's residual is
// not zero. Rows start as the constituents' summed rows, trigger residual, the bound refuses
// them whole, checkpoints carry them, and the same seed learns the same, as by hand.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <rewardc/checkpoint.hpp>
#include <rewardc/modular_agent.hpp>
#include <rewardc/residual_region.hpp>

#include "ranged_tasks.hpp"
#include "test_mdp.hpp"

using namespace rewardc;
using rewardc::test::conflict_task;
using rewardc::test::one_state;
using rewardc::test::RangedModules;

namespace {

using Agent = ModularAgent<RangedModules>;

// Three modules over a line of six cells, for more than one state and pair.
RangedModules line_task() {
  RangedModules m = conflict_task(6);
  m.rewards.push_back([](int n, int) { return n == 5 ? 1.0 : 0.0; });
  m.ranges.push_back({0.0, 1.0});
  return m;
}

// Detection's warm-up past every run here: only pre-activation marks.
AgentConfig preactivation_config(std::uint64_t warmup = 1'000'000) {
  AgentConfig c;
  c.arbiter = ArbiterKind::nearest_neighbor;
  c.learner = {LearnerKind::q_learning, 0.5, StepSizeKind::constant, 0.5};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  c.arbitration.enabled = true;
  c.arbitration.warmup = warmup;
  c.merge.enabled = true;
  return c;
}

void set_rows(Agent& agent, const std::vector<std::array<float, 2>>& q, std::uint64_t state = 0) {
  for (std::size_t i = 0; i < q.size(); ++i) {
    for (std::int32_t a = 0; a < 2; ++a) {
      agent.tables()[0].q(std::int64_t(i), std::int64_t(state), a) = q[i][std::size_t(a)];
    }
  }
}

std::vector<MergedModule> merged_of(const Agent& a) {
  return {a.merged_modules().begin(), a.merged_modules().end()};
}

// Tables, merged modules and rows, RNG and steps, bit for bit; and the merge statistics,
// which checkpoints do not carry, unless `restored`.
bool same(const Agent& a, const Agent& b, bool restored = false) {
  const SparseQTable& ta = a.merged_table();
  const SparseQTable& tb = b.merged_table();
  const QTable& qa = a.tables()[0];
  const QTable& qb = b.tables()[0];
  return merged_of(a) == merged_of(b) &&
         std::equal(ta.keys().begin(), ta.keys().end(), tb.keys().begin(), tb.keys().end()) &&
         ta.values().size() == tb.values().size() &&
         std::memcmp(ta.values().data(), tb.values().data(), ta.values().size_bytes()) == 0 &&
         std::memcmp(ta.visit_counts().data(), tb.visit_counts().data(),
                     ta.visit_counts().size_bytes()) == 0 &&
         std::memcmp(qa.values().data(), qb.values().data(),
                     std::size_t(qa.values().size()) * sizeof(float)) == 0 &&
         std::memcmp(qa.visit_counts().data(), qb.visit_counts().data(),
                     std::size_t(qa.visit_counts().size()) * sizeof(std::uint32_t)) == 0 &&
         a.rng() == b.rng() && a.steps() == b.steps() &&
         (restored || a.merge_stats() == b.merge_stats());
}

}  // namespace

TEST_CASE("pre-activation: rows start as the constituents' summed rows, by trigger residual") {
  Agent agent(line_task(), {{"s", 6, 0}}, preactivation_config());
  set_rows(agent, {{2.0f, 1.0f}, {-3.0f, 0.0f}, {0.25f, 0.5f}}, 2);
  set_rows(agent, {{1.0f, 4.0f}, {-1.0f, -2.0f}, {0.0f, 0.0f}}, 4);
  const Rng::State draws = agent.rng().state();
  const std::array<MergedPairState, 2> states{{{2, 2}, {4, 4}}};
  // Given in either order, the module numbers are the lower first.
  agent.preactivate(1, 0, states, 0.75);
  REQUIRE(agent.merged_modules().size() == 1);
  const MergedModule& m = agent.merged_modules()[0];
  CHECK(m.first == 0);
  CHECK(m.second == 1);
  CHECK(m.trigger == MergeTrigger::residual);
  CHECK(std::string(merge_trigger_name(m.trigger)) == "residual");
  CHECK(m.discrepancy == 0.75);
  CHECK(m.created_step == 0);
  CHECK(m.marks == 2);
  CHECK(m.residual_marks == 2);
  CHECK(m.loss_marks + m.surprise_marks + m.growth_marks == 0);
  REQUIRE(agent.merged_table().rows() == 2);
  CHECK(agent.merged_table().key(0) == MergedKey{0, 2, 2});
  CHECK(agent.merged_table().key(1) == MergedKey{0, 4, 4});
  const float* at2 = agent.merged_table().row(0);
  const float* at4 = agent.merged_table().row(1);
  CHECK(at2[0] == 2.0f - 3.0f);
  CHECK(at2[1] == 1.0f + 0.0f);
  CHECK(at4[0] == 1.0f - 1.0f);
  CHECK(at4[1] == 4.0f - 2.0f);
  CHECK(agent.merged_table().visit_row(0)[0] == 0u);
  CHECK(agent.rng().state() == draws);  // pre-activation draws nothing
  const std::array<std::int32_t, 1> s2{2};
  REQUIRE(agent.merged_q_values(0, s2) != nullptr);
  const std::array<std::int32_t, 1> s3{3};
  CHECK(agent.merged_q_values(0, s3) == nullptr);

  // Again, with a state marked already and one given twice: each new state once.
  const std::array<MergedPairState, 3> more{{{4, 4}, {1, 1}, {1, 1}}};
  agent.preactivate(0, 1, more);
  CHECK(agent.merged_modules().size() == 1);
  CHECK(agent.merged_modules()[0].marks == 3);
  CHECK(agent.merged_modules()[0].residual_marks == 3);
  CHECK(agent.merged_table().key(2) == MergedKey{0, 1, 1});
  // Another pair is another merged module.
  const std::array<MergedPairState, 1> other{{{0, 0}}};
  agent.preactivate(0, 2, other);
  REQUIRE(agent.merged_modules().size() == 2);
  CHECK(agent.merged_modules()[1].first == 0);
  CHECK(agent.merged_modules()[1].second == 2);
  CHECK(agent.merged_table().key(3) == MergedKey{1, 0, 0});
  // Nothing new: nothing created.
  agent.preactivate(1, 2, std::span<const MergedPairState>());
  CHECK(agent.merged_modules().size() == 2);
}

TEST_CASE("pre-activation is refused whole past the bound, and where it cannot be done") {
  AgentConfig c = preactivation_config();
  c.merge.max_merged_states = 3;
  Agent agent(line_task(), {{"s", 6, 0}}, c);
  const std::array<MergedPairState, 4> four{{{0, 0}, {1, 1}, {2, 2}, {3, 3}}};
  CHECK_THROWS_WITH(agent.preactivate(0, 1, four),
                    Catch::Contains("pre-activating 4 states of modules 0 + 1 would pass the "
                                    "bound of 3 merged states (0 marked already)"));
  CHECK(agent.merged_modules().empty());
  CHECK(agent.merged_table().rows() == 0);
  CHECK(agent.merge_stats().refused_marks == 0);  // not a mark refused while training
  agent.preactivate(0, 1, std::span(four).first(2));
  const std::array<MergedPairState, 2> two{{{4, 4}, {5, 5}}};
  CHECK_THROWS_WITH(agent.preactivate(1, 2, two),
                    Catch::Contains("would pass the bound of 3 merged states (2 marked already)"));
  CHECK(agent.merged_modules().size() == 1);
  CHECK(agent.merged_table().rows() == 2);
  // States already marked do not count against it.
  const std::array<MergedPairState, 3> again{{{0, 0}, {1, 1}, {2, 2}}};
  agent.preactivate(0, 1, again);
  CHECK(agent.merged_table().rows() == 3);

  Agent fresh(line_task(), {{"s", 6, 0}}, preactivation_config());
  const std::array<MergedPairState, 2> far{{{0, 0}, {0, 6}}};
  CHECK_THROWS_WITH(fresh.preactivate(0, 1, far),
                    Catch::Contains("at states (0, 6), which they do not have (6 and 6 states)"));
  const std::array<MergedPairState, 1> one{{{0, 0}}};
  CHECK_THROWS_WITH(fresh.preactivate(1, 1, one), Catch::Contains("the agent has 3 modules"));
  CHECK_THROWS_WITH(fresh.preactivate(0, 3, one), Catch::Contains("the agent has 3 modules"));
  CHECK(fresh.merged_modules().empty());
  CHECK(fresh.merged_table().rows() == 0);
  AgentConfig off = preactivation_config();
  off.merge.enabled = false;
  Agent plain(line_task(), {{"s", 6, 0}}, off);
  CHECK_THROWS_WITH(plain.preactivate(0, 1, one), Catch::Contains("this agent does not merge"));
  const std::array<std::int32_t, 1> s{0};
  fresh.begin_episode(s);
  CHECK_THROWS_AS(fresh.preactivate(0, 1, one), std::logic_error);
}

TEST_CASE("pre-activated, then trained: the values by hand, and as a restored merged module") {
  // Where it is pre-activated the merged module votes alone from the first step: its row
  // (2 - 3, 1 + 0) = (-1, 1) picks action 1, paying 0 + 0; bootstrapping on its own row,
  // Q(1) = 1 + 0.5 (0 + 0.5 x 1 - 1) = 0.75. The constituents learn as before: Q0(1) =
  // 1 + 0.5 (0.5 x 2 - 1) = 1, Q1(1) = 0 + 0.5 (0.5 x 0 - 0) = 0.
  Agent agent(conflict_task(), {{"s", 1, 0}}, preactivation_config());
  set_rows(agent, {{2.0f, 1.0f}, {-3.0f, 0.0f}});
  const std::array<MergedPairState, 1> s0{{{0, 0}}};
  agent.preactivate(0, 1, s0, 2.0);
  const std::array<std::int32_t, 1> s{0};
  CHECK(agent.greedy(s) == 1);
  test::train(agent, one_state, 0, 1, 1000, 1);
  const float* row = agent.merged_table().row(0);
  CHECK(row[0] == -1.0f);
  CHECK(row[1] == 0.75f);
  CHECK(agent.merged_table().visit_row(0)[1] == 1u);
  CHECK(agent.tables()[0].q(0, 0, 1) == 1.0f);
  CHECK(agent.tables()[0].q(1, 0, 1) == 0.0f);
  CHECK(agent.merge_stats().decided_steps > 0);

  // The same as an agent given that merged module by hand (restore_merged), step for step.
  for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                              LearnerKind::global_greedy, LearnerKind::mean}) {
    INFO(learner_name(learner));
    AgentConfig c = preactivation_config(100);
    c.learner.kind = learner;
    c.learner.gamma = 0.9;
    c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
    c.seed = 4;
    Agent pre(line_task(), {{"s", 6, 0}}, c);
    Agent hand(line_task(), {{"s", 6, 0}}, c);
    for (Agent* a : {&pre, &hand}) {
      set_rows(*a, {{0.5f, 1.5f}, {-2.0f, 0.25f}, {0.0f, 1.0f}}, 1);
    }
    const std::array<MergedPairState, 2> states{{{1, 1}, {3, 3}}};
    pre.preactivate(0, 1, states, 0.5);
    SparseQTable table(2);
    const std::array<float, 2> at1{0.5f - 2.0f, 1.5f + 0.25f};
    const QTable& t = hand.tables()[0];
    const std::array<float, 2> at3{t.q(0, 3, 0) + t.q(1, 3, 0), t.q(0, 3, 1) + t.q(1, 3, 1)};
    table.insert({0, 1, 1}, at1);
    table.insert({0, 3, 3}, at3);
    hand.restore_merged({{0, 1, 0, MergeTrigger::residual, 0.5, 2, 0, 0, 0, 2}}, table);
    REQUIRE(same(pre, hand));
    test::train(pre, test::chain(6), 2, 5000, 40, 3);
    test::train(hand, test::chain(6), 2, 5000, 40, 3);
    CHECK(same(pre, hand));
    CHECK(pre.merged_modules()[0].residual_marks == 2);
  }
}

TEST_CASE("pre-activation is deterministic, and merging goes on from it") {
  AgentConfig c = preactivation_config(50);
  c.arbiter = ArbiterKind::greatest_mass;
  c.learner.gamma = 0.9;
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
  c.arbitration.surprise_threshold = 0.0;
  c.seed = 9;
  auto run = [&] {
    Agent agent(line_task(), {{"s", 6, 0}}, c);
    const std::array<MergedPairState, 2> states{{{0, 0}, {1, 1}}};
    agent.preactivate(1, 2, states, 1.0);
    test::train(agent, test::chain(6), 2, 20000, 40, 3);
    return agent;
  };
  Agent a = run();
  Agent b = run();
  CHECK(same(a, b));
  REQUIRE(!a.merged_modules().empty());
  CHECK(a.merged_modules()[0].trigger == MergeTrigger::residual);
  CHECK(a.merged_modules()[0].residual_marks == 2);
  for (const MergedModule& m : a.merged_modules()) {
    CHECK(m.marks == m.trigger_marks());
  }
}

TEST_CASE("pre-activation: checkpoints carry residual marks, and version 2 files still load") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("rewardc_preactivation_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string file = (dir / "pre.ckpt").string();
  AgentConfig c = preactivation_config();
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
  c.merge.grow = false;  // only the states pre-activated: their counts are known below
  c.seed = 5;
  Agent trained(conflict_task(6), {{"s", 6, 0}}, c);
  const std::array<MergedPairState, 2> states{{{1, 1}, {2, 2}}};
  trained.preactivate(0, 1, states, 0.5);
  test::train(trained, test::chain(6), 2, 3000, 40, 3);
  save_checkpoint(trained, file, 42);
  Agent restored(conflict_task(6), {{"s", 6, 0}}, c);
  load_checkpoint(restored, file, 42);
  CHECK(same(trained, restored, true));
  CHECK(restored.merged_modules()[0].residual_marks == 2);
  CHECK(restored.merged_modules()[0].trigger == MergeTrigger::residual);
  test::train(trained, test::chain(6), 2, 2000, 40, 4);
  test::train(restored, test::chain(6), 2, 2000, 40, 4);
  CHECK(same(trained, restored, true));

  auto read = [](const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    return std::vector<char>{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  };
  auto write = [](const std::string& p, const std::vector<char>& data) {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(data.data(), std::streamsize(data.size()));
  };
  // A header made anew for `data` at `version`.
  auto reheader = [](std::vector<char>& data, std::uint32_t version) {
    auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
      for (int i = 0; i < bytes; ++i) {
        data[at + std::size_t(i)] = char((v >> (8 * i)) & 0xff);
      }
    };
    checkpoint_detail::Fnv1a hash;
    hash.add(reinterpret_cast<const unsigned char*>(data.data()) + 32, data.size() - 32);
    put(8, version, 4);
    put(16, data.size() - 32, 8);
    put(24, hash.hash, 8);
  };
  // The merged section starts after 32 header, 8 fingerprint, 8 count, 16 shape, 8 steps,
  // 32 RNG and the table (2 members x 6 states x 2 actions x 8 bytes) bytes, with the count of
  // merged modules; the first one's residual marks are its record's last 8 of 72 bytes.
  const std::size_t merged_at = 32 + 8 + 8 + 16 + 8 + 32 + 2 * 6 * 2 * 8;
  const std::size_t residual_at = merged_at + 8 + 64;
  // Version 3, as builds before the training record wrote it: version 5's without its last 96
  // bytes.
  std::vector<char> v3 = read(file);
  v3.resize(v3.size() - 96);
  reheader(v3, 3);
  REQUIRE(v3[merged_at] == 1);  // one merged module
  REQUIRE(v3[residual_at] == 2);

  // Version 2, as builds before pre-activation wrote it: records without residual marks. A
  // merged module created by a loss loads with none.
  std::vector<char> v2 = v3;
  v2.erase(v2.begin() + std::ptrdiff_t(residual_at), v2.begin() + std::ptrdiff_t(residual_at + 8));
  const std::size_t trigger_at = merged_at + 8 + 16;
  v2[trigger_at] = char(MergeTrigger::loss);
  const std::size_t loss_at = merged_at + 8 + 40;
  v2[loss_at] = 2;
  reheader(v2, 2);
  const std::string old = (dir / "v2.ckpt").string();
  write(old, v2);
  Agent from_v2(conflict_task(6), {{"s", 6, 0}}, c);
  load_checkpoint(from_v2, old, 42);
  REQUIRE(from_v2.merged_modules().size() == 1);
  CHECK(from_v2.merged_modules()[0].trigger == MergeTrigger::loss);
  CHECK(from_v2.merged_modules()[0].loss_marks == 2);
  CHECK(from_v2.merged_modules()[0].residual_marks == 0);
  CHECK(from_v2.merged_table().rows() == 2);
  // Version 2 knows no residual trigger.
  v2[trigger_at] = char(MergeTrigger::residual);
  reheader(v2, 2);
  write(old, v2);
  Agent victim(conflict_task(6), {{"s", 6, 0}}, c);
  CHECK_THROWS_WITH(load_checkpoint(victim, old, 42),
                    Catch::Contains("merged module 0 has trigger 3"));
  // Version 3 knows it, and no trigger past it; and its marks must add up.
  std::vector<char> bad = v3;
  bad[trigger_at] = 4;
  reheader(bad, 3);
  write(old, bad);
  CHECK_THROWS_WITH(load_checkpoint(victim, old, 42),
                    Catch::Contains("merged module 0 has trigger 4"));
  bad = v3;
  bad[residual_at] = 1;
  reheader(bad, 3);
  write(old, bad);
  CHECK_THROWS_WITH(load_checkpoint(victim, old, 42),
                    Catch::Contains("merged module 0 says 2 marked states and has 2 rows"));
  CHECK(victim.merged_modules().empty());
  fs::remove_all(dir);
}

TEST_CASE("residual regions: the merged module's states, counted and listed, by hand") {
  // Slots a (0 .. 1), b (1 .. 3), c (bool). The first module sees a, b (state a x 3 + b - 1),
  // the second b, c (state (b - 1) x 2 + c); both see b, so it has one value in a state.
  const ObservationLayout layout{{"a", 2, 0}, {"b", 3, 1}, {"c", 2, 0}};
  const std::array<std::int32_t, 2> ab{0, 1};
  const std::array<std::int32_t, 2> bc{1, 2};
  // The residual where (a, c) is (0, 1) or (1, 0): indices a x 2 + c = 1 and 2. Each holds for
  // every b: 2 x 3 states.
  const std::array<std::int32_t, 2> ac{0, 2};
  const std::array<std::uint64_t, 2> cross{1, 2};
  const ResidualRegion r{0, 1, ab, bc, ac, cross, 0.5};
  CHECK(residual_region_state_count(layout, r) == 6);
  // (a, c) = (0, 1): (b - 1, 2 (b - 1) + 1) = (0, 1), (1, 3), (2, 5); (1, 0): (3 + b - 1,
  // 2 (b - 1)) = (3, 0), (4, 2), (5, 4).
  const std::vector<MergedPairState> expected{{0, 1}, {1, 3}, {2, 5}, {3, 0}, {4, 2}, {5, 4}};
  CHECK(residual_region_states(layout, r) == expected);

  // The shared b alone, at 1 and 3 (digits 0 and 2): a and c are free, 2 x 2 x 2 states.
  const std::array<std::int32_t, 1> b{1};
  const std::array<std::uint64_t, 2> ends{0, 2};
  const ResidualRegion shared{0, 1, ab, bc, b, ends, 0.5};
  CHECK(residual_region_state_count(layout, shared) == 8);
  const std::vector<MergedPairState> at_ends{{0, 0}, {0, 1}, {2, 4}, {2, 5},
                                             {3, 0}, {3, 1}, {5, 4}, {5, 5}};
  CHECK(residual_region_states(layout, shared) == at_ends);

  // A slot neither module sees does not tell states apart: (a, c) regions over a, c with c in
  // neither module's sensors (the first sees a alone, the second b alone) keep a.
  const std::array<std::int32_t, 1> a_only{0};
  const std::array<std::int32_t, 1> b_only{1};
  const std::array<std::uint64_t, 2> a0{0, 1};  // (a, c) = (0, 0), (0, 1): a = 0 twice
  const ResidualRegion hidden{0, 1, a_only, b_only, ac, a0, 0.5};
  CHECK(residual_region_state_count(layout, hidden) == 3);
  const std::vector<MergedPairState> a_zero{{0, 0}, {0, 1}, {0, 2}};
  CHECK(residual_region_states(layout, hidden) == a_zero);

  // Malformed regions are refused.
  const std::array<std::uint64_t, 1> past{4};
  CHECK_THROWS_WITH(residual_region_state_count(layout, {0, 1, ab, bc, ac, past, 0}),
                    Catch::Contains("assignment 4 is past its slots' 4"));
  const std::array<std::uint64_t, 2> unsorted{2, 1};
  CHECK_THROWS_WITH(residual_region_state_count(layout, {0, 1, ab, bc, ac, unsorted, 0}),
                    Catch::Contains("not sorted"));
  const std::array<std::int32_t, 1> nowhere{7};
  CHECK_THROWS_WITH(residual_region_state_count(layout, {0, 1, ab, bc, nowhere, cross, 0}),
                    Catch::Contains("observation slot 7"));
}

TEST_CASE("residual regions: pre-activated in order, each within what the bound leaves") {
  // Two modules over slot s of a line of 6; regions of 4 and 3 cells.
  const std::array<std::int32_t, 1> s{0};
  const std::array<std::uint64_t, 4> four{0, 1, 2, 3};
  const std::array<std::uint64_t, 3> three{1, 4, 5};
  AgentConfig c = preactivation_config();
  c.merge.max_merged_states = 6;
  Agent agent(line_task(), {{"s", 6, 0}}, c);
  const std::array<ResidualRegion, 3> regions{
      {{0, 1, s, s, s, four, 0.5}, {1, 2, s, s, s, three, 0.25}, {0, 2, s, s, s, {}, 0}}};
  const std::vector<PreactivationOutcome> out = preactivate_residuals(agent, regions);
  REQUIRE(out.size() == 3);
  CHECK(out[0].applied);
  CHECK(out[0].states == 4);
  CHECK(out[0].added == 4);
  CHECK(out[0].room == 6);
  CHECK_FALSE(out[1].applied);
  CHECK(out[1].states == 3);
  CHECK(out[1].room == 2);
  CHECK(out[2].applied);  // an empty region fits, and creates nothing
  CHECK(out[2].added == 0);
  REQUIRE(agent.merged_modules().size() == 1);
  CHECK(agent.merged_modules()[0].discrepancy == 0.5);
  CHECK(agent.merged_table().key(3) == MergedKey{0, 3, 3});
}
