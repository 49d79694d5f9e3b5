// `rewardc analyze` as a user runs it: golden text and JSON reports of the four examples,
// the DOT graph, output files written whole or not at all, the options and their errors.
//
// To regenerate the goldens after an intended change, run with REWARDC_UPDATE_GOLDEN=1 and
// review the diff of tests/cli/golden/.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/example_specs.hpp"
#include "tests/support/files.hpp"
#include "tests/support/golden.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::check_golden;
using rewardc::testing::read_file;
using rewardc::testing::relative;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::examples::gridworld;
using rewardc::testing::examples::sid;

namespace {

namespace fs = std::filesystem;

}  // namespace

TEST_CASE("analyze: golden text and JSON reports of the examples", "[analyze]") {
  // The warnings a spec's report comes with are part of what its user reads: the taxi's and
  // the key-and-door task's and the step-cost variants' constant step costs are reported, the
  // others have none.
  for (const char* name : {"gridworld", "sid", "sid_passing", "fruit", "taxi", "weighted_grid",
                           "key_door", "robot_battery", "gridworld_all", "sid_coupled",
                           "fruit_relabel", "gridworld_step_cost", "fruit_step_cost"}) {
    DYNAMIC_SECTION(name) {
      std::string spec = source_path(std::string("examples/") + name + ".rwd");
      auto text = run_rewardc({"analyze", spec});
      INFO(text.err);
      REQUIRE(text.exit_code == 0);
      const std::string base(name);
      if (base == "taxi" || base == "key_door" || base.ends_with("_step_cost")) {
        check_golden(relative(text.err), base + ".warnings.txt");
      } else {
        CHECK(text.err.empty());
      }
      check_golden(relative(text.out), std::string(name) + ".txt");
      auto json = run_rewardc({"analyze", spec, "--format", "json"});
      REQUIRE(json.exit_code == 0);
      check_golden(relative(json.out), std::string(name) + ".json");
    }
  }
}

TEST_CASE("analyze: golden reports of weighted and 2-D families", "[analyze]") {
  for (const char* path : {"tests/codegen/specs/families.rwd", "tests/cli/specs/grid_family.rwd"}) {
    DYNAMIC_SECTION(path) {
      std::string spec = source_path(path);
      std::string name = fs::path(path).stem().string();
      auto text = run_rewardc({"analyze", spec});
      INFO(text.err);
      REQUIRE(text.exit_code == 0);
      check_golden(relative(text.out), name + ".txt");
      auto json = run_rewardc({"analyze", spec, "--format", "json"});
      REQUIRE(json.exit_code == 0);
      check_golden(relative(json.out), name + ".json");
    }
  }
  auto grid =
      run_rewardc({"analyze", source_path("tests/cli/specs/grid_family.rwd"), "--format", "json"});
  auto j = nlohmann::json::parse(grid.out);
  REQUIRE(j["modules"].size() == 2);
  const auto& seen = j["modules"][0];
  CHECK(seen["name"] == "seen[r][c]");
  CHECK(seen["family_size"] == 20);
  CHECK(seen["binder"].is_null());
  CHECK(seen["binders"] ==
        nlohmann::json::parse(
            R"([{"name": "r", "lo": 0, "hi": 3}, {"name": "c", "lo": 0, "hi": 4}])"));
  CHECK(seen["member_ranges"].is_null());
  const auto& heat = j["modules"][1];
  CHECK(heat["reward_range"] == nlohmann::json::array({0, 2.5}));
  CHECK(heat["member_ranges"]["lowest"]["binders"] == "r = 1, c = 1");
  CHECK(heat["member_ranges"]["highest"]["binders"] == "r = 2, c = 3");
  CHECK(heat["member_ranges"]["highest"]["reward_range"] == nlohmann::json::array({0, 2.5}));
}

TEST_CASE("analyze: the JSON report's fields", "[analyze]") {
  auto grid = run_rewardc({"analyze", gridworld, "--format", "json"});
  REQUIRE(grid.exit_code == 0);
  auto j = nlohmann::json::parse(grid.out);
  CHECK(j["task"] == "gridworld");
  REQUIRE(j["modules"].size() == 1);
  const auto& family = j["modules"][0];
  CHECK(family["name"] == "visited[i]");
  CHECK(family["family_size"] == 10);
  CHECK(family["binder"]["name"] == "i");
  CHECK(family["binder"]["lo"] == 0);
  CHECK(family["binder"]["hi"] == 9);
  CHECK(family["reward_sensors"] == nlohmann::json::array({"visited[i]"}));
  CHECK(family["sensors"][0]["name"] == "x");
  CHECK(family["sensors"][0]["why"] == "depends");
  CHECK(family["sensors"][0]["chain"] == nlohmann::json::array({"visited[i]", "x"}));
  CHECK(family["states"] == 800);
  CHECK(family["reward_range"] == nlohmann::json::array({0, 0.1}));
  CHECK(family["achievement"] == true);
  CHECK(family["terms"][0]["line"] == 16);
  CHECK(family["terms"][0]["text"] == "visited[i] / N");
  CHECK(j["monolithic"]["states"] == 409600);
  CHECK(j["arbiter"]["recommended"] == "nearest_neighbor");
  CHECK(j["verification"]["method"] == "enumeration");
  CHECK(j["warnings"].empty());

  auto s = run_rewardc({"analyze", sid, "--format", "json"});
  auto js = nlohmann::json::parse(s.out);
  REQUIRE(js["modules"].size() == 3);
  CHECK(js["modules"][0]["states"] == 512);
  CHECK(js["modules"][1]["states"] == 19683);
  CHECK(js["modules"][2]["states"] == 16);
  CHECK(js["modules"][1]["reward_sensors"] == nlohmann::json::array({"obst[0][0]"}));
  CHECK(js["arbiter"]["recommended"] == "greatest_mass");
  CHECK(js["verification"]["method"] == "sampling");
  CHECK(js["verification"]["states"] == 100000);
}

TEST_CASE("analyze: the JSON report's merge candidates", "[analyze][merge]") {
  auto s = run_rewardc({"analyze", sid, "--format", "json", "--arbiter", "nearest_neighbor"});
  REQUIRE(s.exit_code == 0);
  auto js = nlohmann::json::parse(s.out);
  CHECK(js["merge_candidates_skipped"] == false);
  REQUIRE(js["merge_candidates"].size() == 3);
  const auto& road = js["merge_candidates"][0];
  CHECK(road["modules"] == nlohmann::json::array({"on_road", "obstacle"}));
  CHECK(road["within_family"] == false);
  CHECK(road["pairs"] == 1);
  CHECK(road["binder_values"] == nlohmann::json::array({nullptr, nullptr}));
  CHECK(road["reasons"] == nlohmann::json::array({"opposite_signs", "discarded"}));
  CHECK(road["shared_sensors"].empty());
  CHECK(road["discarded"] == nlohmann::json::array({"obstacle"}));
  REQUIRE(road["sensors"].size() == 18);
  CHECK(road["sensors"][0] == "road[-1][0]");
  CHECK(road["sensors"][17] == "obst[1][2]");
  CHECK(road["states"] == 10077696);
  CHECK(road["states_log2"].get<double>() == Approx(9 + 9 * std::log2(3.0)));
  CHECK(js["merge_candidates"][1]["modules"] == nlohmann::json::array({"on_road", "street_light"}));
  CHECK(js["merge_candidates"][1]["discarded"].empty());

  auto grid = run_rewardc({"analyze", gridworld, "--format", "json"});
  auto j = nlohmann::json::parse(grid.out);
  REQUIRE(j["merge_candidates"].size() == 1);
  const auto& goals = j["merge_candidates"][0];
  CHECK(goals["modules"] == nlohmann::json::array({"visited[i]", "visited[i]"}));
  CHECK(goals["within_family"] == true);
  CHECK(goals["pairs"] == 45);
  CHECK(goals["binder_values"] == nlohmann::json::array({0, 1}));
  CHECK(goals["reasons"] == nlohmann::json::array({"shared_sensors"}));
  CHECK(goals["shared_sensors"] == nlohmann::json::array({"x", "y"}));
  CHECK(goals["sensors"] == nlohmann::json::array({"x", "y", "visited[0]", "visited[1]"}));
  CHECK(goals["states"] == 1600);

  // A count past 64 bits is a string, as for the monolithic table.
  fs::path dir = fs::temp_directory_path() / "rewardc_analyze_merge";
  fs::create_directories(dir);
  fs::path spec = dir / "wide.rwd";
  std::ofstream(spec) << "task wide;\naction stay, go;\nsensor p[40] : bool depends on p;\n"
                         "sensor q[40] : bool depends on q;\nreward = p[0] - q[0];\n";
  auto wide = run_rewardc({"analyze", spec.string(), "--format", "json", "--max-states", "2^40"});
  INFO(wide.err);
  REQUIRE(wide.exit_code == 0);
  auto jw = nlohmann::json::parse(wide.out);
  REQUIRE(jw["merge_candidates"].size() == 1);
  CHECK(jw["merge_candidates"][0]["states"] == "about 2^80.0");
  CHECK(jw["merge_candidates"][0]["states_log2"].get<double>() == Approx(80));
  fs::remove_all(dir);
}

TEST_CASE("analyze: the text report's merge candidates", "[analyze][merge]") {
  auto nn = run_rewardc({"analyze", sid, "--arbiter", "nearest_neighbor"});
  REQUIRE(nn.exit_code == 0);
  CHECK_THAT(nn.out, Catch::Contains("\n  on_road + obstacle       10,077,696 states  opposite "
                                     "signs; nearest neighbor ignores obstacle\n"));
  // One line for a family however many members.
  auto big = run_rewardc({"analyze", gridworld, "-D", "N=20000"});
  CHECK_THAT(big.out, Catch::Contains("\n  two of the 20000 members of family visited[i]  1,600 "
                                      "states  shared sensors x, y\n"));

  fs::path dir = fs::temp_directory_path() / "rewardc_analyze_merge_text";
  fs::create_directories(dir);
  auto report = [&](const std::string& reward) {
    fs::path spec = dir / "t.rwd";
    std::ofstream(spec) << "task t;\naction stay, go;\nsensor a[k : 8] : 0 .. 2 depends on a[k];\n"
                        << "reward = " << reward << ";\n";
    auto r = run_rewardc({"analyze", spec.string()});
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return r.out;
  };
  // One module has nothing to merge with; two of one sign over their own sensors cannot pull
  // apart.
  CHECK_THAT(report("a[0]"), !Catch::Contains("merge candidates"));
  CHECK_THAT(report("a[0] + a[1]"),
             Catch::Contains("\nmerge candidates  none: no two modules have opposite signs or "
                             "share a sensor, and the arbiter ignores no module\n"));
  // Four goals against four penalties: 16 pairs, 12 shown.
  std::string many = report("a[0] + a[1] + a[2] + a[3] - a[4] - a[5] - a[6] - a[7]");
  CHECK_THAT(many, Catch::Contains("\n  a[0] + a[4]  9 states  opposite signs\n"));
  CHECK_THAT(many, Catch::Contains("\n  and 4 more (--format json lists them all)\n"));
  fs::remove_all(dir);
}

TEST_CASE("analyze: a family keeps the report short however many goals", "[analyze]") {
  auto big = run_rewardc({"analyze", gridworld, "-D", "N=20000", "--format", "json"});
  REQUIRE(big.exit_code == 0);
  auto j = nlohmann::json::parse(big.out);
  CHECK(j["modules"].size() == 1);
  CHECK(j["modules"][0]["family_size"] == 20000);
  CHECK(j["monolithic"]["states"].is_string());
  CHECK(j["monolithic"]["states_log2"].get<double>() == Approx(20008.6).epsilon(1e-4));
  auto text = run_rewardc({"analyze", gridworld, "-D", "N=20000"});
  auto small = run_rewardc({"analyze", gridworld, "-D", "N=10"});
  // As many lines as for 10 goals, and few: the family, the episode's end over all of
  // visited, the goals' payment, the merge candidates, each one line however many members.
  const auto lines = std::count(text.out.begin(), text.out.end(), '\n');
  CHECK(lines == std::count(small.out.begin(), small.out.end(), '\n'));
  CHECK(lines <= 21);
  CHECK_THAT(text.out, Catch::StartsWith("gridworld: 20000 modules (1 family) vs 1 monolithic"));
}

TEST_CASE("analyze: DOT graph of sensors and modules", "[analyze]") {
  auto dot = run_rewardc({"analyze", sid, "--format", "dot"});
  REQUIRE(dot.exit_code == 0);
  CHECK_THAT(dot.out, Catch::StartsWith("digraph \"sid\" {"));
  // The graph's label says how the episode ends, as the text's `episode` line does.
  CHECK_THAT(dot.out, Catch::Contains("\\nepisode: never ends ('terminates never')"));
  // A module's box names it, counts its states and quotes its terms.
  CHECK_THAT(dot.out, Catch::Contains("label=\"obstacle\\n19683 states\\nif obst[0][0] == large "
                                      "then -c_obst elif obst[0][0] == small then -c_obst / 2 "
                                      "else 0\""));
  CHECK_THAT(dot.out, Catch::Contains("label=\"road[0][0]\""));
  CHECK_THAT(dot.out, Catch::EndsWith("}\n"));
  // Every module node has an incoming edge, and every sensor node is used by an edge; each
  // pair of modules is a merge candidate.
  CHECK(std::count(dot.out.begin(), dot.out.end(), '>') == 9 + 9 + 2 + 3);
  CHECK_THAT(dot.out, Catch::Contains("  m0 -> m1 [dir=none, style=dashed, color=\"firebrick\", "
                                      "constraint=false, label=\"merge: 10,077,696 "
                                      "states\\nopposite signs\"];\n"));
  // Two members of a family: its box to itself.
  auto grid = run_rewardc({"analyze", gridworld, "--format", "dot"});
  CHECK_THAT(grid.out, Catch::Contains("  m0 -> m0 [dir=none, style=dashed, color=\"firebrick\", "
                                       "constraint=false, label=\"merge: 1,600 states\\nshared "
                                       "sensors x, y\"];\n"));
}

TEST_CASE("analyze: -o writes the whole report or nothing", "[analyze]") {
  fs::path dir = fs::temp_directory_path() / "rewardc_analyze_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::path out = dir / "report.json";
  auto ok = run_rewardc({"analyze", gridworld, "--format", "json", "-o", out.string()});
  REQUIRE(ok.exit_code == 0);
  CHECK(ok.out.empty());
  CHECK(nlohmann::json::parse(read_file(out))["task"] == "gridworld");

  // A failing analysis leaves an existing output as it was and no temporary behind.
  std::string before = read_file(out);
  auto refused = run_rewardc({"analyze", sid, "--max-states", "1000", "-o", out.string()});
  CHECK(refused.exit_code == 1);
  CHECK(read_file(out) == before);
  auto missing = run_rewardc({"analyze", gridworld, "-o", (dir / "no" / "such.txt").string()});
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.err, Catch::Contains("cannot create a file beside"));
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) {
    ++files;
  }
  CHECK(files == 1);
  fs::remove_all(dir);
}

TEST_CASE("analyze: options and their errors", "[analyze]") {
  auto chosen = run_rewardc({"analyze", sid, "--arbiter", "nearest_neighbor"});
  CHECK(chosen.exit_code == 0);
  CHECK_THAT(chosen.out, Catch::Contains("arbiter      nearest_neighbor (set by --arbiter; "
                                         "recommended: greatest_mass)"));
  auto bad_arbiter = run_rewardc({"analyze", sid, "--arbiter", "max"});
  CHECK(bad_arbiter.exit_code == 2);
  auto too_big = run_rewardc({"analyze", sid, "--max-states", "2^14"});
  CHECK(too_big.exit_code == 1);
  CHECK_THAT(too_big.err, Catch::Contains("error: the module of this term has 19,683 states, "
                                          "more than --max-states 16,384 allows"));
  CHECK_THAT(too_big.err, Catch::Contains("note: its state is obst (9 elements, 3 values each)"));
  for (const char* bad : {"0", "2^64", "lots", "2^", "-5"}) {
    auto r = run_rewardc({"analyze", sid, "--max-states", bad});
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("--max-states"));
  }
  auto format = run_rewardc({"analyze", sid, "--format", "yaml"});
  CHECK(format.exit_code == 2);
  auto stdin_spec = run_rewardc({"analyze", "-"}, read_file(gridworld));
  CHECK(stdin_spec.exit_code == 0);
  CHECK_THAT(stdin_spec.out, Catch::Contains("(<stdin>:16:28)"));
}
