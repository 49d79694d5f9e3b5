// `rewardc explain` as a user runs it: a checkpoint trained by `rewardc run` taken apart in one
// state, the greedy action it reports checked against the runtime's own agent.greedy on the
// same checkpoint, and every bad input.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/modular_agent.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/example_specs.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::CommandResult;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::TempDir;
using rewardc::testing::examples::gridworld;
using rewardc::testing::examples::sid;

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> grid_actions = {"up", "down", "left", "right"};

// Trained once per test process: the small grid world (2 goals on 5 x 5) and SID.
const TempDir& dir() {
  static const TempDir d;
  return d;
}

std::string trained(const std::string& name, const std::vector<std::string>& run_args) {
  const std::string path = dir().file(name);
  if (!fs::exists(path)) {
    std::vector<std::string> args = run_args;
    args.insert(args.end(), {"--eval-episodes", "0", "--save", path});
    CommandResult r = run_rewardc(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
  }
  return path;
}

std::string grid_checkpoint() {
  return trained("grid.ckpt", {"run", gridworld, "--env", "gridworld", "-D", "N=2", "-D", "SIZE=5",
                               "--steps", "5000"});
}

std::string sid_checkpoint() {
  return trained("sid.ckpt", {"run", sid, "--env", "sid", "--steps", "5000"});
}

std::vector<std::string> grid_explain(std::vector<std::string> more) {
  std::vector<std::string> args{"explain", gridworld, "-D", "N=2", "-D", "SIZE=5"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::vector<std::string> grid_state(int x, int y, bool v0, bool v1) {
  return {"--set", "x=" + std::to_string(x),
          "--set", "y=" + std::to_string(y),
          "--set", std::string("visited[0]=") + (v0 ? "true" : "false"),
          "--set", std::string("visited[1]=") + (v1 ? "1" : "0")};
}

nlohmann::json explain_json(std::vector<std::string> args) {
  args.insert(args.end(), {"--format", "json"});
  CommandResult r = run_rewardc(args);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

// The runtime's own answer: the dynamic agent of the spec (the grid world with N = 2, SIZE =
// 5), loaded from the checkpoint, asked for its greedy action in obs under `arbiter`.
std::string runtime_greedy(const std::string& spec_text, const std::string& checkpoint,
                           rewardc::ArbiterKind arbiter, const std::vector<std::int32_t>& obs,
                           const std::vector<std::string>& actions) {
  auto r = require_analysis(spec_text);
  rewardc::AgentConfig config;
  config.arbiter = arbiter;
  rewardc::ModularAgent<rewardc::analyzer::DynamicModules> agent(
      rewardc::analyzer::DynamicModules(r.model, *r.decomposition),
      rewardc::analyzer::observation_layout(r.model), config);
  rewardc::load_checkpoint(agent, checkpoint,
                           rewardc::analyzer::fingerprint(r.model, *r.decomposition));
  return actions.at(static_cast<std::size_t>(agent.greedy(obs)));
}

std::string small_grid_text() {
  std::string text = read_source_file("examples/gridworld_latched.rwd");
  for (const auto& [from, to] :
       {std::pair<std::string, std::string>{"const N = 10;", "const N = 2;"},
        {"const SIZE = 20;", "const SIZE = 5;"}}) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  }
  return text;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) {
    ++n;
  }
  return n;
}

// A bar line `  NAME  VALUE  BAR|BAR`: a negative value's bar is left of the axis, a
// positive value's right of it. Returns whether the line is a bar line at all.
bool check_bar_line(const std::string& line) {
  const auto axis = line.find('|');
  if (axis == std::string::npos || line.rfind("  ", 0) != 0) {
    return false;
  }
  std::istringstream in(line.substr(0, axis));
  std::string name;
  double value = 0;
  in >> name >> value;
  if (!in) {
    return false;
  }
  const std::string left = line.substr(0, axis);
  const std::string right = line.substr(axis + 1);
  INFO(line);
  if (value < 0) {
    CHECK(right.empty());
  } else {
    CHECK(left.find('#') == std::string::npos);
    CHECK(right.find_first_not_of('#') == std::string::npos);
  }
  return true;
}

}  // namespace

TEST_CASE("explain: a trained grid world in one state, JSON", "[explain]") {
  const std::string checkpoint = grid_checkpoint();
  const std::string spec_text = small_grid_text();
  for (const auto& [arbiter, kind] :
       {std::pair<std::string, rewardc::ArbiterKind>{"nearest_neighbor",
                                                     rewardc::ArbiterKind::nearest_neighbor},
        {"greatest_mass", rewardc::ArbiterKind::greatest_mass},
        {"min_worst_loss", rewardc::ArbiterKind::min_worst_loss}}) {
    for (const auto& [x, y] : {std::pair{2, 3}, std::pair{0, 0}, std::pair{4, 1}}) {
      DYNAMIC_SECTION(arbiter << " at " << x << ", " << y) {
        auto args = grid_explain(grid_state(x, y, false, false));
        args.insert(args.end(), {"--load", checkpoint, "--arbiter", arbiter});
        const nlohmann::json j = explain_json(args);
        CHECK(j["task"] == "gridworld");
        CHECK(j["agent_steps"] == 5000);
        CHECK(j["arbiter"] == arbiter);
        CHECK(j["arbiter_recommended"] == (arbiter == "nearest_neighbor"));
        CHECK(j["actions"] == grid_actions);
        CHECK(j["state"] ==
              nlohmann::json{{"x", x}, {"y", y}, {"visited[0]", false}, {"visited[1]", false}});
        REQUIRE(j["modules"].size() == 2);
        for (int k = 0; k < 2; ++k) {
          const auto& m = j["modules"][static_cast<std::size_t>(k)];
          CHECK(m["kind"] == "module");
          CHECK(m["name"] == "visited[" + std::to_string(k) + "]");
          CHECK(m["family"]["name"] == "visited[i]");
          CHECK(m["family"]["value"] == k);
          CHECK(m["family"]["binders"] ==
                nlohmann::json::array({nlohmann::json{{"name", "i"}, {"value", k}}}));
          CHECK(m["votes"] == true);
          CHECK(m["silent_because"].is_null());
          CHECK(m["q"].size() == 4);
        }
        const auto& scores = j["combination"]["scores"];
        REQUIRE(scores.size() == 4);
        for (std::size_t a = 0; a < 4; ++a) {
          const double q0 = j["modules"][0]["q"][a];
          const double q1 = j["modules"][1]["q"][a];
          const double s = scores[a];
          if (arbiter == "nearest_neighbor") {
            CHECK(s == std::max(q0, q1));
          } else if (arbiter == "greatest_mass") {
            CHECK(s == q0 + q1);
          } else {
            CHECK(s <= 0);
          }
        }
        // The runtime's greedy choice on the same checkpoint: the one action reported, or
        // one of a reported tie (which the agent breaks at random).
        const std::vector<std::int32_t> obs{x, y, 0, 0};
        const std::string expected = runtime_greedy(spec_text, checkpoint, kind, obs, grid_actions);
        const auto& best = j["greedy"]["actions"];
        CHECK(j["greedy"]["tie"] == (best.size() > 1));
        CHECK(std::find(best.begin(), best.end(), expected) != best.end());
        if (!j["greedy"]["tie"]) {
          CHECK(best[0] == expected);
        }
        if (arbiter == "nearest_neighbor") {
          REQUIRE(j["greedy"]["decided_by"].size() == best.size());
          const auto& decided = j["greedy"]["decided_by"][0];
          CHECK(decided["action"] == best[0]);
          CHECK(decided["modules"].size() >= 1);
        } else {
          CHECK(j["greedy"]["decided_by"].is_null());
        }
      }
    }
  }
  // The start of the small world is learned after 5000 steps: no tie there.
  const nlohmann::json start = explain_json([&] {
    auto args = grid_explain(grid_state(2, 3, false, false));
    args.insert(args.end(), {"--load", checkpoint});
    return args;
  }());
  CHECK(start["greedy"]["tie"] == false);
}

TEST_CASE("explain: achieved modules do not vote; with none voting every action ties",
          "[explain]") {
  const std::string checkpoint = grid_checkpoint();
  auto args = grid_explain(grid_state(2, 3, true, false));
  args.insert(args.end(), {"--load", checkpoint});
  const nlohmann::json one = explain_json(args);
  CHECK(one["modules"][0]["votes"] == false);
  CHECK(one["modules"][0]["silent_because"] == "achieved: visited[0] is true");
  CHECK(one["modules"][1]["votes"] == true);
  // Nearest neighbor over the one voting module: its values are the scores.
  CHECK(one["combination"]["scores"] == one["modules"][1]["q"]);
  const std::string expected =
      runtime_greedy(small_grid_text(), checkpoint, rewardc::ArbiterKind::nearest_neighbor,
                     {2, 3, 1, 0}, grid_actions);
  if (!one["greedy"]["tie"]) {
    CHECK(one["greedy"]["actions"][0] == expected);
    CHECK(one["greedy"]["decided_by"][0]["modules"] == nlohmann::json{"visited[1]"});
  }

  args = grid_explain(grid_state(2, 3, true, true));
  args.insert(args.end(), {"--load", checkpoint});
  const nlohmann::json none = explain_json(args);
  CHECK(none["combination"]["scores"] == nlohmann::json{0.0, 0.0, 0.0, 0.0});
  CHECK(none["greedy"]["tie"] == true);
  CHECK(none["greedy"]["actions"] == grid_actions);
  CHECK(none["greedy"]["decided_by"] == nlohmann::json::array());
  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("modules   0 of 2 vote"));
  CHECK_THAT(text.out, Catch::Contains("no module votes, so every action scores 0"));
  CHECK_THAT(text.out,
             Catch::Contains("greedy    a tie between up, down, left, right: the agent draws one "
                             "of them at random\n"));
}

TEST_CASE("explain: the text form has the same content, bars on one axis", "[explain]") {
  const std::string checkpoint = grid_checkpoint();
  for (const std::string arbiter : {"nearest_neighbor", "min_worst_loss"}) {
    DYNAMIC_SECTION(arbiter) {
      auto args = grid_explain(grid_state(2, 3, false, false));
      args.insert(args.end(), {"--load", checkpoint, "--arbiter", arbiter});
      CommandResult r = run_rewardc(args);
      INFO(r.err);
      REQUIRE(r.exit_code == 0);
      CHECK(r.err.empty());
      const nlohmann::json j = explain_json(args);
      CHECK(r.out.rfind(
                "gridworld: checkpoint " + checkpoint + " (5000 agent steps), arbiter " + arbiter,
                0) == 0);
      CHECK_THAT(r.out, Catch::Contains("state     x=2 y=3 visited[0]=false visited[1]=false\n"));
      CHECK_THAT(r.out, Catch::Contains("modules   2 of 2 vote"));
      CHECK(occurrences(r.out, "\nmodule ") == 2);
      CHECK_THAT(r.out, Catch::Contains("\nmodule visited[0] (family visited[i], i = 0): votes\n"));
      CHECK_THAT(r.out, Catch::Contains("\nmodule visited[1] (family visited[i], i = 1): votes\n"));
      CHECK_THAT(r.out, Catch::Contains("\n" + arbiter + ": "));
      // Each action has a bar per module and one for the combination.
      std::istringstream lines(r.out);
      std::string line;
      std::size_t bars = 0;
      bool negative = false;
      while (std::getline(lines, line)) {
        if (check_bar_line(line)) {
          ++bars;
          negative = negative || line.find("#|") != std::string::npos;
        }
      }
      CHECK(bars == 3 * grid_actions.size());
      for (const std::string& a : grid_actions) {
        CHECK(occurrences(r.out, "\n  " + a + " ") == 3);
      }
      if (arbiter == "min_worst_loss") {
        // Its scores are minus losses: some action costs a module something here.
        CHECK(negative);
      }
      if (j["greedy"]["tie"] == false) {
        CHECK_THAT(r.out, Catch::Contains("\ngreedy    " +
                                          j["greedy"]["actions"][0].get<std::string>() + "\n"));
      }
      if (arbiter == "nearest_neighbor") {
        CHECK_THAT(r.out, Catch::Contains("\ndecided   "));
      } else {
        CHECK_THAT(r.out, !Catch::Contains("decided"));
      }
    }
  }
}

TEST_CASE("explain: SID, enumerations by member name, greatest mass by default", "[explain]") {
  const std::string checkpoint = sid_checkpoint();
  const std::vector<std::string> state{"--set", "road=true",    "--set", "road[0][0]=false",
                                       "--set", "obst=none",    "--set", "obst[1][1]=large",
                                       "--set", "light=yellow", "--set", "light_dist=0"};
  std::vector<std::string> args{"explain", sid, "--load", checkpoint};
  args.insert(args.end(), state.begin(), state.end());
  const nlohmann::json j = explain_json(args);
  CHECK(j["arbiter"] == "greatest_mass");
  CHECK(j["arbiter_recommended"] == true);
  CHECK(j["actions"] ==
        nlohmann::json{"stay", "forward", "turn_left", "turn_right", "jump_left", "jump_right"});
  CHECK(j["state"]["obst[1][1]"] == "large");
  CHECK(j["state"]["light"] == "yellow");
  CHECK(j["state"]["road[0][0]"] == false);
  REQUIRE(j["modules"].size() == 3);
  CHECK(j["modules"][0]["name"] == "on_road");
  CHECK(j["modules"][1]["name"] == "obstacle");
  CHECK(j["modules"][2]["name"] == "street_light");
  CHECK(j["modules"][1]["family"].is_null());
  std::vector<std::int32_t> obs(20, 0);
  for (int s = 0; s < 9; ++s) {
    obs[static_cast<std::size_t>(s)] = 1;  // road
  }
  obs[3] = 0;      // road[0][0]
  obs[9 + 7] = 2;  // obst[1][1] = large
  obs[18] = 2;     // light = yellow
  obs[19] = 0;
  const std::string expected = runtime_greedy(read_source_file("examples/sid.rwd"), checkpoint,
                                              rewardc::ArbiterKind::greatest_mass, obs,
                                              j["actions"].get<std::vector<std::string>>());
  const auto& best = j["greedy"]["actions"];
  CHECK(std::find(best.begin(), best.end(), expected) != best.end());
  if (!j["greedy"]["tie"]) {
    CHECK(best[0] == expected);
  }
}

TEST_CASE("explain: every bad input is one line and the right status", "[explain]") {
  const std::string checkpoint = grid_checkpoint();
  const std::vector<std::string> full = grid_state(2, 3, false, false);
  auto with = [&](std::vector<std::string> more) {
    auto args = grid_explain(full);
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  struct Case {
    std::vector<std::string> args;
    int status;
    std::string message;
  };
  const std::vector<Case> cases = {
      {grid_explain(full), 2, "rewardc: error: explain needs --load: the checkpoint to explain (rewardc run --save)\n"},
      {grid_explain({"--load", checkpoint, "--set", "x=2", "--set", "visited[1]=true"}), 2,
       "rewardc: error: missing --set for explain: y, visited[0]; explain needs every sensor's "
       "value\n"},
      {grid_explain({"--load", checkpoint, "--set", "x=2"}), 2,
       "rewardc: error: missing --set for explain: y, visited (all 2 elements); explain needs "
       "every sensor's value\n"},
      // A long list stays one line: the first eight, then a count.
      {{"explain", gridworld, "--load", checkpoint, "--set", "x=1", "--set", "y=1", "--set",
        "visited[0]=true"},
       2,
       "rewardc: error: missing --set for explain: visited[1], visited[2], visited[3], "
       "visited[4], visited[5], visited[6], visited[7], visited[8] and 1 more; explain needs "
       "every sensor's value\n"},
      {with({"--load", checkpoint, "--set", "speed=3"}), 2,
       "rewardc: error: --set speed=3: unknown sensor 'speed'; the sensors are x, y, visited\n"},
      {with({"--load", checkpoint, "--set", "visted[0]=true"}), 2,
       "rewardc: error: --set visted[0]=true: unknown sensor 'visted'; did you mean 'visited'?\n"},
      {with({"--load", checkpoint, "--set", "y=5"}), 2,
       "rewardc: error: --set y=5: 'y' takes an integer in 0 .. 4\n"},
      {with({"--load", checkpoint, "--set", "visited[0]=maybe"}), 2,
       "rewardc: error: --set visited[0]=maybe: 'visited' takes true or false\n"},
      {with({"--load", checkpoint, "--set", "visited[2]=true"}), 2,
       "rewardc: error: --set visited[2]=true: 'visited' is indexed [0 .. 1]\n"},
      {with({"--load", checkpoint, "--format", "jsn"}), 2,
       "rewardc: error: --format jsn: expected text or json; did you mean 'json'?\n"},
      {with({"--load", checkpoint, "--arbiter", "nearest"}), 2,
       "rewardc: error: --arbiter nearest: expected nearest_neighbor, greatest_mass or "
       "min_worst_loss\n"},
      {with({"--load", dir().file("missing.ckpt")}), 1,
       "rewardc: error: checkpoint '" + dir().file("missing.ckpt") +
           "': cannot open: No such file or directory\n"},
  };
  for (const Case& c : cases) {
    CommandResult r = run_rewardc(c.args);
    INFO(r.err);
    CHECK(r.exit_code == c.status);
    CHECK(r.err == c.message);
    CHECK(r.out.empty());
  }

  SECTION("a checkpoint of another spec is refused as run refuses it") {
    // The same spec with three goals: another fingerprint.
    std::vector<std::string> args{"explain", gridworld, "-D",       "N=3",          "-D",
                                  "SIZE=5",  "--load",  checkpoint, "--set",        "x=1",
                                  "--set",   "y=1",     "--set",    "visited=false"};
    CommandResult r = run_rewardc(args);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("rewardc: error: checkpoint '" + checkpoint +
                                        "': written for another spec (fingerprint "));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    CHECK(r.out.empty());
    // run's own words for the same checkpoint.
    CommandResult run = run_rewardc({"run", gridworld, "--env", "gridworld", "-D", "N=3", "-D",
                                     "SIZE=5", "--load", checkpoint, "--steps", "1"});
    CHECK(run.exit_code == 1);
    CHECK(run.err == r.err);
  }
  SECTION("a file that is not a checkpoint") {
    const std::string bogus = dir().file("bogus.ckpt");
    { std::ofstream(bogus) << "not a checkpoint"; }
    CommandResult r = run_rewardc(with({"--load", bogus}));
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::StartsWith("rewardc: error: checkpoint '" + bogus +
                                        "': truncated: 16 bytes"));
    CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
  }
  SECTION("a spec with errors") {
    CommandResult r = run_rewardc({"explain", "-", "--load", checkpoint, "--set", "x=1"},
                                  "task t;\nsensor x : 0 .. 3;\naction go;\nreward = y;\n");
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("<stdin>:4:10: error: unknown"));
    CHECK(r.out.empty());
  }
}

TEST_CASE("explain: docs/merging.md quotes what the command prints", "[explain]") {
  // The document's session: 20000 steps on the small grid world, then one state.
  const std::string checkpoint = trained("doc.ckpt", {"run", gridworld, "--env", "gridworld", "-D",
                                                      "N=2", "-D", "SIZE=5", "--steps", "20000"});
  auto args = grid_explain(
      {"--load", checkpoint, "--set", "x=2", "--set", "y=3", "--set", "visited=false"});
  CommandResult r = run_rewardc(args);
  REQUIRE(r.exit_code == 0);
  const std::string doc = read_source_file("docs/merging.md");
  // The first line names the checkpoint's path, which differs here.
  const std::string first = r.out.substr(0, r.out.find('\n') + 1);
  CHECK(first == "gridworld: checkpoint " + checkpoint +
                     " (20000 agent steps), arbiter nearest_neighbor (recommended)\n");
  CHECK_THAT(doc, Catch::Contains(r.out.substr(first.size())));
  args.insert(args.end(), {"--arbiter", "min_worst_loss"});
  r = run_rewardc(args);
  REQUIRE(r.exit_code == 0);
  CHECK_THAT(doc, Catch::Contains(r.out.substr(r.out.find("min_worst_loss: "))));
}

TEST_CASE("explain: a merged module votes instead of its constituents where it is active",
          "[explain]") {
  const std::string checkpoint =
      trained("merged.ckpt",
              {"run", gridworld, "--env", "gridworld", "-D", "N=2", "-D", "SIZE=5", "--arbiter",
               "greatest_mass", "--steps", "20000", "--merge", "auto", "--warmup", "1000"});
  // The runtime's agent, merging, finds the states where the merged module is active.
  auto r = require_analysis(small_grid_text());
  rewardc::AgentConfig config;
  config.arbiter = rewardc::ArbiterKind::greatest_mass;
  config.arbitration.enabled = true;
  config.merge.enabled = true;
  rewardc::ModularAgent<rewardc::analyzer::DynamicModules> agent(
      rewardc::analyzer::DynamicModules(r.model, *r.decomposition),
      rewardc::analyzer::observation_layout(r.model), config);
  rewardc::load_checkpoint(agent, checkpoint,
                           rewardc::analyzer::fingerprint(r.model, *r.decomposition));
  REQUIRE(agent.merged_modules().size() == 1);
  int active = 0;
  int inactive = 0;
  for (int x = 0; x < 5; ++x) {
    for (int y = 0; y < 5; ++y) {
      const std::vector<std::int32_t> obs{x, y, 0, 0};
      const bool votes = agent.merged_q_values(0, obs) != nullptr;
      if ((votes && active == 2) || (!votes && inactive == 1)) {
        continue;
      }
      (votes ? active : inactive) += 1;
      INFO("x " << x << ", y " << y);
      const nlohmann::json j = explain_json(grid_explain(
          {"--load", checkpoint, "--arbiter", "greatest_mass", "--set", "x=" + std::to_string(x),
           "--set", "y=" + std::to_string(y), "--set", "visited[0]=0", "--set", "visited[1]=0"}));
      const nlohmann::json& voices = j["modules"];
      REQUIRE(voices.size() == 3);
      CHECK(voices[2]["kind"] == "merged module");
      CHECK(voices[2]["name"] == "visited[0] + visited[1]");
      CHECK(voices[2]["votes"] == votes);
      for (int k = 0; k < 2; ++k) {
        CHECK(voices[k]["votes"] == !votes);
        if (votes) {
          CHECK(voices[k]["silent_because"] ==
                "merged module visited[0] + visited[1] votes for it");
        }
      }
      if (votes) {
        const float* row = agent.merged_q_values(0, obs);
        for (std::size_t a = 0; a < 4; ++a) {
          CHECK(voices[2]["q"][a].get<double>() == double(row[a]));
          // Greatest mass over the one voice: its own values.
          CHECK(j["combination"]["scores"][a].get<double>() == double(row[a]));
        }
      }
      const std::string expected = grid_actions.at(static_cast<std::size_t>(agent.greedy(obs)));
      if (j["greedy"]["tie"] == false) {
        CHECK(j["greedy"]["actions"][0] == expected);
      }
    }
  }
  CHECK(active > 0);
  CHECK(inactive > 0);
}

TEST_CASE("explain --approximate: an approximate agent's checkpoint, its fitted modules",
          "[explain][approximate]") {
  // Equation 6 over 3 goals: one module exactly, three fitted achievements approximately.
  const std::string spec = source_path("examples/gridworld_all.rwd");
  const std::string checkpoint =
      trained("approximate.ckpt",
              {"run", spec, "--env", "gridworld", "-D", "N=3", "--approximate", "--steps", "3000"});
  std::vector<std::string> args{"explain", spec,  "-D",    "N=3", "--load", checkpoint,
                                "--set",   "x=1", "--set", "y=2", "--set",  "visited=false"};
  // Analyzed exactly, the agent is another one: run's fingerprint refusal, with the hint the
  // checkpoint's record gives.
  CommandResult exact = run_rewardc(args);
  CHECK(exact.exit_code == 1);
  CHECK(exact.err.find("another spec") != std::string::npos);
  CHECK_THAT(exact.err, Catch::EndsWith("); it was trained on the approximate decomposition: load "
                                        "it with --approximate\n"));
  args.push_back("--approximate");
  const nlohmann::json j = explain_json(args);
  CHECK(j["approximate"] == true);
  CHECK(j["agent_steps"] == 3000);
  REQUIRE(j["modules"].size() == 3);
  for (const auto& m : j["modules"]) {
    CHECK(m["votes"] == true);
    CHECK(m["q"].size() == 4);
  }
  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK(text.out.find("approximate decomposition: fitted modules' values, never proved") !=
        std::string::npos);
  // An exact agent says so, and a fit weight needs --approximate, as for analyze and run.
  CHECK(explain_json(grid_explain({"--load", grid_checkpoint(), "--set", "x=0", "--set", "y=0",
                                   "--set", "visited=false"}))["approximate"] == false);
  args.pop_back();
  args.insert(args.end(), {"--fit-weight", "2:x=1"});
  CommandResult usage = run_rewardc(args);
  CHECK(usage.exit_code == 2);
  CHECK(usage.err == "rewardc: error: --fit-weight needs --approximate\n");
}

namespace {

// `checkpoint` as a build before the training record wrote it: format version 3, the last 96
// bytes (version 5's record) cut and the header made anew.
std::string as_version_3(const std::string& checkpoint, const std::string& name) {
  std::ifstream in(checkpoint, std::ios::binary);
  std::vector<char> data{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  REQUIRE(data.size() > 32 + 96);
  data.resize(data.size() - 96);
  rewardc::checkpoint_detail::Fnv1a hash;
  hash.add(reinterpret_cast<const unsigned char*>(data.data()) + 32, data.size() - 32);
  auto put = [&](std::size_t at, std::uint64_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) {
      data[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
    }
  };
  put(8, 3, 4);
  put(16, data.size() - 32, 8);
  put(24, hash.hash, 8);
  const std::string path = dir().file(name);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(data.data(), static_cast<std::streamsize>(data.size()));
  return path;
}

}  // namespace

TEST_CASE("explain: the arbiter the checkpoint records, unless --arbiter says otherwise",
          "[explain]") {
  // SID recommends greatest mass; this agent was trained with nearest neighbor, and replayed.
  const std::string checkpoint =
      trained("sid_nearest.ckpt", {"run", sid, "--env", "sid", "--steps", "3000", "--arbiter",
                                   "nearest_neighbor", "--gamma", "0.8", "--replay", "2"});
  std::vector<std::string> args{"explain", sid,           "--load", checkpoint,
                                "--set",   "road=true",   "--set",  "obst=none",
                                "--set",   "light=green", "--set",  "light_dist=1"};
  const nlohmann::json j = explain_json(args);
  CHECK(j["arbiter"] == "nearest_neighbor");
  CHECK(j["arbiter_recommended"] == false);
  CHECK(j["combination"]["arbiter"] == "nearest_neighbor");
  // Nearest neighbor's combination: the largest value of any voting module.
  for (std::size_t a = 0; a < j["actions"].size(); ++a) {
    double top = -1e300;
    for (const auto& m : j["modules"]) {
      top = std::max(top, m["q"][a].get<double>());
    }
    CHECK(j["combination"]["scores"][a].get<double>() == top);
  }
  CHECK(j["greedy"]["decided_by"].is_array());
  const nlohmann::json& t = j["training"];
  CHECK(t["format_version"] == 5);
  CHECK(t["recorded"] == true);
  CHECK(t["arbiter_source"] == "checkpoint");
  CHECK(t["arbiter"] == "nearest_neighbor");
  CHECK(t["learner"] == "q");
  CHECK(t["gamma"] == 0.8);
  CHECK(t["alpha"] == 0.1);
  CHECK(t["exploration"] == "0.1");
  CHECK(t["merge"] == "off");
  CHECK(t["relabel"] == false);
  CHECK(t["replay"] == 2);
  CHECK(t["approximate"] == false);
  CHECK(t["reward_fingerprint"].get<std::string>().rfind("0x", 0) == 0);

  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("\narbiter   nearest_neighbor, recorded in the checkpoint\n"
                                       "trained   learner q, alpha 0.1, gamma 0.8, epsilon 0.1, "
                                       "merge off, relabel off, replay 2, exact decomposition\n"));
  CHECK_THAT(text.out, Catch::Contains("\nnearest_neighbor: the largest Q(a)"));

  // --arbiter wins, and the line says what the checkpoint was trained with.
  args.insert(args.end(), {"--arbiter", "greatest_mass"});
  const nlohmann::json given = explain_json(args);
  CHECK(given["arbiter"] == "greatest_mass");
  CHECK(given["training"]["arbiter_source"] == "option");
  CommandResult given_text = run_rewardc(args);
  CHECK_THAT(given_text.out,
             Catch::Contains("\narbiter   greatest_mass, from --arbiter; the checkpoint was "
                             "trained with nearest_neighbor\n"));
  args.back() = "nearest_neighbor";
  CHECK_THAT(run_rewardc(args).out,
             Catch::Contains("\narbiter   nearest_neighbor, from --arbiter, as the checkpoint "
                             "records\n"));
}

TEST_CASE("explain: a version 3 checkpoint, which records no training, and what is assumed",
          "[explain]") {
  const std::string checkpoint = as_version_3(
      trained("sid_nearest_v4.ckpt",
              {"run", sid, "--env", "sid", "--steps", "1000", "--arbiter", "nearest_neighbor"}),
      "sid_v3.ckpt");
  std::vector<std::string> args{"explain", sid,           "--load", checkpoint,
                                "--set",   "road=true",   "--set",  "obst=none",
                                "--set",   "light=green", "--set",  "light_dist=1"};
  const nlohmann::json j = explain_json(args);
  CHECK(j["arbiter"] == "greatest_mass");  // the recommendation: the file does not say
  CHECK(j["training"] == nlohmann::json{{"format_version", 3},
                                        {"recorded", false},
                                        {"arbiter_source", "recommended"}});
  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out,
             Catch::Contains("\narbiter   greatest_mass, assumed the recommended one: checkpoint "
                             "format version 3 does not record how it was trained\n"));
  CHECK_THAT(text.out, !Catch::Contains("\ntrained   "));
  args.insert(args.end(), {"--arbiter", "min_worst_loss"});
  CHECK_THAT(run_rewardc(args).out,
             Catch::Contains("\narbiter   min_worst_loss, from --arbiter: checkpoint format "
                             "version 3 does not record how it was trained\n"));
}

TEST_CASE("explain: a checkpoint trained for another reward says so", "[explain]") {
  const std::string checkpoint = grid_checkpoint();
  std::string doubled = read_source_file("examples/gridworld_latched.rwd");
  const std::string from = "visited[i] / N;";
  REQUIRE(doubled.find(from) != std::string::npos);
  doubled.replace(doubled.find(from), from.size(), "visited[i] * 2 / N;");
  const std::vector<std::string> args{"explain", "-",      "-D",       "N=2",          "-D",
                                      "SIZE=5",  "--load", checkpoint, "--set",        "x=2",
                                      "--set",   "y=3",    "--set",    "visited=false"};
  CommandResult text = run_rewardc(args, doubled);
  INFO(text.err);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("\nnote      trained for another reward (reward fingerprint "
                                       "0x"));
  CHECK_THAT(text.out, Catch::Contains("): the values shown were learned for that reward\n"));
  std::vector<std::string> json_args = args;
  json_args.insert(json_args.end(), {"--format", "json"});
  CommandResult j = run_rewardc(json_args, doubled);
  REQUIRE(j.exit_code == 0);
  const nlohmann::json t = nlohmann::json::parse(j.out)["training"];
  CHECK(t["reward_differs"] == true);
  CHECK(t["reward_fingerprint"] != t["spec_reward_fingerprint"]);
  // The spec it was trained on: nothing to note.
  CommandResult same = run_rewardc(args, read_source_file("examples/gridworld_latched.rwd"));
  REQUIRE(same.exit_code == 0);
  CHECK_THAT(same.out, !Catch::Contains("\nnote      "));
  CHECK(explain_json(grid_explain({"--load", checkpoint, "--set", "x=2", "--set", "y=3", "--set",
                                   "visited=false"}))["training"]["reward_differs"] == false);
}
