// `rewardc analyze --approximate` as a user runs it: golden text and JSON reports of the two
// examples that the exact analysis cannot split (equation 6's grid world and SID with one
// coupled term), and the DOT graph's fitted boxes. The goldens' values are checked by hand in
// docs/approximate.md's terms: 1/512 per goal, SID's main effects.
//
// To regenerate the goldens after an intended change, run with REWARDC_UPDATE_GOLDEN=1 and
// review the diff of tests/cli/golden/.
#include <string>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/golden.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::check_golden;
using rewardc::testing::relative;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;

TEST_CASE("analyze --approximate: golden text and JSON reports of the examples",
          "[analyze][approximate]") {
  for (const char* name : {"gridworld_all", "sid_coupled"}) {
    DYNAMIC_SECTION(name) {
      std::string spec = source_path(std::string("examples/") + name + ".rwd");
      auto text = run_rewardc({"analyze", spec, "--approximate"});
      INFO(text.err);
      REQUIRE(text.exit_code == 0);
      CHECK(text.err.empty());
      check_golden(relative(text.out), std::string(name) + ".approximate.txt");
      auto json = run_rewardc({"analyze", spec, "--approximate", "--format", "json"});
      REQUIRE(json.exit_code == 0);
      check_golden(relative(json.out), std::string(name) + ".approximate.json");
    }
  }
}

TEST_CASE("analyze --approximate: equation 6's fit as computed by hand", "[analyze][approximate]") {
  auto json = run_rewardc(
      {"analyze", source_path("examples/gridworld_all.rwd"), "--approximate", "--format", "json"});
  REQUIRE(json.exit_code == 0);
  auto j = nlohmann::json::parse(json.out);
  const auto& a = j["approximation"];
  CHECK(a["proved"] == false);
  REQUIRE(a["splits"].size() == 1);
  const auto& s = a["splits"][0];
  // Each goal's main effect over the 1,024 states: 2^-9; the constant 2^-10 - 10 * 2^-10.
  REQUIRE(s["parts"].size() == 10);
  for (const auto& part : s["parts"]) {
    CHECK(part["values"] == nlohmann::json::array({0.0, 1.0 / 512}));
  }
  CHECK(s["constant"] == -9.0 / 1024);
  // Largest at every goal reached: 1 - (-9/1024 + 10/512) = 1013/1024; never zero, since no
  // count of goals k makes -9/1024 + k/512 zero.
  CHECK(s["residual"]["max_abs"] == 1013.0 / 1024);
  CHECK(s["residual"]["nonzero"] == 1024);
  CHECK(s["exact_states"] == 409600);
  CHECK(s["split_states"] == 8000);
  CHECK(s["saved_states"] == 401600);
  // The fit's constant is the split's, not the offset the agent pays (docs/approximate.md).
  CHECK(j["constant_offset"] == 0);
  for (const auto& m : j["modules"]) {
    CHECK(m["fitted"] == true);
    CHECK(m["split"]["method"] == "approximate");
    CHECK(m["terms"].empty());
  }
  CHECK(j["verification"]["method"] == "fitted_tables");
  CHECK(j["proof"].get<std::string>().rfind("approximate decomposition: not proved", 0) == 0);
}

TEST_CASE("analyze --approximate: the DOT graph dashes the fitted modules in a cluster per split",
          "[analyze][approximate]") {
  auto dot = run_rewardc(
      {"analyze", source_path("examples/sid_coupled.rwd"), "--approximate", "--format", "dot"});
  REQUIRE(dot.exit_code == 0);
  CHECK_THAT(dot.out, Catch::Contains("  m0 [shape=box, style=dashed, label=\"on_road\\n512 "
                                      "states\\nfitted (approximate)\"];\n"));
  CHECK_THAT(dot.out, Catch::Contains("  m1 [shape=box, style=dashed, label=\"obstacle\\n19683 "
                                      "states\\nfitted (approximate)\"];\n"));
  // SID's main effects leave 5/6 or 5/3 everywhere: RMS sqrt((4 * 25/36 + 2 * 25/9) / 6).
  CHECK_THAT(dot.out, Catch::Contains("  subgraph cluster_split0 {\n    style=dashed;\n    "
                                      "label=\"approximate split of road[0][0], obst[0][0]\\n"
                                      "residual up to 1.67, RMS 1.18\";\n    m0;\n    m1;\n  }\n"));
  CHECK_THAT(dot.out, Catch::Contains("label=\"approximate decomposition: not proved:"));
  CHECK(dot.out.find("cluster_split1") == std::string::npos);  // street_light: not applied
}

TEST_CASE("analyze --approximate: a sampled fit's residual is never worded as a bound") {
  // The needle: 1000 at one point of 2,500,000, which the 131,072 sampled states miss.
  // The report said "by up to 0" in the summary, the proof and the split lines; at the needle
  // the error is 1000.
  const std::string spec =
      "task apxneedle;\n"
      "sensor x : 0 .. 499 depends on x;\n"
      "sensor y : 0 .. 499 depends on y;\n"
      "sensor z : 0 .. 9 depends on z;\n"
      "action go;\n"
      "reward = x / 499 + y / 499 + z + (if x == 123 and y == 321 and z == 7 then 1000 else 0);\n";
  CommandResult text = run_rewardc({"analyze", "-", "--approximate"}, spec);
  INFO(text.err);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, !Catch::Contains("by up to") && !Catch::Contains("residual up to"));
  CHECK_THAT(text.out, Catch::Contains("by at most 0 on the states sampled to fit it, and by an "
                                       "unknown amount on the others (not a bound)"));
  CHECK_THAT(text.out, Catch::Contains("up to a residual of 0 on the 131,072 states sampled, "
                                       "unknown on the others"));
  CHECK_THAT(text.out, Catch::Contains("residual  on the sampled states only: largest 0"));
  CommandResult json = run_rewardc({"analyze", "-", "--approximate", "--format", "json"}, spec);
  REQUIRE(json.exit_code == 0);
  const nlohmann::json j = nlohmann::json::parse(json.out);
  CHECK(j["approximation"]["max_abs_sampled"] == true);
  CommandResult header = run_rewardc({"compile", "-", "--approximate", "-o", "-"}, spec);
  REQUIRE(header.exit_code == 0);
  CHECK_THAT(header.out, Catch::Contains("by at most 0 on the states sampled") &&
                             Catch::Contains("inline constexpr double fit_constant"));
}
