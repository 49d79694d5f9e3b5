// Merge candidates, rule by rule: opposite signs, shared sensors, nearest neighbor ignoring a
// module; families as one side; the union's sensors and state count; what is no candidate.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "tests/support/analysis.hpp"
#include "tests/support/run_command.hpp"

using namespace rewardc::analyzer;
using rewardc::ArbiterKind;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;

namespace {

using Reasons = std::vector<MergeReason>;
using Names = std::vector<std::string>;

const char* two_actions = "task t;\naction stay, go;\n";

DecomposeOptions with_arbiter(ArbiterKind arbiter) {
  DecomposeOptions options;
  options.arbiter = arbiter;
  return options;
}

}  // namespace

TEST_CASE("merge: SID's road and obstacle modules are a candidate, of 6^9 union states",
          "[merge]") {
  std::string sid = read_source_file("examples/sid.rwd");
  auto r = require_analysis(sid);
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 3);
  REQUIRE(d.modules[0].name == "on_road");
  REQUIRE(d.modules[1].name == "obstacle");
  REQUIRE(d.modules[2].name == "street_light");
  REQUIRE(d.arbiter == ArbiterKind::greatest_mass);
  // on_road pays 0 .. 1, obstacle -10 .. 0, street_light -20 .. 20: every pair can pull apart,
  // and no two see a common sensor.
  REQUIRE(d.merge_candidates.size() == 3);
  const MergeCandidate& road = d.merge_candidates[0];
  CHECK(road.modules == std::array<std::int32_t, 2>{0, 1});
  CHECK_FALSE(road.within_family);
  CHECK(road.pairs == 1);
  CHECK(road.reasons == Reasons{MergeReason::opposite_signs});
  CHECK(road.shared.empty());
  // road[-1 .. 1][0 .. 2] (9 bools) and obst[-1 .. 1][0 .. 2] (9 of 3 values): 2^9 * 3^9.
  CHECK(road.sensors.size() == 18);
  CHECK(r.model.slot_names(road.sensors).front() == "road[-1][0]");
  CHECK(r.model.slot_names(road.sensors).back() == "obst[1][2]");
  REQUIRE(road.states.exact());
  CHECK(road.states.value() == 512 * 19683);
  CHECK(road.states.value() == 10'077'696);
  CHECK(d.merge_candidates[1].modules == std::array<std::int32_t, 2>{0, 2});
  CHECK(d.merge_candidates[1].states.value() == 512 * 16);
  CHECK(d.merge_candidates[2].modules == std::array<std::int32_t, 2>{1, 2});
  CHECK(d.merge_candidates[2].states.value() == 19683 * 16);
  for (const MergeCandidate& c : d.merge_candidates) {
    CHECK(c.discarded == std::array<bool, 2>{false, false});
  }

  SECTION("nearest neighbor ignores the obstacle module: its best, 0, is on_road's worst") {
    auto nn = require_analysis(sid, with_arbiter(ArbiterKind::nearest_neighbor));
    const Decomposition& n = *nn.decomposition;
    REQUIRE(n.merge_candidates.size() == 3);
    CHECK(n.merge_candidates[0].reasons ==
          Reasons{MergeReason::opposite_signs, MergeReason::discarded});
    CHECK(n.merge_candidates[0].discarded == std::array<bool, 2>{false, true});
    // street_light can pay 20, above both others' worst: nobody is always outranked by it.
    CHECK(n.merge_candidates[1].reasons == Reasons{MergeReason::opposite_signs});
    CHECK(n.merge_candidates[2].reasons == Reasons{MergeReason::opposite_signs});
  }
}

TEST_CASE("merge: rewards of one sign over disjoint sensors are no candidate", "[merge]") {
  std::string spec = std::string(two_actions) +
                     "sensor a : 0 .. 3 depends on a;\nsensor b : 0 .. 3 depends on b;\n"
                     "reward = a + 2 * b;\n";
  CHECK(require_analysis(spec).decomposition->merge_candidates.empty());
  CHECK(require_analysis(spec, with_arbiter(ArbiterKind::greatest_mass))
            .decomposition->merge_candidates.empty());
  CHECK(require_analysis(spec, with_arbiter(ArbiterKind::min_worst_loss))
            .decomposition->merge_candidates.empty());
  // Two penalties, likewise.
  auto penalties = require_analysis(std::string(two_actions) +
                                    "sensor a : 0 .. 3 depends on a;\n"
                                    "sensor b : 0 .. 3 depends on b;\nreward = -a - b;\n");
  CHECK(penalties.decomposition->merge_candidates.empty());
}

TEST_CASE("merge: opposite signs, with the union of disjoint states", "[merge]") {
  auto r = require_analysis(std::string(two_actions) +
                            "sensor a : 0 .. 3 depends on a;\nsensor b : 0 .. 4 depends on b;\n"
                            "reward = a - b;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.merge_candidates.size() == 1);
  const MergeCandidate& c = d.merge_candidates[0];
  CHECK(c.reasons == Reasons{MergeReason::opposite_signs});
  CHECK(r.model.slot_names(c.sensors) == Names{"a", "b"});
  CHECK(c.shared.empty());
  CHECK(c.states.value() == 20);
}

TEST_CASE("merge: a module of the action alone joins with no sensor of its own", "[merge]") {
  // A cost per move against a goal: under a maximum over modules the cost never wins.
  auto r = require_analysis(std::string(two_actions) +
                                "sensor a : 0 .. 3 depends on a;\n"
                                "reward = a - 0.5 * (action == go);\n",
                            with_arbiter(ArbiterKind::nearest_neighbor));
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  REQUIRE(d.modules[1].name == "action");
  REQUIRE(d.merge_candidates.size() == 1);
  const MergeCandidate& c = d.merge_candidates[0];
  CHECK(c.reasons == Reasons{MergeReason::opposite_signs, MergeReason::discarded});
  CHECK(c.discarded == std::array<bool, 2>{false, true});
  CHECK(r.model.slot_names(c.sensors) == Names{"a"});
  CHECK(c.states.value() == 4);
}

TEST_CASE("merge: modules that see a common sensor", "[merge]") {
  auto r = require_analysis(std::string(two_actions) +
                            "sensor x : 0 .. 4 depends on x;\n"
                            "sensor a : bool depends on x;\nsensor b : bool depends on x;\n"
                            "reward = a + b;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.arbiter == ArbiterKind::nearest_neighbor);
  REQUIRE(d.merge_candidates.size() == 1);
  const MergeCandidate& c = d.merge_candidates[0];
  CHECK(c.reasons == Reasons{MergeReason::shared_sensors});
  CHECK(r.model.slot_names(c.shared) == Names{"x"});
  // x counted once: 5 * 2 * 2, not 10 * 10.
  CHECK(r.model.slot_names(c.sensors) == Names{"x", "a", "b"});
  CHECK(c.states.value() == 20);
}

TEST_CASE("merge: nearest neighbor ignores a module that never pays more than another's least",
          "[merge]") {
  // a pays 0 .. 3, the other 4 .. 5: both non-negative, disjoint, yet the maximum always
  // follows the second.
  std::string spec = std::string(two_actions) +
                     "sensor a : 0 .. 3 depends on a;\nsensor b : bool depends on b;\n"
                     "reward = a + (if b then 5 else 4);\n";
  auto r = require_analysis(spec);
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.arbiter == ArbiterKind::nearest_neighbor);
  REQUIRE(d.merge_candidates.size() == 1);
  CHECK(d.merge_candidates[0].reasons == Reasons{MergeReason::discarded});
  CHECK(d.merge_candidates[0].discarded == std::array<bool, 2>{true, false});
  // Summing both loses neither.
  CHECK(require_analysis(spec, with_arbiter(ArbiterKind::greatest_mass))
            .decomposition->merge_candidates.empty());
}

TEST_CASE("merge: a family is one side, with one candidate for two of its members", "[merge]") {
  auto r = require_analysis(std::string(two_actions) +
                            "sensor x : 0 .. 2;\nsensor v[3] : bool latched depends on x;\n"
                            "sensor c : bool depends on c;\n"
                            "reward = sum(i : 0 .. 2) v[i] - c;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.families.size() == 1);
  REQUIRE(d.modules.size() == 4);
  REQUIRE(d.modules[3].name == "c");
  REQUIRE(d.merge_candidates.size() == 2);

  const MergeCandidate& members = d.merge_candidates[0];
  CHECK(members.within_family);
  CHECK(members.modules == std::array<std::int32_t, 2>{0, 1});
  CHECK(members.pairs == 3);
  CHECK(members.reasons == Reasons{MergeReason::shared_sensors});
  CHECK(r.model.slot_names(members.shared) == Names{"x"});
  CHECK(r.model.slot_names(members.sensors) == Names{"x", "v[0]", "v[1]"});
  CHECK(members.states.value() == 3 * 2 * 2);

  // Every member against c: one candidate, not three.
  const MergeCandidate& against = d.merge_candidates[1];
  CHECK_FALSE(against.within_family);
  CHECK(against.modules == std::array<std::int32_t, 2>{0, 3});
  CHECK(against.pairs == 3);
  CHECK(against.reasons == Reasons{MergeReason::opposite_signs});
  CHECK(r.model.slot_names(against.sensors) == Names{"x", "v[0]", "c"});
  CHECK(against.states.value() == 12);
}

TEST_CASE("merge: members that share with their neighbors only show a neighboring pair",
          "[merge]") {
  // Member i sees a[i], b[i+1] and, through b[i+1]'s clause, a[i+1]: members 0 and 1 share
  // a[1], members 0 and 2 nothing.
  auto r = require_analysis(std::string(two_actions) +
                            "sensor a[j : 4] : bool depends on a[j];\n"
                            "sensor b[j : 4] : bool depends on a[j];\n"
                            "reward = sum(i : 0 .. 2) a[i] * b[i + 1];\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.families.size() == 1);
  REQUIRE(d.families[0].size == 3);
  REQUIRE(d.merge_candidates.size() == 1);
  const MergeCandidate& c = d.merge_candidates[0];
  CHECK(c.within_family);
  CHECK(c.modules == std::array<std::int32_t, 2>{0, 1});
  CHECK(c.reasons == Reasons{MergeReason::shared_sensors});
  CHECK(r.model.slot_names(c.shared) == Names{"a[1]"});
  CHECK(r.model.slot_names(c.sensors) == Names{"a[0]", "a[1]", "a[2]", "b[1]", "b[2]"});
  CHECK(c.states.value() == 32);
}

TEST_CASE("merge: members of one sign over their own sensors are no candidate", "[merge]") {
  auto r = require_analysis(std::string(two_actions) +
                            "sensor v[j : 3] : bool depends on v[j];\n"
                            "reward = sum(i : 0 .. 2) v[i];\n");
  REQUIRE(r.decomposition->families.size() == 1);
  CHECK(r.decomposition->merge_candidates.empty());
  auto mixed = require_analysis(std::string(two_actions) +
                                "sensor v[j : 3] : 0 .. 2 depends on v[j];\n"
                                "reward = sum(i : 0 .. 2) (if v[i] == 0 then -1 else v[i]);\n");
  REQUIRE(mixed.decomposition->merge_candidates.size() == 1);
  CHECK(mixed.decomposition->merge_candidates[0].reasons == Reasons{MergeReason::opposite_signs});
  CHECK(mixed.decomposition->merge_candidates[0].states.value() == 9);
}

TEST_CASE("merge: a union past 64 bits is counted as a logarithm", "[merge]") {
  DecomposeOptions options;
  options.max_states = std::uint64_t{1} << 40;
  auto r = require_analysis(std::string(two_actions) +
                                "sensor p[40] : bool depends on p;\n"
                                "sensor q[40] : bool depends on q;\n"
                                "reward = p[0] - q[0];\n",
                            options);
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  REQUIRE(d.modules[0].states == std::uint64_t{1} << 40);
  REQUIRE(d.merge_candidates.size() == 1);
  const StateCount& states = d.merge_candidates[0].states;
  CHECK_FALSE(states.exact());
  CHECK(states.log2() == Approx(80));
  CHECK(states.text() == "about 2^80.0");
}

TEST_CASE("merge: past the side limit, candidates are not looked for", "[merge]") {
  std::string spec =
      std::string(two_actions) + "sensor s[k : 257] : bool depends on s[k];\nreward = ";
  for (int k = 0; k < 257; ++k) {
    spec += (k > 0 ? " + " : "") + ("s[" + std::to_string(k) + "] * " + std::to_string(k + 1));
  }
  auto r = require_analysis(spec + ";\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.families.empty());
  REQUIRE(d.modules.size() == 257);
  CHECK(d.merge_candidates_skipped);
  CHECK(d.merge_candidates.empty());
  CHECK(d.merge_candidate_count == 0);
}

TEST_CASE("merge: past the candidate limit, the first are recorded and the rest counted",
          "[merge]") {
  // 46 goals that all see x by the paper's default: 46 * 45 / 2 = 1,035 pairs.
  std::string spec =
      std::string(two_actions) + "sensor g[46] : bool;\nsensor x : 0 .. 1;\nreward = ";
  for (int k = 0; k < 46; ++k) {
    spec += (k > 0 ? " + " : "") + ("g[" + std::to_string(k) + "]");
  }
  auto r = require_analysis(spec + ";\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.families.empty());
  REQUIRE(d.modules.size() == 46);
  CHECK_FALSE(d.merge_candidates_skipped);
  CHECK(d.merge_candidate_count == 1035);
  REQUIRE(d.merge_candidates.size() == merge_candidate_limit);
  CHECK(d.merge_candidates.front().modules == std::array<std::int32_t, 2>{0, 1});
  // In side order: 45 + 44 + ... + 9 = 999 pairs start at modules 0 .. 36.
  CHECK(d.merge_candidates.back().modules == std::array<std::int32_t, 2>{37, 38});
  CHECK(d.merge_candidates.back().reasons == Reasons{MergeReason::shared_sensors});
  CHECK(r.model.slot_names(d.merge_candidates.back().shared) == Names{"x"});
}
