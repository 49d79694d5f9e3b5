// `rewardc run` as a user runs it: training on each environment, learning on the grid world,
// reproducible output, checkpoints continued and refused, mismatches and usage errors.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include <catch2/catch.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "rewardc/checkpoint.hpp"
#include "tests/support/example_specs.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::CommandResult;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::TempDir;
using rewardc::testing::examples::fruit;
using rewardc::testing::examples::gridworld;
using rewardc::testing::examples::sid;
using rewardc::testing::examples::sid_passing;

namespace {

namespace fs = std::filesystem;

// A small grid world: 2 goals on 5 x 5, learned in a few thousand steps.
std::vector<std::string> small_grid(std::vector<std::string> more = {}) {
  std::vector<std::string> args{"run", gridworld, "--env", "gridworld",
                                "-D",  "N=2",     "-D",    "SIZE=5"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

nlohmann::json run_json(const std::vector<std::string>& args) {
  std::vector<std::string> with_format = args;
  with_format.insert(with_format.end(), {"--format", "json"});
  CommandResult r = run_rewardc(with_format);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  return nlohmann::json::parse(r.out);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("run trains on each example environment and prints the summary") {
  struct Case {
    std::vector<std::string> args;
    std::string first_line;
  };
  const std::vector<Case> cases = {
      {small_grid({"--steps", "2000"}),
       "gridworld on gridworld (size 5, 2 goals, step cap 1000), fixed world, seed 0\n"},
      {{"run", fruit, "--env", "fruit", "--steps", "2000"},
       "fruit on fruit (5 fruits present, step cap 300), random world, seed 0\n"},
      {{"run", sid, "--env", "sid", "--steps", "1000"},
       "sid on sid (obstacles and lights, step cap 200), random world, seed 0\n"},
      // SID takes the rules whose reward the spec computes.
      {{"run", sid_passing, "--env", "sid", "--steps", "1000"},
       "sid_passing on sid (obstacles and lights, passing rules, step cap 200), random world, "
       "seed 0\n"},
  };
  for (const Case& c : cases) {
    CommandResult r = run_rewardc(c.args);
    INFO(r.err);
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());  // no progress line: stderr is not a terminal
    CHECK(r.out.rfind(c.first_line, 0) == 0);
    CHECK(contains(r.out, "\nagent     "));
    CHECK(contains(r.out, "\ntraining  "));
    CHECK(contains(r.out, "  all  "));
    CHECK(contains(r.out, "\ngreedy evaluation: 10 episodes"));
    CHECK(contains(r.out, "  before training  "));
    CHECK(contains(r.out, "  after training  "));
  }
  CommandResult grid = run_rewardc(small_grid({"--steps", "2000"}));
  CHECK(contains(grid.out,
                 "arbiter nearest_neighbor (recommended), learner q, alpha 0.1, "
                 "gamma 0.9, epsilon 0.1\n"));
  CHECK(contains(grid.out, "  visited[i] (2 modules)  "));
  CHECK(contains(grid.out, " of 2 "));
}

TEST_CASE("run's JSON summary holds the settings, the curve and both evaluations") {
  nlohmann::json j = run_json(
      small_grid({"--steps", "3000", "--learner", "sarsa", "--arbiter", "greatest_mass", "--alpha",
                  "1/n", "--gamma", "0.95", "--epsilon", "0.2", "--seed", "7"}));
  CHECK(j["task"] == "gridworld");
  CHECK(j["environment"] ==
        nlohmann::json{{"name", "gridworld"}, {"size", 5}, {"goals", 2}, {"step_cap", 1000}});
  CHECK(j["seed"] == 7);
  CHECK(j["world"] == "fixed");
  CHECK(j["agent"]["modules"] == 2);
  CHECK(j["agent"]["groups"] == 1);
  CHECK(j["agent"]["table_entries"] == 2 * 50 * 4);
  CHECK(j["agent"]["arbiter"] == "greatest_mass");
  CHECK(j["agent"]["arbiter_recommended"] == false);
  CHECK(j["agent"]["learner"] == "sarsa");
  CHECK(j["agent"]["alpha"] == "1/n");
  CHECK(j["agent"]["gamma"] == 0.95);
  CHECK(j["agent"]["epsilon"] == 0.2);
  const std::string print = j["agent"]["fingerprint"].get<std::string>();
  CHECK(!print.empty());
  CHECK(print.find_first_not_of("0123456789") == std::string::npos);
  CHECK(j["loaded"].is_null());
  CHECK(j["saved"].is_null());
  const nlohmann::json& t = j["training"];
  CHECK(t["steps"] == 3000);
  CHECK(t["agent_steps"] == 3000);
  const auto episodes = t["episodes"].get<std::int64_t>();
  REQUIRE(episodes >= 10);
  REQUIRE(t["curve"].size() == 10);
  std::int64_t counted = 0;
  std::int64_t lengths = 0;
  for (const auto& part : t["curve"]) {
    CHECK(part["first_episode"] == counted + 1);
    counted += part["episodes"].get<std::int64_t>();
    CHECK(part["goals_reached"].size() == 1);
  }
  CHECK(counted == episodes);
  lengths = static_cast<std::int64_t>(
      t["all"]["mean_length"].get<double>() * static_cast<double>(episodes) + 0.5);
  CHECK(lengths + t["unfinished_steps"].get<std::int64_t>() == 3000);
  REQUIRE(j["achievements"].size() == 1);
  CHECK(j["achievements"][0]["name"] == "visited[i]");
  CHECK(j["achievements"][0]["modules"] == 2);
  CHECK(j["evaluation"]["episodes"] == 10);
  CHECK(j["evaluation"]["before"].contains("mean_length"));
}

TEST_CASE("run --learner mean, HRA's configuration, learns the fruit world") {
  // A uniformly random behaviour (epsilon 1) while the evaluation stays greedy: the greedy
  // episodes eat every fruit after training, where the untrained ones leave some.
  const std::vector<std::string> args = {"run",
                                         fruit,
                                         "--env",
                                         "fruit",
                                         "--steps",
                                         "20000",
                                         "--learner",
                                         "mean",
                                         "--epsilon",
                                         "1",
                                         "--gamma",
                                         "0.99",
                                         "--alpha",
                                         "0.1",
                                         "--arbiter",
                                         "greatest_mass",
                                         "--eval-episodes",
                                         "20",
                                         "--no-progress"};
  nlohmann::json j = run_json(args);
  CHECK(j["agent"]["learner"] == "mean");
  CHECK(j["agent"]["epsilon"] == 1.0);
  CHECK(j["evaluation"]["before"]["mean_environment_return"].get<double>() < 4.0);
  CHECK(j["evaluation"]["after"]["mean_environment_return"] == 5.0);
  CHECK(j["evaluation"]["after"]["mean_length"].get<double>() < 35.0);
}

TEST_CASE("run learns the grid world: the greedy policy reaches every goal sooner") {
  nlohmann::json j = run_json(small_grid({"--steps", "20000"}));
  const nlohmann::json& before = j["evaluation"]["before"];
  const nlohmann::json& after = j["evaluation"]["after"];
  CHECK(after["terminated_rate"] == 1.0);
  CHECK(after["mean_environment_return"] == 1.0);
  CHECK(after["mean_length"].get<double>() < before["mean_length"].get<double>());
  // A shortest tour of two goals on 5 x 5 takes at most 16 steps.
  CHECK(after["mean_length"].get<double>() <= 16.0);
  const nlohmann::json& curve = j["training"]["curve"];
  CHECK(curve.back()["mean_length"].get<double>() < curve.front()["mean_length"].get<double>());
  CHECK(j["achievements"][0]["last_tenth_goals_reached"] == 2.0);
}

TEST_CASE("run: a goal paid once (became) is the environment's return, and it rises") {
  // gridworld.rwd pays each goal 1/N once, as the environment does: the two returns agree on
  // every row. With a step cost the spec's return rises as the episodes shorten (the latched
  // form, gridworld_latched.rwd, pays more the longer an episode lasts).
  nlohmann::json j =
      run_json({"run", source_path("examples/gridworld.rwd"), "--env", "gridworld", "-D", "N=3",
                "-D", "SIZE=6", "--steps", "20000", "--seed", "2", "--no-progress"});
  for (const nlohmann::json& row : j["training"]["curve"]) {
    CHECK(row["mean_spec_return"].get<double>() ==
          Approx(row["mean_environment_return"].get<double>()));
  }
  CHECK(j["evaluation"]["after"]["mean_spec_return"] == Approx(1.0));
  nlohmann::json cost =
      run_json({"run", source_path("examples/gridworld_step_cost.rwd"), "--env", "gridworld", "-D",
                "N=3", "-D", "SIZE=6", "--steps", "20000", "--seed", "2", "--no-progress"});
  const nlohmann::json& curve = cost["training"]["curve"];
  CHECK(curve.back()["mean_spec_return"].get<double>() >
        curve.front()["mean_spec_return"].get<double>());
  CHECK(cost["evaluation"]["after"]["mean_spec_return"].get<double>() >
        cost["evaluation"]["before"]["mean_spec_return"].get<double>());
  CHECK(cost["evaluation"]["after"]["terminated_rate"] == 1.0);
}

TEST_CASE("run --approximate: a fitted group's goals are one line, as a family's are") {
  // They were one line per fitted module: ten lines of "visited[k] (1 module)".
  const nlohmann::json j =
      run_json({"run", source_path("examples/gridworld_all.rwd"), "--env", "gridworld",
                "--approximate", "--steps", "3000", "--no-progress"});
  REQUIRE(j["achievements"].size() == 1);
  CHECK(j["achievements"][0]["name"] == "group 'visited', fitted");
  CHECK(j["achievements"][0]["modules"] == 10);
}

TEST_CASE("run: the returns line says the spec's return is undiscounted, for any task") {
  // It said "an early goal is worth more", which a task without goals (SID) does not have.
  const CommandResult r =
      run_rewardc({"run", source_path("examples/gridworld_step_cost.rwd"), "--env", "gridworld",
                   "-D", "N=3", "-D", "SIZE=6", "--steps", "2000", "--no-progress"});
  CHECK(r.exit_code == 0);
  CHECK_THAT(r.out, Catch::Contains("returns   spec = the spec's reward summed over an "
                                    "episode's steps, undiscounted (the agent learns its "
                                    "discounted sum); env = the environment's own reward"));
  CHECK_THAT(r.out, !Catch::Contains("goal is worth more"));
}

TEST_CASE("run: the taxi with its step cost finishes every greedy episode, as without it") {
  // The cost is paid by the delivery module, which sees the end (pass == dest). Paid to the
  // penalty's module too, which cannot, the greedy taxi finished 20-60% of its episodes.
  for (const char* seed : {"1", "2"}) {
    const nlohmann::json taxi = run_json({"run", source_path("examples/taxi.rwd"), "--env", "taxi",
                                          "--steps", "100000", "--seed", seed, "--no-progress"});
    CHECK(taxi["evaluation"]["after"]["terminated_rate"] == 1.0);
    CHECK(taxi["evaluation"]["after"]["mean_length"].get<double>() < 20.0);
    CHECK(taxi["evaluation"]["after"]["mean_spec_return"].get<double>() > 0.0);
  }
}

TEST_CASE("run: the same seed gives the same output, byte for byte, another seed differs") {
  for (const auto& args :
       {small_grid({"--steps", "3000", "--format", "json"}),
        std::vector<std::string>{"run", fruit, "--env", "fruit", "--steps", "3000"}}) {
    CommandResult a = run_rewardc(args);
    CommandResult b = run_rewardc(args);
    REQUIRE(a.exit_code == 0);
    CHECK(a.out == b.out);
    std::vector<std::string> other = args;
    other.insert(other.end(), {"--seed", "1"});
    CommandResult c = run_rewardc(other);
    REQUIRE(c.exit_code == 0);
    CHECK(c.out != a.out);
  }
}

TEST_CASE("run --save then --load continues training from the checkpoint") {
  TempDir dir;
  const std::string checkpoint = dir.file("grid.ckpt");
  nlohmann::json first = run_json(small_grid({"--steps", "3000", "--save", checkpoint}));
  CHECK(first["saved"] == checkpoint);
  REQUIRE(fs::exists(checkpoint));
  // Written atomically: nothing but the checkpoint is left in the directory.
  CHECK(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator()) == 1);

  nlohmann::json second = run_json(small_grid({"--steps", "2000", "--load", checkpoint}));
  CHECK(second["loaded"] == checkpoint);
  CHECK(second["training"]["agent_steps_before"] == 3000);
  CHECK(second["training"]["agent_steps"] == 5000);
  CHECK(second["agent"]["fingerprint"] == first["agent"]["fingerprint"]);
  // The loaded agent is the saved one: it plays the evaluation exactly as it did at the end
  // of the first run.
  CHECK(second["evaluation"]["before"] == first["evaluation"]["after"]);
  CHECK(second["evaluation"]["after"]["terminated_rate"] == 1.0);

  CommandResult text = run_rewardc(small_grid({"--steps", "100", "--load", checkpoint}));
  CHECK(text.exit_code == 0);
  CHECK(contains(text.out, "\nloaded    " + checkpoint + ", at agent step 3000\n"));
  CHECK(contains(text.out, "100 steps (agent total 3100)"));

  // --save over --load's file: the old one stays whole until the new one replaces it.
  CHECK(run_rewardc(small_grid({"--steps", "100", "--load", checkpoint, "--save", checkpoint}))
            .exit_code == 0);
  nlohmann::json third = run_json(small_grid({"--steps", "100", "--load", checkpoint}));
  CHECK(third["training"]["agent_steps_before"] == 3100);
}

TEST_CASE("run refuses a checkpoint of another spec, a truncated or a corrupted one") {
  TempDir dir;
  const std::string checkpoint = dir.file("grid.ckpt");
  REQUIRE(run_rewardc(small_grid({"--steps", "500", "--save", checkpoint})).exit_code == 0);

  CommandResult other = run_rewardc({"run", gridworld, "--env", "gridworld", "-D", "N=3", "-D",
                                     "SIZE=5", "--steps", "100", "--load", checkpoint});
  CHECK(other.exit_code == 1);
  CHECK(other.out.empty());
  const std::string saved_print =
      run_json(small_grid({"--steps", "1", "--eval-episodes", "0"}))["agent"]["fingerprint"];
  const std::string other_print =
      run_json({"run", gridworld, "--env", "gridworld", "-D", "N=3", "-D", "SIZE=5", "--steps", "1",
                "--eval-episodes", "0"})["agent"]["fingerprint"];
  CHECK(other.err == "rewardc: error: checkpoint '" + checkpoint +
                         "': written for another spec (fingerprint " + saved_print +
                         ", this agent's is " + other_print + ")\n");

  const std::string bytes = read_bytes(checkpoint);
  const std::string truncated = dir.file("truncated.ckpt");
  write_bytes(truncated, bytes.substr(0, bytes.size() / 2));
  CommandResult cut = run_rewardc(small_grid({"--steps", "100", "--load", truncated}));
  CHECK(cut.exit_code == 1);
  CHECK(cut.out.empty());
  CHECK(contains(cut.err, "rewardc: error: checkpoint '" + truncated + "': truncated"));

  const std::string header_only = dir.file("header.ckpt");
  write_bytes(header_only, bytes.substr(0, 10));
  CommandResult tiny = run_rewardc(small_grid({"--steps", "100", "--load", header_only}));
  CHECK(tiny.exit_code == 1);
  CHECK(contains(tiny.err, "truncated"));

  std::string flipped = bytes;
  flipped[flipped.size() - 3] = static_cast<char>(flipped[flipped.size() - 3] ^ 0x10);
  const std::string corrupted = dir.file("corrupted.ckpt");
  write_bytes(corrupted, flipped);
  CommandResult bad = run_rewardc(small_grid({"--steps", "100", "--load", corrupted}));
  CHECK(bad.exit_code == 1);
  CHECK(contains(bad.err, "rewardc: error: checkpoint '" + corrupted + "': corrupted"));

  const std::string not_one = dir.file("spec.rwd");
  write_bytes(not_one, rewardc::testing::read_source_file("examples/gridworld_latched.rwd"));
  CommandResult wrong = run_rewardc(small_grid({"--steps", "100", "--load", not_one}));
  CHECK(wrong.exit_code == 1);
  CHECK(contains(wrong.err, "not a rewardc checkpoint"));

  // A file that cannot be read is an error of the file, like a missing spec: status 1.
  CommandResult missing =
      run_rewardc(small_grid({"--steps", "100", "--load", dir.file("missing.ckpt")}));
  CHECK(missing.exit_code == 1);
  CHECK(contains(missing.err, "cannot open: No such file or directory"));

  // A --save that could never be written is refused before training.
  CommandResult nowhere =
      run_rewardc(small_grid({"--steps", "100", "--save", dir.file("no/such/dir.ckpt")}));
  CHECK(nowhere.exit_code == 1);
  CHECK(nowhere.out.empty());
  CHECK(contains(nowhere.err, "rewardc: error: --save "));
  CommandResult no_output =
      run_rewardc(small_grid({"--steps", "100", "-o", dir.file("no/such/summary.txt")}));
  CHECK(no_output.exit_code == 1);
  CHECK(contains(no_output.err, "rewardc: error: -o "));
}

TEST_CASE("run refuses an environment that does not match the spec, naming the sensor") {
  CommandResult r = run_rewardc({"run", gridworld, "--env", "sid", "--steps", "100"});
  CHECK(r.exit_code == 1);
  CHECK(r.out.empty());
  CHECK(r.err ==
        "rewardc: error: --env sid: the environment does not match the agent's spec: "
        "observation slot 0: the agent expects 'x' (0 .. 19), the environment provides "
        "'road[-1][0]' (0 .. 1)\n");
  CommandResult f = run_rewardc({"run", sid, "--env", "fruit", "--steps", "100"});
  CHECK(f.exit_code == 1);
  CHECK(contains(f.err,
                 "the agent expects 'road[-1][0]' (0 .. 1), the environment provides "
                 "'x' (0 .. 9)"));
  // The fruit world is 10 x 10 whatever the spec says.
  CommandResult size = run_rewardc({"run", fruit, "--env", "fruit", "-D", "SIZE=8"});
  CHECK(size.exit_code == 1);
  CHECK(
      contains(size.err, "the agent expects 'x' (0 .. 7), the environment provides 'x' (0 .. 9)"));
  // Same sensors, other actions.
  const std::string spec =
      "task walk;\nsensor x : 0 .. 4;\nsensor y : 0 .. 4;\n"
      "sensor visited[2] : bool latched depends on x, y;\n"
      "action north, south, west, east;\nreward = sum(i : 0 .. 1) visited[i];\n";
  CommandResult actions = run_rewardc({"run", "-", "--env", "gridworld", "--steps", "100"}, spec);
  CHECK(actions.exit_code == 1);
  CHECK(actions.err ==
        "rewardc: error: --env gridworld: the environment does not match the agent's spec: "
        "action 0: the spec declares 'north', the environment has 'up'\n");
  // A grid world the environment cannot lay out.
  CommandResult crowded = run_rewardc(
      {"run", gridworld, "--env", "gridworld", "-D", "N=4", "-D", "SIZE=2", "--steps", "100"});
  CHECK(crowded.exit_code == 1);
  CHECK(contains(crowded.err, "rewardc: error: --env gridworld: grid world: goals must be in"));
}

TEST_CASE("run reads a spec from stdin, sizes the grid world from it and writes -o whole") {
  const std::string spec =
      "task walk;\nsensor x : 0 .. 3;\nsensor y : 0 .. 3;\n"
      "sensor visited[3] : bool latched depends on x, y;\n"
      "action up, down, left, right;\nreward = sum(i : 0 .. 2) visited[i] / 3;\n";
  CommandResult r = run_rewardc({"run", "-", "--env", "gridworld", "--steps", "500", "--step-cap",
                                 "50", "--eval-episodes", "0", "--format", "json"},
                                spec);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  nlohmann::json j = nlohmann::json::parse(r.out);
  CHECK(j["environment"] ==
        nlohmann::json{{"name", "gridworld"}, {"size", 4}, {"goals", 3}, {"step_cap", 50}});
  CHECK(j["evaluation"].is_null());
  for (const auto& part : j["training"]["curve"]) {
    CHECK(part["mean_length"].get<double>() <= 50.0);
  }

  TempDir dir;
  const std::string summary = dir.file("summary.txt");
  CommandResult to_file = run_rewardc(small_grid({"--steps", "500", "-o", summary}));
  CHECK(to_file.exit_code == 0);
  CHECK(to_file.out.empty());
  CHECK(read_bytes(summary) == run_rewardc(small_grid({"--steps", "500"})).out);
}

TEST_CASE("run: errors in the spec are status 1") {
  CommandResult constant = run_rewardc({"run", "-", "--env", "gridworld", "--steps", "10"},
                                       "task t;\nsensor x : 0 .. 19;\nsensor y : 0 .. 19;\n"
                                       "sensor visited[10] : bool latched depends on x, y;\n"
                                       "action up, down, left, right;\nreward = 1;\n");
  CHECK(constant.exit_code == 1);
  CHECK(contains(constant.err,
                 "<stdin>:1:6: error: the reward is constant: no module has anything to "
                 "learn, so there is no agent to generate or train\n"));
  CommandResult r = run_rewardc({"run", gridworld, "--env", "gridworld", "-D", "NN=3"});
  CHECK(r.exit_code == 1);
  CHECK(r.out.empty());
  CHECK(contains(r.err, "rewardc: error: -D NN: the spec has no const 'NN'; did you mean 'N'?"));
  CommandResult missing = run_rewardc({"run", "nonexistent.rwd", "--env", "gridworld"});
  CHECK(missing.exit_code == 1);
}

TEST_CASE("run: usage errors are status 2 with a message") {
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--env", "maze"},
       "rewardc: error: --env maze: expected gridworld, sid, fruit, taxi or key_door\n"},
      {{"--env", "gridwold"},
       "rewardc: error: --env gridwold: expected gridworld, sid, fruit, taxi or key_door; did you "
       "mean "
       "'gridworld'?\n"},
      {{"--env", "gridworld", "--steps", "0"},
       "rewardc: error: --steps 0: expected an integer in 1 .. 1000000000\n"},
      {{"--env", "gridworld", "--steps=-5"},
       "rewardc: error: --steps -5: expected an integer in 1 .. 1000000000\n"},
      {{"--env", "gridworld", "--steps", "many"},
       "rewardc: error: --steps many: expected an integer in 1 .. 1000000000\n"},
      // Beyond the bound of docs/run.md: refused at once rather than run until killed.
      {{"--env", "gridworld", "--steps", "99999999999999999999"},
       "rewardc: error: --steps 99999999999999999999: expected an integer in 1 .. 1000000000\n"},
      {{"--env", "gridworld", "--steps", "1000000001"},
       "rewardc: error: --steps 1000000001: expected an integer in 1 .. 1000000000\n"},
      {{"--env", "gridworld", "--seed=-1"},
       "rewardc: error: --seed -1: expected an integer in 0 .. 18446744073709551615\n"},
      {{"--env", "gridworld", "--seed", "18446744073709551616"},
       "rewardc: error: --seed 18446744073709551616: expected an integer in 0 .. "
       "18446744073709551615\n"},
      {{"--env", "gridworld", "--learner", "td"},
       "rewardc: error: --learner td: expected q, sarsa, global_greedy or mean\n"},
      {{"--env", "gridworld", "--arbiter", "max"},
       "rewardc: error: --arbiter max: expected nearest_neighbor, greatest_mass or "
       "min_worst_loss\n"},
      {{"--env", "gridworld", "--alpha", "0"},
       "rewardc: error: --alpha 0: expected a step size in (0, 1], or 1/n for 1 / visits\n"},
      {{"--env", "gridworld", "--gamma", "1.5"},
       "rewardc: error: --gamma 1.5: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--gamma", "abc"},
       "rewardc: error: --gamma abc: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--epsilon", "2"},
       "rewardc: error: --epsilon 2: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--epsilon", "nan"},
       "rewardc: error: --epsilon nan: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--format", "xml"},
       "rewardc: error: --format xml: expected text or json\n"},
      {{"--env", "gridworld", "--world", "flat"},
       "rewardc: error: --world flat: expected fixed or random\n"},
      {{"--env", "gridworld", "--step-cap=-1"},
       "rewardc: error: --step-cap -1: expected an integer in 0 .. 2147483647\n"},
      {{"--env", "gridworld", "--step-cap", "2147483648"},
       "rewardc: error: --step-cap 2147483648: expected an integer in 0 .. 2147483647\n"},
      {{"--env", "gridworld", "--eval-episodes=-1"},
       "rewardc: error: --eval-episodes -1: expected an integer in 0 .. 1000000\n"},
      {{"--env", "gridworld", "--max-states", "2^64"},
       "rewardc: error: --max-states 2^64: expected an integer in 1 .. 18446744073709551615, or "
       "2^K with K in 0 .. 63\n"},
      // Detection's options: ranges, and the flag they need.
      {{"--env", "gridworld", "--relevance", "0.1"},
       "rewardc: error: --relevance requires --arbitration-stats or --merge\n"},
      {{"--env", "gridworld", "--loss-threshold", "0.1"},
       "rewardc: error: --loss-threshold requires --arbitration-stats or --merge\n"},
      {{"--env", "gridworld", "--surprise-threshold", "0.1"},
       "rewardc: error: --surprise-threshold requires --arbitration-stats or --merge\n"},
      {{"--env", "gridworld", "--warmup", "0"},
       "rewardc: error: --warmup requires --arbitration-stats or --merge\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--relevance", "1.5"},
       "rewardc: error: --relevance 1.5: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--relevance=-0.01"},
       "rewardc: error: --relevance -0.01: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--loss-threshold", "2"},
       "rewardc: error: --loss-threshold 2: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--loss-threshold", "nan"},
       "rewardc: error: --loss-threshold nan: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--surprise-threshold", "abc"},
       "rewardc: error: --surprise-threshold abc: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--surprise-threshold", "1.01"},
       "rewardc: error: --surprise-threshold 1.01: expected a number in [0, 1]\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--warmup=-1"},
       "rewardc: error: --warmup -1: expected an integer in 0 .. 1000000000\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--warmup", "1e4"},
       "rewardc: error: --warmup 1e4: expected an integer in 0 .. 1000000000\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--warmup", "1000000001"},
       "rewardc: error: --warmup 1000000001: expected an integer in 0 .. 1000000000\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--relevance"},
       "rewardc: error: --relevance needs a value\n"},
      {{"--env", "gridworld", "--arbitration-stats", "--gamma", "1"},
       "rewardc: error: --arbitration-stats needs a --gamma below 1, not 1: it judges a module's "
       "values against max |r| / (1 - gamma)\n"},
      // Merging's options.
      {{"--env", "gridworld", "--merge", "on"},
       "rewardc: error: --merge on: expected off, auto or detected\n"},
      {{"--env", "gridworld", "--max-merged-states", "5"},
       "rewardc: error: --max-merged-states requires --merge auto or detected\n"},
      {{"--env", "gridworld", "--merge", "auto", "--max-merged-states", "0"},
       "rewardc: error: --max-merged-states 0: expected an integer in 1 .. 4000000000\n"},
      {{"--env", "gridworld", "--merge", "auto", "--max-merged-states", "4000000001"},
       "rewardc: error: --max-merged-states 4000000001: expected an integer in 1 .. 4000000000\n"},
      // Pre-activation needs merging and an approximate decomposition.
      {{"--env", "gridworld", "--preactivate"},
       "rewardc: error: --preactivate requires --merge auto or detected\n"},
      {{"--env", "gridworld", "--approximate", "--preactivate"},
       "rewardc: error: --preactivate requires --merge auto or detected\n"},
      {{"--env", "gridworld", "--merge", "off", "--preactivate"},
       "rewardc: error: --preactivate requires --merge auto or detected\n"},
      {{"--env", "gridworld", "--merge", "auto", "--preactivate"},
       "rewardc: error: --preactivate requires --approximate: only an approximate "
       "decomposition has residual pairs to pre-activate\n"},
      {{"--env", "gridworld", "--merge", "detected", "--preactivate"},
       "rewardc: error: --preactivate requires --approximate: only an approximate "
       "decomposition has residual pairs to pre-activate\n"},
      {{"--env", "gridworld", "--merge", "auto", "--gamma", "1"},
       "rewardc: error: --merge auto needs a --gamma below 1, not 1: it judges a module's "
       "values against max |r| / (1 - gamma)\n"},
      // Relabelling: a learner whose target does not follow the agent's choice, no merging.
      {{"--env", "gridworld", "--relabel", "--learner", "sarsa"},
       "rewardc: error: --relabel needs --learner q or mean, not sarsa: a relabelled transition "
       "is another state's, and sarsa bootstraps on the action the agent chooses in the real "
       "one\n"},
      {{"--env", "gridworld", "--relabel", "--learner", "global_greedy"},
       "rewardc: error: --relabel needs --learner q or mean, not global_greedy: a relabelled "
       "transition is another state's, and global_greedy bootstraps on the action the agent "
       "chooses in the real one\n"},
      {{"--env", "gridworld", "--relabel", "--merge", "auto"},
       "rewardc: error: --relabel and --merge: merged modules are not relabelled; use one\n"},
      // Replay: a pass count in 0 .. 100, a learner that bootstraps on no choice, neither
      // merging nor the statistics.
      {{"--env", "gridworld", "--replay", "101"},
       "rewardc: error: --replay 101: expected an integer in 0 .. 100\n"},
      {{"--env", "gridworld", "--replay=-1"},
       "rewardc: error: --replay -1: expected an integer in 0 .. 100\n"},
      {{"--env", "gridworld", "--replay", "1.5"},
       "rewardc: error: --replay 1.5: expected an integer in 0 .. 100\n"},
      {{"--env", "gridworld", "--replay", "1", "--learner", "sarsa"},
       "rewardc: error: --replay needs --learner q or mean, not sarsa: sarsa bootstraps on the "
       "action the agent chose when it learned, which a replayed update does not have\n"},
      {{"--env", "gridworld", "--replay", "2", "--learner", "global_greedy"},
       "rewardc: error: --replay needs --learner q or mean, not global_greedy: global_greedy "
       "bootstraps on the action the agent chose when it learned, which a replayed update does "
       "not have\n"},
      {{"--env", "gridworld", "--replay", "1", "--merge", "auto"},
       "rewardc: error: --replay and --merge: merged modules are not replayed; use one\n"},
      {{"--env", "gridworld", "--replay", "1", "--arbitration-stats"},
       "rewardc: error: --replay and --arbitration-stats: the statistics judge the steps as "
       "they are taken, and a replayed update is none; use one\n"},
      {{"--env", "gridworld", "--sed", "3"},
       "rewardc: error: unknown option '--sed' for run; did you mean '--seed'?\n"},
      {{"--env", "gridworld", "extra"}, "rewardc: error: unexpected argument 'extra' for run\n"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"run", gridworld};
    args.insert(args.end(), c.args.begin(), c.args.end());
    CommandResult r = run_rewardc(args);
    INFO(c.message);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(r.err == c.message);
  }
  // Caught by the argument parser itself, in the same one-line form.
  for (const auto& [args, message] :
       {std::pair<std::vector<std::string>, std::string>{
            {"run", gridworld},
            "rewardc: error: run needs --env: the environment: gridworld, sid, fruit, taxi or "
            "key_door\n"},
        {{"run", "--env", "sid"},
         "rewardc: error: run needs SPEC: the spec file, or - for stdin\n"},
        {{"run", gridworld, "--env"}, "rewardc: error: --env needs a value\n"}}) {
    CommandResult r = run_rewardc(args);
    INFO(message);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(r.err == message);
  }
}

TEST_CASE("run shows the spec's return and, apart, the environment's where they differ") {
  TempDir dir;
  std::string text = read_bytes(gridworld);
  const std::string reward = "reward = sum(i : 0 .. N-1) visited[i] / N;";
  REQUIRE(text.find(reward) != std::string::npos);
  auto with_reward = [&](const std::string& name, const std::string& replacement) {
    std::string changed = text;
    changed.replace(changed.find(reward), reward.size(), replacement);
    std::ofstream(dir.file(name)) << changed;
    return dir.file(name);
  };
  auto small = [](const std::string& spec, std::vector<std::string> more) {
    std::vector<std::string> args{"run", spec, "--env", "gridworld", "-D", "N=2", "-D", "SIZE=5"};
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  SECTION("a spec that punishes the goals: the agent learns to avoid what the world pays") {
    const std::string avoid = with_reward("avoid.rwd", "reward = -sum(i : 0 .. N-1) visited[i];");
    nlohmann::json j = run_json(small(avoid, {"--steps", "20000"}));
    const nlohmann::json& all = j["training"]["all"];
    CHECK(all["mean_spec_return"].get<double>() < 0);
    CHECK(all["mean_environment_return"].get<double>() > 0);
    const nlohmann::json& after = j["evaluation"]["after"];
    CHECK(after["mean_spec_return"] == 0.0);  // it reaches no goal
    CHECK(after["mean_environment_return"] == 0.0);
    CommandResult r = run_rewardc(small(avoid, {"--steps", "2000"}));
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("  episodes          spec return  env return  mean length"));
    CHECK_THAT(r.out, Catch::Contains("env = the environment's own reward, 1/2 for each goal, "
                                      "once, on the step that first reaches it\n"));
  }
  SECTION("the spec's return is its reward summed over each step") {
    // Before training both agents act alike (every value is 0, ties come from the same
    // stream), so the same greedy episodes are paid 1 less per step by the shifted spec.
    const std::string shifted =
        with_reward("shifted.rwd", "reward = sum(i : 0 .. N-1) visited[i] / N - 1;");
    nlohmann::json a = run_json(small(gridworld, {"--steps", "1"}));
    nlohmann::json b = run_json(small(shifted, {"--steps", "1"}));
    const nlohmann::json& ea = a["evaluation"]["before"];
    const nlohmann::json& eb = b["evaluation"]["before"];
    REQUIRE(ea["mean_length"] == eb["mean_length"]);
    CHECK(eb["mean_environment_return"] == ea["mean_environment_return"]);
    CHECK(eb["mean_spec_return"].get<double>() ==
          Approx(ea["mean_spec_return"].get<double>() - ea["mean_length"].get<double>()));
    CHECK(ea["mean_spec_return"].get<double>() > ea["mean_environment_return"].get<double>());
  }
  SECTION("where the environment pays the spec's reward, one column") {
    CommandResult r = run_rewardc({"run", sid, "--env", "sid", "--steps", "2000"});
    REQUIRE(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("  episodes          spec return  mean length  terminated"));
    CHECK_THAT(r.out, !Catch::Contains("env return"));
    CHECK_THAT(r.out, Catch::Contains("the environment's own reward (on_road + obstacle + "
                                      "street_light on every step, as examples/sid.rwd) sums to "
                                      "the same here"));
    // The passing rules, picked from the spec's reward.
    CommandResult p = run_rewardc({"run", sid_passing, "--env", "sid", "--steps", "2000"});
    REQUIRE(p.exit_code == 0);
    CHECK_THAT(p.out, !Catch::Contains("env return"));
    CHECK_THAT(p.out, Catch::Contains("as examples/sid_passing.rwd) sums to the same here"));
    CHECK(run_json({"run", sid_passing, "--env", "sid", "--steps",
                    "100"})["environment"]["rules"] == "passing");
    CHECK(run_json({"run", sid, "--env", "sid", "--steps", "100"})["environment"]["rules"] ==
          "literal");
    // A spec that is neither rule set's reward runs on the default (literal) rules, and the
    // environment's own return is shown beside the spec's.
    CommandResult other =
        run_rewardc({"run", sid_passing, "--env", "sid", "--steps", "2000", "-D", "c_road=2"});
    REQUIRE(other.exit_code == 0);
    CHECK_THAT(other.out, Catch::Contains("env return"));
    CHECK_THAT(other.out, Catch::Contains("(obstacles and lights, step cap 200)"));
  }
}

TEST_CASE("run --arbitration-stats: the detection line and the JSON fields") {
  const std::vector<std::string> sid_run{"run", sid, "--env", "sid", "--steps", "3000"};
  // The same run measured from agent step 1001 on, with `more` options.
  auto measured_run = [&](const std::vector<std::string>& more = {}) {
    std::vector<std::string> args = sid_run;
    args.insert(args.end(), {"--arbitration-stats", "--warmup", "1000"});
    args.insert(args.end(), more.begin(), more.end());
    return args;
  };
  SECTION("text: one line after the training, before the evaluation") {
    CommandResult r = run_rewardc(measured_run());
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const auto line = r.out.find("\ndetection loss > 0.1 in ");
    REQUIRE(line != std::string::npos);
    CHECK(line > r.out.find("\n  all  "));
    CHECK(line < r.out.find("\ngreedy evaluation: "));
    const std::string text = r.out.substr(line + 1, r.out.find('\n', line + 1) - line);
    CHECK_THAT(text, Catch::Contains(" greedy steps, mean "));
    CHECK_THAT(text, Catch::Contains(" of a module's value scale; reward surprises in "));
    CHECK_THAT(text, Catch::Contains(" penalties; relevance 0.05, surprise threshold 0.1, "
                                     "warm-up 1000 steps\n"));
    // Without the flag there is no such line.
    CommandResult plain = run_rewardc(sid_run);
    REQUIRE(plain.exit_code == 0);
    CHECK_THAT(plain.out, !Catch::Contains("detection"));
  }
  SECTION("JSON: the settings, the scales and the counts") {
    nlohmann::json j = run_json(measured_run(
        {"--relevance", "0", "--loss-threshold", "0.5", "--surprise-threshold", "0.25"}));
    const nlohmann::json& a = j["arbitration"];
    // Every field, and no other (nlohmann::json lists them sorted).
    std::vector<std::string> keys;
    for (const auto& [key, value] : a.items()) {
      keys.push_back(key);
    }
    std::vector<std::string> fields{"relevance",
                                    "loss_threshold",
                                    "surprise_threshold",
                                    "warmup",
                                    "reward_scale",
                                    "value_scales",
                                    "steps",
                                    "greedy_steps",
                                    "losses_above_threshold",
                                    "losses_above_threshold_share",
                                    "mean_loss",
                                    "mean_value_loss",
                                    "mean_worst_module_loss",
                                    "penalties_possible",
                                    "penalties",
                                    "surprises",
                                    "surprises_share"};
    std::sort(fields.begin(), fields.end());
    CHECK(keys == fields);
    CHECK(a["relevance"] == 0.0);
    CHECK(a["loss_threshold"] == 0.5);
    CHECK(a["surprise_threshold"] == 0.25);
    CHECK(a["warmup"] == 1000);
    // examples/sid.rwd: rewards 0 .. 1, -10 .. 0, -20 .. 20; the sum in [-30, 21].
    CHECK(a["reward_scale"] == 30.0);
    REQUIRE(a["value_scales"].size() == 3);
    CHECK(a["value_scales"][0].get<double>() == Approx(10.0));
    CHECK(a["value_scales"][1].get<double>() == Approx(100.0));
    CHECK(a["value_scales"][2].get<double>() == Approx(200.0));
    CHECK(a["steps"] == 2000);  // steps 1001 .. 3000
    const auto greedy = a["greedy_steps"].get<std::uint64_t>();
    CHECK(greedy > 1500);  // epsilon 0.1: about 92% are the arbiter's own choice
    CHECK(greedy < 2000);
    CHECK(a["losses_above_threshold"].get<std::uint64_t>() <= greedy);
    CHECK(a["losses_above_threshold_share"].get<double>() ==
          Approx(a["losses_above_threshold"].get<double>() / double(greedy)));
    CHECK(a["mean_loss"].get<double>() > 0);
    CHECK(a["mean_worst_module_loss"].get<double>() <= a["mean_loss"].get<double>());
    CHECK(a["penalties_possible"] == true);
    CHECK(a["surprises"].get<std::uint64_t>() <= a["penalties"].get<std::uint64_t>());
    CHECK(run_json(sid_run)["arbitration"].is_null());
  }
  SECTION("measuring changes no action, table or draw: the same summary and checkpoint") {
    TempDir dir;
    nlohmann::json measured = run_json(measured_run({"--save", dir.file("on.ckpt")}));
    std::vector<std::string> plain_args = sid_run;
    plain_args.insert(plain_args.end(), {"--save", dir.file("off.ckpt")});
    nlohmann::json plain = run_json(plain_args);
    CHECK_FALSE(measured["arbitration"].is_null());
    measured.erase("arbitration");
    plain.erase("arbitration");
    measured.erase("saved");
    plain.erase("saved");
    CHECK(measured == plain);
    CHECK(read_bytes(dir.file("on.ckpt")) == read_bytes(dir.file("off.ckpt")));
  }
  SECTION("a reward that cannot be a penalty; a run inside its warm-up") {
    CommandResult grid =
        run_rewardc(small_grid({"--steps", "3000", "--arbitration-stats", "--warmup", "0"}));
    REQUIRE(grid.exit_code == 0);
    CHECK_THAT(grid.out, Catch::Contains(" of a module's value scale; no penalty is possible in "
                                         "the reward's range; relevance 0.05, surprise "
                                         "threshold 0.1, warm-up 0 steps\n"));
    CommandResult early = run_rewardc(small_grid({"--steps", "500", "--arbitration-stats"}));
    REQUIRE(early.exit_code == 0);
    CHECK_THAT(early.out, Catch::Contains("\ndetection nothing measured: no greedy step after the "
                                          "warm-up of 10000 agent steps\n"));
    nlohmann::json j = run_json(small_grid({"--steps", "500", "--arbitration-stats"}));
    CHECK(j["arbitration"]["steps"] == 0);
    CHECK(j["arbitration"]["mean_loss"].is_null());
    CHECK(j["arbitration"]["losses_above_threshold_share"].is_null());
    CHECK(j["arbitration"]["penalties_possible"] == false);
  }
  SECTION("the warm-up counts the agent's steps, a loaded checkpoint's included") {
    TempDir dir;
    const std::string ckpt = dir.file("grid.ckpt");
    REQUIRE(run_rewardc(small_grid({"--steps", "600", "--save", ckpt})).exit_code == 0);
    nlohmann::json j = run_json(
        small_grid({"--steps", "500", "--load", ckpt, "--arbitration-stats", "--warmup", "1000"}));
    CHECK(j["arbitration"]["steps"] == 100);  // agent steps 1001 .. 1100
  }
}

TEST_CASE("run --merge auto: the merged modules in the summary and the JSON, and the bound") {
  const std::vector<std::string> args{
      "run", fruit,     "--env", "fruit",    "--steps", "20000",        "--seed",
      "1",   "--merge", "auto",  "--warmup", "1000",    "--no-progress"};
  nlohmann::json j = run_json(args);
  const nlohmann::json& m = j["merging"];
  REQUIRE(m.is_object());
  CHECK(j["arbitration"].is_object());  // merging measures
  CHECK(m["max_merged_states"] == 1000000);
  CHECK(m["mode"] == "auto");
  REQUIRE(!m["merged"].empty());
  std::uint64_t states = 0;
  for (const nlohmann::json& e : m["merged"]) {
    CHECK(e["modules"][0].get<int>() < e["modules"][1].get<int>());
    CHECK(e["names"][0].get<std::string>().rfind("eaten[", 0) == 0);
    CHECK(e["created_step"].get<std::uint64_t>() > 1000);  // not in the warm-up
    CHECK(e["active_states"] == e["loss_marks"].get<std::uint64_t>() +
                                    e["surprise_marks"].get<std::uint64_t>() +
                                    e["growth_marks"].get<std::uint64_t>());
    states += e["active_states"].get<std::uint64_t>();
  }
  CHECK(m["active_states"] == states);
  CHECK(m["refused_marks"] == 0);
  CHECK(m["first_refused_step"].is_null());
  CHECK(m["merged_decision_steps"].get<std::uint64_t>() > 0);
  // The same seed, the same merges.
  CHECK(run_json(args)["merging"] == m);

  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK(contains(text.out, fmt::format("\nmerging   {} merged modules, {} active states of at most "
                                       "1000000; merged modules decided ",
                                       m["merged"].size(), states)));
  CHECK(contains(text.out, "by a loss of "));
  // At most 20 merged modules are listed; the rest are counted.
  std::size_t listed = 0;
  for (std::size_t at = text.out.find(": created at step "); at != std::string::npos;
       at = text.out.find(": created at step ", at + 1)) {
    ++listed;
  }
  if (m["merged"].size() > 20) {
    CHECK(listed == 20);
    CHECK(contains(text.out, fmt::format("  ... and {} more, in creation order (--format json "
                                         "lists every one)\n",
                                         m["merged"].size() - 20)));
  } else {
    CHECK(listed == m["merged"].size());
  }

  std::vector<std::string> bounded = args;
  bounded.insert(bounded.end(), {"--max-merged-states", "5"});
  nlohmann::json b = run_json(bounded)["merging"];
  CHECK(b["active_states"] == 5);
  CHECK(b["refused_marks"].get<std::uint64_t>() > 0);
  CommandResult bounded_text = run_rewardc(bounded);
  CHECK(contains(bounded_text.out, "  the bound of 5 merged states stopped "));
  CHECK(contains(bounded_text.out, "raise --max-merged-states to merge there\n"));

  // --merge detected: only judged states, no growth.
  std::vector<std::string> detected = args;
  detected[9] = "detected";
  nlohmann::json d = run_json(detected)["merging"];
  CHECK(d["mode"] == "detected");
  REQUIRE(!d["merged"].empty());
  for (const nlohmann::json& e : d["merged"]) {
    CHECK(e["growth_marks"] == 0);
  }
  std::uint64_t grown = 0;
  for (const nlohmann::json& e : m["merged"]) {
    grown += e["growth_marks"].get<std::uint64_t>();
  }
  CHECK(grown > 0);
  // Without --merge, no merging object.
  CHECK(run_json({"run", fruit, "--env", "fruit", "--steps", "1000"})["merging"].is_null());
}

TEST_CASE("run --preactivate: the residual pairs merged before training, within the bound") {
  // Equation 6's grid world, approximately: every pair of goals has a residual, each pair's
  // merged module 1600 states (x, y and the two goals' flags). A bound of 5000 takes three.
  const std::vector<std::string> args{"run",
                                      source_path("examples/gridworld_all.rwd"),
                                      "--env",
                                      "gridworld",
                                      "--approximate",
                                      "--merge",
                                      "auto",
                                      "--preactivate",
                                      "--max-merged-states",
                                      "5000",
                                      "--steps",
                                      "2000",
                                      "--no-progress"};
  nlohmann::json j = run_json(args);
  const nlohmann::json& m = j["merging"];
  const nlohmann::json& p = m["preactivation"];
  REQUIRE(p.is_object());
  CHECK(p["merged_modules"] == 3);
  CHECK(p["states"] == 4800);
  CHECK(p["skipped_pairs"] == 42);
  REQUIRE(p["pairs"].size() == 45);
  CHECK(p["pairs"][0]["applied"] == true);
  CHECK(p["pairs"][0]["states"] == 1600);
  CHECK(p["pairs"][0]["added_states"] == 1600);
  CHECK(p["pairs"][0]["skipped"].is_null());
  CHECK(p["pairs"][3]["applied"] == false);
  CHECK(p["pairs"][3]["skipped"] ==
        "union of 1600 states does not fit --max-merged-states 5000 (200 left)");
  REQUIRE(m["merged"].size() >= 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const nlohmann::json& e = m["merged"][i];
    CHECK(e["modules"] == p["pairs"][i]["modules"]);
    CHECK(e["trigger"] == "residual");
    CHECK(e["created_step"] == 0);
    CHECK(e["created_before_this_run"] == false);
    CHECK(e["residual_marks"] == 1600);
    CHECK(e["discrepancy"] == p["pairs"][i]["max_abs_residual"]);
  }
  // The bound holds for the merges that follow too.
  CHECK(m["active_states"].get<std::uint64_t>() <= 5000);
  // The same seed, the same pre-activation and merges.
  CHECK(run_json(args)["merging"] == m);

  CommandResult text = run_rewardc(args);
  REQUIRE(text.exit_code == 0);
  CHECK(contains(text.out,
                 "\n  visited[0] + visited[1]: created at step 0 of 2000 by pre-activation "
                 "(residual up to "));
  CHECK(contains(text.out, ", 1600 pre-activated)\n"));
  CHECK(contains(text.out,
                 "\n  pre-activated 3 merged modules in 4800 states where the approximation's "
                 "residual is not zero; 42 of 45 residual pairs skipped\n"
                 "  skipped visited[0] + visited[4]: union of 1600 states does not fit "
                 "--max-merged-states 5000 (200 left)\n"));
  CHECK(contains(text.out, "\n  ... and 37 more skipped (--format json lists every pair)\n"));
  // Without --preactivate, nothing pre-activated and no preactivation object.
  std::vector<std::string> plain(args.begin(), args.end());
  plain.erase(std::find(plain.begin(), plain.end(), "--preactivate"));
  const nlohmann::json without = run_json(plain)["merging"];
  CHECK(without["preactivation"].is_null());
  for (const nlohmann::json& e : without["merged"]) {
    CHECK(e["trigger"] != "residual");
    CHECK(e["residual_marks"] == 0);
  }
}

TEST_CASE("run --merge auto: a spec of one module is refused, checkpoints carry the merges") {
  CommandResult one = run_rewardc(
      {"run", gridworld, "--env", "gridworld", "-D", "N=1", "--merge", "auto", "--steps", "100"});
  CHECK(one.exit_code == 1);
  CHECK(one.err ==
        "rewardc: error: --merge auto: merging needs at least two modules; this agent "
        "has 1\n");

  TempDir dir;
  const std::string checkpoint = dir.file("fruit.ckpt");
  const std::vector<std::string> base{"run", fruit,     "--env", "fruit",    "--seed",
                                      "1",   "--merge", "auto",  "--warmup", "1000"};
  std::vector<std::string> first = base;
  first.insert(first.end(), {"--steps", "20000", "--save", checkpoint});
  nlohmann::json saved = run_json(first);
  REQUIRE(!saved["merging"]["merged"].empty());
  std::vector<std::string> second = base;
  second.insert(second.end(), {"--steps", "100", "--load", checkpoint, "--eval-episodes", "0"});
  nlohmann::json loaded = run_json(second);
  // Every merged module came back, created before this run; the new run may add more.
  const nlohmann::json& before = saved["merging"]["merged"];
  const nlohmann::json& after = loaded["merging"]["merged"];
  REQUIRE(after.size() >= before.size());
  for (std::size_t i = 0; i < before.size(); ++i) {
    CHECK(after[i]["modules"] == before[i]["modules"]);
    CHECK(after[i]["created_step"] == before[i]["created_step"]);
    CHECK(after[i]["created_before_this_run"] == true);
  }
  // The loaded agent plays its evaluation as the saved one ended.
  std::vector<std::string> replay = base;
  replay.insert(replay.end(), {"--steps", "1", "--load", checkpoint});
  CHECK(run_json(replay)["evaluation"]["before"] == saved["evaluation"]["after"]);

  CommandResult off = run_rewardc(
      {"run", fruit, "--env", "fruit", "--seed", "1", "--steps", "100", "--load", checkpoint});
  CHECK(off.exit_code == 1);
  CHECK(contains(off.err, "merged modules, and this agent does not merge (merging is off)"));
  CommandResult tight =
      run_rewardc({"run", fruit, "--env", "fruit", "--seed", "1", "--steps", "100", "--load",
                   checkpoint, "--merge", "auto", "--max-merged-states", "1"});
  CHECK(tight.exit_code == 1);
  CHECK(contains(tight.err, "merged states; the bound is 1"));
}

TEST_CASE("run --approximate: the summary says approximate, and checkpoints keep the two apart",
          "[approximate]") {
  // Equation 6 over 3 goals on 5 x 5: the exact agent is one module of 200 states, the
  // approximate one three achievements of 50, each paying 1/4, with the residual 1/2 where
  // every goal is reached (tests/analyzer/approximation_test.cpp).
  const std::string all = source_path("examples/gridworld_all.rwd");
  auto args = [&](std::vector<std::string> more) {
    std::vector<std::string> a{"run", all, "--env", "gridworld", "-D", "N=3", "-D", "SIZE=5"};
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  CommandResult text = run_rewardc(args({"--steps", "20000", "--approximate"}));
  INFO(text.err);
  REQUIRE(text.exit_code == 0);
  CHECK(contains(text.out, "\nagent     3 modules in 3 groups, 600 table entries;"));
  CHECK(contains(text.out,
                 "\napprox    approximate decomposition, never proved: 1 group split into 3 "
                 "fitted modules, largest residual 0.5 of the spec's reward (rewardc analyze "
                 "--approximate says where)\n"));
  nlohmann::json approximate = run_json(args({"--steps", "20000", "--approximate"}));
  CHECK(approximate["approximation"]["splits_applied"] == 1);
  CHECK(approximate["approximation"]["fitted_modules"] == 3);
  CHECK(approximate["approximation"]["largest_residual"] == 0.5);
  // The spec's return is the spec's reward: 1 once all three goals are reached (and the
  // greedy agent reaches them).
  CHECK(approximate["evaluation"]["after"]["terminated_rate"] == 1.0);
  nlohmann::json exact = run_json(args({"--steps", "200"}));
  CHECK(exact["approximation"].is_null());
  CHECK(exact["agent"]["modules"] == 1);
  CHECK(exact["agent"]["fingerprint"] != approximate["agent"]["fingerprint"]);
  CommandResult plain = run_rewardc(args({"--steps", "200"}));
  CHECK(!contains(plain.out, "approx"));

  TempDir dir;
  const std::string checkpoint = dir.file("approximate.ckpt");
  REQUIRE(run_rewardc(args({"--steps", "500", "--approximate", "--save", checkpoint})).exit_code ==
          0);
  CommandResult into_exact = run_rewardc(args({"--steps", "10", "--load", checkpoint}));
  CHECK(into_exact.exit_code == 1);
  CHECK(contains(into_exact.err, "written for another spec"));
  // The checkpoint records its decomposition: the refusal names the option.
  CHECK_THAT(into_exact.err, Catch::EndsWith("); it was trained on the approximate "
                                             "decomposition: load it with --approximate\n"));
  CHECK(std::count(into_exact.err.begin(), into_exact.err.end(), '\n') == 1);
  CommandResult again = run_rewardc(args({"--steps", "10", "--approximate", "--load", checkpoint}));
  CHECK(again.exit_code == 0);
  CHECK(again.err.empty());
  // And the other way round.
  const std::string exact_checkpoint = dir.file("exact.ckpt");
  REQUIRE(run_rewardc(args({"--steps", "100", "--save", exact_checkpoint})).exit_code == 0);
  CommandResult into_approximate =
      run_rewardc(args({"--steps", "10", "--approximate", "--load", exact_checkpoint}));
  CHECK(into_approximate.exit_code == 1);
  CHECK_THAT(into_approximate.err, Catch::EndsWith("); it was trained on the exact decomposition: "
                                                   "load it without --approximate\n"));
}

TEST_CASE("run --replay: learns each episode again when it ends, and says so") {
  const nlohmann::json with = run_json(small_grid({"--steps", "2000", "--replay", "2"}));
  const nlohmann::json without = run_json(small_grid({"--steps", "2000"}));
  const nlohmann::json zero = run_json(small_grid({"--steps", "2000", "--replay", "0"}));
  CHECK(with["agent"]["replay"] == 2);
  CHECK(without["agent"]["replay"] == 0);
  // --replay 0 is no replay: the same run to the digit.
  CHECK(zero == without);
  // Replayed updates are not steps: the same step count, but the greedy choices that steer
  // exploration follow other values, so the episodes differ: replay reaches the goals' values
  // back to the start sooner, and the same steps finish more (shorter) episodes.
  CHECK(with["training"]["steps"] == without["training"]["steps"]);
  CHECK(with["training"] != without["training"]);
  CHECK(with["training"]["all"]["episodes"].get<int>() >
        without["training"]["all"]["episodes"].get<int>());
  CommandResult text = run_rewardc(small_grid({"--steps", "2000", "--replay", "1"}));
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("learner q, replayed 1 time, alpha 0.1"));
  CHECK_THAT(run_rewardc(small_grid({"--steps", "2000"})).out, !Catch::Contains("replayed"));
}

TEST_CASE("run --relabel: learns from every transition where the spec allows it, else refuses") {
  const std::string relabel = source_path("examples/fruit_relabel.rwd");
  const std::vector<std::string> hra{"--env",   "fruit",   "--steps",   "20000",        "--learner",
                                     "mean",    "--alpha", "1",         "--epsilon",    "1",
                                     "--gamma", "0.99",    "--arbiter", "greatest_mass"};
  std::vector<std::string> plain{"run", relabel};
  plain.insert(plain.end(), hra.begin(), hra.end());
  std::vector<std::string> relabelled = plain;
  relabelled.push_back("--relabel");
  const nlohmann::json with = run_json(relabelled);
  const nlohmann::json without = run_json(plain);
  CHECK(with["agent"]["relabel"] == true);
  CHECK(without["agent"]["relabel"] == false);
  CHECK(with["environment"]["sensors"] == "visited");
  // The same behaviour (uniformly random, the same draws): the episodes are the same, and only
  // what was learned from them differs.
  CHECK(with["training"] == without["training"]);
  CHECK(with["evaluation"]["after"] != without["evaluation"]["after"]);
  CommandResult text = run_rewardc(relabelled);
  REQUIRE(text.exit_code == 0);
  CHECK_THAT(text.out, Catch::Contains("learner mean, relabelled, alpha 1.0"));
  CHECK_THAT(text.out, Catch::Contains("(5 fruits present, visited sensors, step cap 300)"));

  // Nothing to relabel: no static sensor, or each module has its reason.
  CommandResult none = run_rewardc({"run", fruit, "--env", "fruit", "--relabel"});
  CHECK(none.exit_code == 1);
  CHECK(none.out.empty());
  CHECK(none.err ==
        "rewardc: error: --relabel: no module sees a static sensor, so there is nothing to "
        "relabel (a sensor constant within an episode is declared 'static': "
        "docs/language.md)\n");
  TempDir dir;
  std::string text_spec = read_bytes(fruit);
  const std::string present = "sensor present[i : FRUITS] : bool depends on present[i];";
  REQUIRE(text_spec.find(present) != std::string::npos);
  text_spec.replace(text_spec.find(present), present.size(),
                    "sensor present[i : FRUITS] : bool static;");
  const std::string spec = dir.file("fruit_static.rwd");
  std::ofstream(spec) << text_spec;
  CommandResult refused = run_rewardc({"run", spec, "--env", "fruit", "--relabel"});
  CHECK(refused.exit_code == 1);
  CHECK(refused.err ==
        "rewardc: error: --relabel: no module can relabel its static sensor (eaten[i]: "
        "eaten[0] depends on present[0], and likewise for the other members)\n");
}

TEST_CASE("run: an environment that ends where the spec says it cannot is an error, nothing saved",
          "[cli]") {
  TempDir dir;
  const std::string grid = read_bytes(gridworld);
  auto with_end = [&](const std::string& name, const std::string& end) {
    const std::string path = dir.file(name);
    std::string text = grid;
    const std::size_t at = text.find("terminates when");
    REQUIRE(at != std::string::npos);
    text = text.substr(0, at) + end + "\n";
    write_bytes(path, text);
    return path;
  };
  // Ends at the first goal by the spec; the world goes on.
  const std::string first = with_end("first.rwd", "terminates when visited[0];");
  const std::string checkpoint = dir.file("ck.ckpt");
  CommandResult early = run_rewardc({"run", first, "--env", "gridworld", "-D", "N=2", "-D",
                                     "SIZE=5", "--steps", "2000", "--save", checkpoint});
  CHECK(early.exit_code == 1);
  CHECK_THAT(early.err, Catch::Contains("the spec's 'terminates when' condition is true, but "
                                        "the environment went on (visited[0] = 1)"));
  CHECK_THAT(early.err, Catch::Contains("step "));
  CHECK_THAT(early.err, Catch::Contains("nothing was saved"));
  CHECK_FALSE(fs::exists(checkpoint));
  // Never ends by the spec; the world ends when both goals are visited.
  const std::string never = with_end("never.rwd", "terminates never;");
  CommandResult ended = run_rewardc(
      {"run", never, "--env", "gridworld", "-D", "N=2", "-D", "SIZE=5", "--steps", "2000"});
  CHECK(ended.exit_code == 1);
  CHECK_THAT(ended.err, Catch::Contains("the environment ended the episode, but the spec says "
                                        "'terminates never'"));
  // The shipped spec's condition is the world's: it trains.
  CommandResult shipped = run_rewardc(small_grid({"--steps", "2000"}));
  CHECK(shipped.exit_code == 0);
}

TEST_CASE("run --relabel: refused where episodes end and the spec does not say when", "[cli]") {
  TempDir dir;
  std::string text = read_bytes(source_path("examples/fruit_relabel.rwd"));
  const std::size_t at = text.find("terminates when");
  REQUIRE(at != std::string::npos);
  text = text.substr(0, at);
  const std::string spec = dir.file("undeclared.rwd");
  write_bytes(spec, text);
  CommandResult r =
      run_rewardc({"run", spec, "--env", "fruit", "--relabel", "--steps", "20000", "--seed", "1"});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("relabelling needs the spec to say when episodes end"));
  // The shipped spec says so, and relabels.
  CommandResult shipped = run_rewardc({"run", source_path("examples/fruit_relabel.rwd"), "--env",
                                       "fruit", "--relabel", "--steps", "20000", "--seed", "1"});
  INFO(shipped.err);
  CHECK(shipped.exit_code == 0);
}

TEST_CASE("run --load warns of each setting the checkpoint was trained otherwise with") {
  TempDir dir;
  const std::string checkpoint = dir.file("grid.ckpt");
  REQUIRE(run_rewardc(small_grid({"--steps", "500", "--save", checkpoint, "--eval-episodes", "0",
                                  "--arbiter", "greatest_mass"}))
              .exit_code == 0);
  // The same settings: nothing to say.
  CommandResult same =
      run_rewardc(small_grid({"--steps", "10", "--load", checkpoint, "--eval-episodes", "0",
                              "--arbiter", "greatest_mass"}));
  CHECK(same.exit_code == 0);
  CHECK(same.err.empty());
  const std::string prefix = "rewardc: warning: checkpoint '" + checkpoint + "' was trained with ";
  CommandResult gamma =
      run_rewardc(small_grid({"--steps", "10", "--load", checkpoint, "--eval-episodes", "0",
                              "--arbiter", "greatest_mass", "--gamma", "0.95"}));
  CHECK(gamma.exit_code == 0);
  CHECK(gamma.err == prefix + "gamma 0.9, this run uses 0.95\n");
  // Each difference on its own line, in the record's order; training goes on.
  CommandResult several =
      run_rewardc(small_grid({"--steps", "10", "--load", checkpoint, "--eval-episodes", "0",
                              "--learner", "sarsa", "--alpha", "1/n", "--epsilon", "0.2"}));
  CHECK(several.exit_code == 0);
  CHECK(several.err == prefix + "learner q, this run uses sarsa\n" + prefix +
                           "arbiter greatest_mass, this run uses nearest_neighbor\n" + prefix +
                           "alpha 0.1, this run uses 1/n\n" + prefix +
                           "epsilon 0.1, this run uses 0.2\n");
  CHECK(contains(several.out, "10 steps (agent total 510)"));
  // Replay, recorded as the other settings are.
  CommandResult replay =
      run_rewardc(small_grid({"--steps", "10", "--load", checkpoint, "--eval-episodes", "0",
                              "--arbiter", "greatest_mass", "--replay", "3"}));
  CHECK(replay.exit_code == 0);
  CHECK(replay.err == prefix + "replay 0, this run uses 3\n");
}

TEST_CASE("run --load warns when the checkpoint was trained for another reward") {
  TempDir dir;
  const std::string taxi = source_path("examples/taxi.rwd");
  const std::string checkpoint = dir.file("taxi.ckpt");
  REQUIRE(run_rewardc({"run", taxi, "--env", "taxi", "--steps", "500", "--eval-episodes", "0",
                       "--save", checkpoint})
              .exit_code == 0);
  const std::string warning = "rewardc: warning: checkpoint '" + checkpoint +
                              "' was trained for another reward (reward fingerprint 0x";
  CommandResult same = run_rewardc({"run", taxi, "--env", "taxi", "--steps", "10",
                                    "--eval-episodes", "0", "--load", checkpoint});
  CHECK(same.exit_code == 0);
  CHECK(!contains(same.err, warning));
  CommandResult other = run_rewardc({"run", taxi, "--env", "taxi", "-D", "DELIVERED=40", "--steps",
                                     "10", "--eval-episodes", "0", "--load", checkpoint});
  CHECK(other.exit_code == 0);
  CHECK(contains(other.err, warning));
  CHECK(contains(other.err,
                 "): its values were learned for that reward, and this run continues "
                 "from them\n"));
}

TEST_CASE("run --load of a version 3 checkpoint says its training was not recorded") {
  TempDir dir;
  const std::string checkpoint = dir.file("grid.ckpt");
  REQUIRE(run_rewardc(small_grid({"--steps", "500", "--save", checkpoint, "--eval-episodes", "0"}))
              .exit_code == 0);
  // As a build before the training record wrote it: its last 96 bytes (version 5's record)
  // cut, the header anew.
  std::string bytes = read_bytes(checkpoint);
  bytes.resize(bytes.size() - 96);
  rewardc::checkpoint_detail::Fnv1a hash;
  hash.add(reinterpret_cast<const unsigned char*>(bytes.data()) + 32, bytes.size() - 32);
  auto put = [&](std::size_t at, std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) {
      bytes[at + static_cast<std::size_t>(i)] = static_cast<char>((v >> (8 * i)) & 0xff);
    }
  };
  put(8, 3, 4);
  put(16, bytes.size() - 32, 8);
  put(24, hash.hash, 8);
  const std::string old = dir.file("v3.ckpt");
  write_bytes(old, bytes);
  CommandResult r = run_rewardc(small_grid({"--steps", "10", "--load", old, "--gamma", "0.5"}));
  CHECK(r.exit_code == 0);
  CHECK(r.err == "rewardc: warning: checkpoint '" + old +
                     "' is format version 3, which does not record how it was trained: its "
                     "settings and reward are not compared with this run's\n");
  CHECK(contains(r.out, "10 steps (agent total 510)"));
}
