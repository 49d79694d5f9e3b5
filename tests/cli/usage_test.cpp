// Usage errors as a user meets them: one line `rewardc: error: ...` naming the bad word, with
// the closest command or option suggested, and exit status 2; integer options parsed exactly.
#include <catch2/catch.hpp>

#include <string>
#include <utility>
#include <vector>

#include "tests/support/example_specs.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::CommandResult;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::examples::gridworld;

namespace {

struct Case {
  std::vector<std::string> args;
  std::string message;  // the whole of stderr
};

void check_usage_errors(const std::vector<Case>& cases) {
  for (const Case& c : cases) {
    CommandResult r = run_rewardc(c.args);
    std::string shown;
    for (const std::string& a : c.args) {
      shown += " " + a;
    }
    INFO("rewardc" << shown);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(r.err == c.message);
  }
}

}  // namespace

TEST_CASE("usage: an unknown command is named, with the closest one suggested") {
  check_usage_errors({
      {{"anlyze", gridworld},
       "rewardc: error: unknown command 'anlyze'; did you mean 'analyze'?\n"},
      {{"compil", gridworld},
       "rewardc: error: unknown command 'compil'; did you mean 'compile'?\n"},
      {{"frobnicate", gridworld}, "rewardc: error: unknown command 'frobnicate'\n"},
      {{}, "rewardc: error: expected a command: check, eval, analyze, run, explain or compile\n"},
  });
}

TEST_CASE("usage: an unknown option is named, with the closest one suggested when close") {
  check_usage_errors({
      {{"analyze", "--seeed", "3", gridworld},
       "rewardc: error: unknown option '--seeed' for analyze; did you mean '--seed'?\n"},
      {{"analyze", gridworld, "--seeed=3"},
       "rewardc: error: unknown option '--seeed' for analyze; did you mean '--seed'?\n"},
      {{"analyze", gridworld, "--fromat", "json"},
       "rewardc: error: unknown option '--fromat' for analyze; did you mean '--format'?\n"},
      {{"check", gridworld, "--no-such-flag"},
       "rewardc: error: unknown option '--no-such-flag' for check\n"},
      {{"check", gridworld, "--seed", "3"}, "rewardc: error: unknown option '--seed' for check\n"},
      {{"analyze", gridworld, "-q"}, "rewardc: error: unknown option '-q' for analyze\n"},
      {{"compile", gridworld, "-o", "-", "--namespce", "x"},
       "rewardc: error: unknown option '--namespce' for compile; did you mean '--namespace'?\n"},
      {{"eval", gridworld, "--actoin", "up"},
       "rewardc: error: unknown option '--actoin' for eval; did you mean '--action'?\n"},
      {{"--verison"}, "rewardc: error: unknown option '--verison'; did you mean '--version'?\n"},
  });
}

TEST_CASE("usage: CLI11's own errors are one line in the same form") {
  check_usage_errors({
      {{"check"}, "rewardc: error: check needs SPEC: the spec file, or - for stdin\n"},
      {{"compile", gridworld}, "rewardc: error: compile needs --output: the header to write, or - for stdout\n"},
      {{"check", gridworld, "extra"}, "rewardc: error: unexpected argument 'extra' for check\n"},
      {{"analyze", gridworld, "--seed"}, "rewardc: error: --seed needs a value\n"},
      {{"analyze", gridworld, "--seed", "1", "--seed", "2"},
       "rewardc: error: --seed is given more than once\n"},
      {{"eval", gridworld, "--format", "xml"},
       "rewardc: error: --format xml: expected text or json\n"},
      {{"analyze", gridworld, "--format", "jsn"},
       "rewardc: error: --format jsn: expected text, json or dot; did you mean 'json'?\n"},
      {{"analyze", gridworld, "--arbiter", "max"},
       "rewardc: error: --arbiter max: expected nearest_neighbor, greatest_mass or "
       "min_worst_loss\n"},
      {{"compile", gridworld, "-o", "-", "--learner", "sarso"},
       "rewardc: error: --learner sarso: expected q, sarsa, global_greedy or mean; did you mean "
       "'sarsa'?\n"},
  });
}

TEST_CASE("usage: --seed takes exactly a 64-bit unsigned integer") {
  const std::string range = "expected an integer in 0 .. 18446744073709551615\n";
  check_usage_errors({
      {{"analyze", gridworld, "--seed", "-1"}, "rewardc: error: --seed -1: " + range},
      {{"analyze", gridworld, "--seed", "2^64"}, "rewardc: error: --seed 2^64: " + range},
      {{"analyze", gridworld, "--seed", "18446744073709551616"},
       "rewardc: error: --seed 18446744073709551616: " + range},
      {{"analyze", gridworld, "--seed", "1e6"}, "rewardc: error: --seed 1e6: " + range},
      {{"analyze", gridworld, "--seed", "+5"}, "rewardc: error: --seed +5: " + range},
      {{"analyze", gridworld, "--seed", " 5"}, "rewardc: error: --seed ' 5': " + range},
      {{"analyze", gridworld, "--seed="}, "rewardc: error: --seed needs a value\n"},
      {{"run", gridworld, "--env", "gridworld", "--seed", "-1"},
       "rewardc: error: --seed -1: " + range},
  });
  CommandResult largest = run_rewardc({"analyze", gridworld, "--seed", "18446744073709551615"});
  CHECK(largest.exit_code == 0);
  CHECK(largest.err.find("error") == std::string::npos);
}

TEST_CASE("usage: --max-states takes an integer or 2^K, the same for every command") {
  const std::string range =
      "expected an integer in 1 .. 18446744073709551615, or 2^K with K in 0 .. 63\n";
  for (std::vector<std::string> command :
       {std::vector<std::string>{"analyze", gridworld},
        std::vector<std::string>{"compile", gridworld, "-o", "-"},
        std::vector<std::string>{"run", gridworld, "--env", "gridworld", "--steps", "10"}}) {
    for (const char* value : {"0", "2^64", "2^x", "-5", "1e6", "18446744073709551616"}) {
      std::vector<std::string> args = command;
      args.insert(args.end(), {"--max-states", value});
      check_usage_errors(
          {{args, "rewardc: error: --max-states " + std::string(value) + ": " + range}});
    }
  }
}

TEST_CASE("usage: errors of the spec keep status 1") {
  CommandResult missing = run_rewardc({"analyze", "/nonexistent/spec.rwd", "--seed", "3"});
  CHECK(missing.exit_code == 1);
  CHECK(missing.err ==
        "rewardc: error: cannot read '/nonexistent/spec.rwd': No such file or directory\n");
  CommandResult bad = run_rewardc({"check", "-"}, "task t;\naction go;\nreward = 1 +;\n");
  CHECK(bad.exit_code == 1);
}

TEST_CASE("usage: --help still prints to stdout with status 0") {
  for (const auto& args :
       {std::vector<std::string>{"--help"}, std::vector<std::string>{"run", "--help"},
        std::vector<std::string>{"analyze", gridworld, "--help"}}) {
    CommandResult r = run_rewardc(args);
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());
    CHECK(r.out.find("Usage:") != std::string::npos);
  }
}

TEST_CASE("usage: --fit-weight needs --approximate and a positive weight on names of the spec") {
  const std::string all = source_path("examples/gridworld_all.rwd");
  const std::string prefix = "rewardc: error: --fit-weight ";
  check_usage_errors({
      {{"analyze", all, "--fit-weight", "10:visited=true"},
       "rewardc: error: --fit-weight needs --approximate\n"},
      {{"run", all, "--env", "gridworld", "--fit-weight", "10:visited=true"},
       "rewardc: error: --fit-weight needs --approximate\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "10"},
       prefix + "10: expected WEIGHT:NAME=VALUE[,NAME=VALUE...], such as '10:visited=true'\n"},
      {{"compile", all, "-o", "-", "--approximate", "--fit-weight", "x:visited=true"},
       prefix + "x:visited=true: the weight 'x' is not a positive number\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "0:visited=true"},
       prefix + "0:visited=true: the weight '0' is not a positive number\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "-1:x=3"},
       prefix + "-1:x=3: the weight '-1' is not a positive number\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "10:visted=true"},
       prefix + "10:visted=true: unknown sensor 'visted'; did you mean 'visited'?\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "10:x=3,visited[12]=true"},
       prefix + "10:x=3,visited[12]=true: 'visited' is indexed [0 .. 9]\n"},
      {{"analyze", all, "--approximate", "--fit-weight", "10:visited=3"},
       prefix + "10:visited=3: 'visited' takes true or false\n"},
  });
}
