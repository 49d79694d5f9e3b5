// `rewardc analyze` as a user runs it: golden text and JSON reports of the three examples,
// the DOT graph, output files written whole or not at all, the options and their errors.
//
// To regenerate the goldens after an intended change, run with REWARDC_UPDATE_GOLDEN=1 and
// review the diff of tests/cli/golden/.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::read_file;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;

namespace {

namespace fs = std::filesystem;

// Reports name the spec as given on the command line; goldens hold it relative to the tree.
std::string relative(std::string text) {
  const std::string prefix = source_path("");
  for (std::size_t at; (at = text.find(prefix)) != std::string::npos;) {
    text.erase(at, prefix.size());
  }
  return text;
}

void check_golden(const std::string& actual, const std::string& golden_name) {
  fs::path golden = source_path("tests/cli/golden/" + golden_name);
  const char* update = std::getenv("REWARDC_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(golden, std::ios::binary | std::ios::trunc) << actual;
  }
  REQUIRE(fs::exists(golden));
  CHECK(actual == read_file(golden));
}

const std::string gridworld = source_path("examples/gridworld.rwd");
const std::string sid = source_path("examples/sid.rwd");

}  // namespace

TEST_CASE("analyze: golden text and JSON reports of the examples", "[analyze]") {
  for (const char* name : {"gridworld", "sid", "fruit"}) {
    DYNAMIC_SECTION(name) {
      std::string spec = source_path(std::string("examples/") + name + ".rwd");
      auto text = run_rewardc({"analyze", spec});
      INFO(text.err);
      REQUIRE(text.exit_code == 0);
      CHECK(text.err.empty());
      check_golden(relative(text.out), std::string(name) + ".txt");
      auto json = run_rewardc({"analyze", spec, "--format", "json"});
      REQUIRE(json.exit_code == 0);
      check_golden(relative(json.out), std::string(name) + ".json");
    }
  }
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
  CHECK(family["terms"][0]["line"] == 13);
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

TEST_CASE("analyze: a family keeps the report short however many goals", "[analyze]") {
  auto big = run_rewardc({"analyze", gridworld, "-D", "N=20000", "--format", "json"});
  REQUIRE(big.exit_code == 0);
  auto j = nlohmann::json::parse(big.out);
  CHECK(j["modules"].size() == 1);
  CHECK(j["modules"][0]["family_size"] == 20000);
  CHECK(j["monolithic"]["states"].is_string());
  CHECK(j["monolithic"]["states_log2"].get<double>() == Approx(20008.6).epsilon(1e-4));
  auto text = run_rewardc({"analyze", gridworld, "-D", "N=20000"});
  CHECK(std::count(text.out.begin(), text.out.end(), '\n') < 20);
  CHECK_THAT(text.out, Catch::StartsWith("gridworld: 20000 modules (1 family) vs 1 monolithic"));
}

TEST_CASE("analyze: DOT graph of sensors and modules", "[analyze]") {
  auto dot = run_rewardc({"analyze", sid, "--format", "dot"});
  REQUIRE(dot.exit_code == 0);
  CHECK_THAT(dot.out, Catch::StartsWith("digraph \"sid\" {"));
  // A module's box names it, counts its states and quotes its terms.
  CHECK_THAT(dot.out, Catch::Contains("label=\"obstacle\\n19683 states\\nif obst[0][0] == large "
                                      "then -c_obst elif obst[0][0] == small then -c_obst / 2 "
                                      "else 0\""));
  CHECK_THAT(dot.out, Catch::Contains("label=\"road[0][0]\""));
  CHECK_THAT(dot.out, Catch::EndsWith("}\n"));
  // Every module node has an incoming edge, and every sensor node is used by an edge.
  CHECK(std::count(dot.out.begin(), dot.out.end(), '>') == 9 + 9 + 2);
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
  CHECK_THAT(stdin_spec.out, Catch::Contains("(<stdin>:13:28)"));
}
