// The `rewardc` command as a user runs it: exit statuses, stdin, help, -D, --set, formats.
#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "tests/support/example_specs.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::examples::fruit;
using rewardc::testing::examples::gridworld;
using rewardc::testing::examples::sid;

TEST_CASE("check accepts the three examples with a one-line summary") {
  auto grid = run_rewardc({"check", gridworld});
  CHECK(grid.exit_code == 0);
  CHECK(grid.out == "gridworld: 3 sensors, 12 slots, 4 actions\n");
  CHECK(grid.err.empty());
  auto s = run_rewardc({"check", sid});
  CHECK(s.exit_code == 0);
  CHECK(s.out == "sid: 4 sensors, 20 slots, 6 actions\n");
  auto f = run_rewardc({"check", fruit});
  CHECK(f.exit_code == 0);
  CHECK(f.out == "fruit: 4 sensors, 22 slots, 4 actions\n");
}

TEST_CASE("check with -D changes the layout") {
  auto result = run_rewardc({"check", gridworld, "-D", "N=25"});
  CHECK(result.exit_code == 0);
  CHECK(result.out == "gridworld: 3 sensors, 27 slots, 4 actions\n");
  auto joined = run_rewardc({"check", "-DN=2", gridworld});
  CHECK(joined.out == "gridworld: 3 sensors, 4 slots, 4 actions\n");
}

TEST_CASE("a -D naming no const is an error of the spec, status 1") {
  auto result = run_rewardc({"check", gridworld, "-D", "NN=3"});
  CHECK(result.exit_code == 1);
  CHECK(result.out.empty());
  CHECK(result.err == "rewardc: error: -D NN: the spec has no const 'NN'; did you mean 'N'?\n");
}

TEST_CASE("a malformed -D is a usage error, status 2") {
  auto no_value = run_rewardc({"check", gridworld, "-D", "N"});
  CHECK(no_value.exit_code == 2);
  CHECK(no_value.err == "rewardc: error: -D N: expected NAME=VALUE, as in -D N=5\n");
  auto not_number = run_rewardc({"check", gridworld, "-D", "N=ten"});
  CHECK(not_number.exit_code == 2);
  CHECK(not_number.err == "rewardc: error: -D N=ten: 'ten' is not a number\n");
}

TEST_CASE("a spec on stdin (-) is named <stdin>") {
  auto ok = run_rewardc({"check", "-"}, "task t;\naction go;\nreward = 1;\n");
  CHECK(ok.exit_code == 0);
  CHECK(ok.out == "t: 0 sensors, 0 slots, 1 action\n");
  auto bad = run_rewardc({"check", "-"}, "task t;\naction go;\nreward = 1 +;\n");
  CHECK(bad.exit_code == 1);
  CHECK(bad.out.empty());
  CHECK(bad.err ==
        "<stdin>:3:13: error: expected an operand, found ';'\n"
        " reward = 1 +;\n"
        "             ^\n");
}

TEST_CASE("errors in a spec: status 1, every error, a count") {
  auto result = run_rewardc({"check", "-"},
                            "task t;\nsensor visited[3] : bool;\naction go;\n"
                            "reward = visted[0] + unknown;\n");
  CHECK(result.exit_code == 1);
  CHECK(result.out.empty());
  CHECK(result.err.find("<stdin>:4:10: error: unknown sensor 'visted'; did you mean 'visited'?") !=
        std::string::npos);
  CHECK(result.err.find("<stdin>:4:22: error: unknown name 'unknown'") != std::string::npos);
  CHECK(result.err.find("2 errors\n") != std::string::npos);
}

TEST_CASE("a missing file is an error with status 1") {
  auto result = run_rewardc({"check", "/nonexistent/spec.rwd"});
  CHECK(result.exit_code == 1);
  CHECK(result.err ==
        "rewardc: error: cannot read '/nonexistent/spec.rwd': No such file or directory\n");
}

TEST_CASE("--help goes to stdout with status 0") {
  auto top = run_rewardc({"--help"});
  CHECK(top.exit_code == 0);
  CHECK(top.out.find("check") != std::string::npos);
  CHECK(top.out.find("eval") != std::string::npos);
  CHECK(top.err.empty());
  auto eval = run_rewardc({"eval", "--help"});
  CHECK(eval.exit_code == 0);
  CHECK(eval.out.find("--set") != std::string::npos);
  auto version = run_rewardc({"--version"});
  CHECK(version.exit_code == 0);
  CHECK(version.out.find("rewardc 0.1.0") != std::string::npos);
}

TEST_CASE("usage errors have status 2") {
  CHECK(run_rewardc({}).exit_code == 2);
  CHECK(run_rewardc({"frobnicate"}).exit_code == 2);
  CHECK(run_rewardc({"check"}).exit_code == 2);
  CHECK(run_rewardc({"check", gridworld, "--no-such-flag"}).exit_code == 2);
  auto format = run_rewardc({"eval", gridworld, "--format", "xml"});
  CHECK(format.exit_code == 2);
  CHECK(format.out.empty());
}

TEST_CASE("eval prints the reward; unset sensors take their lowest value") {
  auto zero = run_rewardc({"eval", gridworld});
  CHECK(zero.exit_code == 0);
  CHECK(zero.out == "0\n");
  auto two = run_rewardc({"eval", gridworld, "--set", "visited[2]=true", "--set", "visited[7]=1"});
  CHECK(two.out == "0.2\n");
  auto sid_result = run_rewardc(
      {"eval", sid, "--set", "road[0][0]=true", "--set", "obst[0][0]=small", "--set", "light=red"});
  CHECK(sid_result.exit_code == 0);
  CHECK(sid_result.out == "-24\n");
  // An array name sets every element; fruit pays each fruit once, on the step that eats it.
  auto all = run_rewardc({"eval", fruit, "--set", "eaten=true", "--prev", "eaten=false"});
  CHECK(all.out == "10\n");
  CHECK(run_rewardc({"eval", fruit, "--set", "eaten=true"}).out == "0\n");
}

TEST_CASE("eval --action and a reward that reads it") {
  std::string spec = "task t;\naction stay, go;\nreward = if action == stay then -0.1 else 1;\n";
  CHECK(run_rewardc({"eval", "-"}, spec).out == "-0.1\n");
  CHECK(run_rewardc({"eval", "-", "--action", "go"}, spec).out == "1\n");
  auto bad = run_rewardc({"eval", "-", "--action", "og"}, spec);
  CHECK(bad.exit_code == 2);
  CHECK(bad.err == "rewardc: error: --action og: unknown action; did you mean 'go'?\n");
}

TEST_CASE("eval --prev sets the observation before the transition") {
  const std::string spec =
      "task t;\nsensor x : 0 .. 4;\nsensor b : bool latched;\naction go;\n"
      "reward = 10 * became(b) + x - prev(x);\n";
  // Without --prev the observation is its own predecessor.
  CHECK(run_rewardc({"eval", "-", "--set", "b=true", "--set", "x=3"}, spec).out == "0\n");
  CHECK(run_rewardc({"eval", "-", "--set", "b=true", "--set", "x=3", "--prev", "b=false"}, spec)
            .out == "10\n");
  CHECK(run_rewardc({"eval", "-", "--set", "x=3", "--prev", "x=1"}, spec).out == "2\n");
  auto json = nlohmann::json::parse(
      run_rewardc({"eval", "-", "--set", "x=3", "--prev", "x=1", "--format", "json"}, spec).out);
  CHECK(json["previous_differs"]["x"] == 1);
  CHECK(json["reward"] == 2.0);
  auto bad = run_rewardc({"eval", "-", "--prev", "y=1"}, spec);
  CHECK(bad.exit_code == 2);
  CHECK(bad.err == "rewardc: error: --prev y=1: unknown sensor 'y'; the sensors are x, b\n");
  auto range = run_rewardc({"eval", "-", "--prev", "x=7"}, spec);
  CHECK(range.exit_code == 2);
  CHECK(range.err.find("--prev x=7") != std::string::npos);
}

TEST_CASE("eval --format json has the observation and the reward") {
  auto result = run_rewardc(
      {"eval", sid, "--format", "json", "--set", "obst[0][1]=large", "--action", "forward"});
  REQUIRE(result.exit_code == 0);
  auto json = nlohmann::json::parse(result.out);
  CHECK(json["task"] == "sid");
  CHECK(json["action"] == "forward");
  CHECK(json["reward"] == 0.0);
  CHECK(json["observation"]["obst[0][1]"] == "large");
  CHECK(json["observation"]["road[-1][0]"] == false);
  CHECK(json["observation"]["light_dist"] == 0);
  CHECK(json["observation"].size() == 20);
}

TEST_CASE("bad --set values are usage errors that say what is expected") {
  auto unknown = run_rewardc({"eval", gridworld, "--set", "visted[2]=true"});
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.err ==
        "rewardc: error: --set visted[2]=true: unknown sensor 'visted'; did you mean 'visited'?\n");
  // No name at all: nothing is near it, so no suggestion.
  auto nameless = run_rewardc({"eval", gridworld, "--set", "=3"});
  CHECK(nameless.exit_code == 2);
  CHECK(nameless.err ==
        "rewardc: error: --set =3: no sensor before '='; write SENSOR=VALUE, as in x=...\n");
  auto range = run_rewardc({"eval", gridworld, "--set", "x=20"});
  CHECK(range.exit_code == 2);
  CHECK(range.err == "rewardc: error: --set x=20: 'x' takes an integer in 0 .. 19\n");
  auto index = run_rewardc({"eval", gridworld, "--set", "visited[10]=true"});
  CHECK(index.exit_code == 2);
  CHECK(index.err == "rewardc: error: --set visited[10]=true: 'visited' is indexed [0 .. 9]\n");
  auto member = run_rewardc({"eval", sid, "--set", "light=blue"});
  CHECK(member.exit_code == 2);
  CHECK(member.err ==
        "rewardc: error: --set light=blue: 'light' takes one of none, green, yellow, red\n");
  auto form = run_rewardc({"eval", gridworld, "--set", "x"});
  CHECK(form.exit_code == 2);
  auto garbage_index = run_rewardc({"eval", gridworld, "--set", "visited[a]=true"});
  CHECK(garbage_index.exit_code == 2);
  CHECK(garbage_index.err ==
        "rewardc: error: --set visited[a]=true: expected integer indices, as in 'visited[0]'\n");
}

TEST_CASE("a one-line spec with a hundred thousand errors prints a bounded report") {
  // Each 'u' is an unknown name on the same 400 KB line: the report keeps the first 50
  // errors, each with a window of the line, and counts the rest.
  std::string spec = "task t; action go; reward = u";
  for (int i = 0; i < 100000; ++i) {
    spec += " + u";
  }
  spec += ";\n";
  auto result = run_rewardc({"check", "-"}, spec);
  CHECK(result.exit_code == 1);
  CHECK(result.err.size() < 20000);
  CHECK(result.err.find("<stdin>:1:29: error: unknown name 'u'") != std::string::npos);
  CHECK(result.err.find("rewardc: note: 99951 more errors not shown; only the first 50 of each "
                        "are\n100001 errors\n") != std::string::npos);
}

TEST_CASE("no -0 in eval output or in value ranges") {
  const std::string spec =
      "task t;\nsensor b : bool;\naction go;\nreward = -5 * b;\n";  // -5 * 0 is -0
  auto text = run_rewardc({"eval", "-", "--set", "b=false"}, spec);
  CHECK(text.exit_code == 0);
  CHECK(text.out == "0\n");
  auto json = run_rewardc({"eval", "-", "--set", "b=false", "--format", "json"}, spec);
  CHECK_THAT(json.out, Catch::Contains("\"reward\": 0.0"));
  auto report = run_rewardc({"analyze", "-"}, spec);
  CHECK_THAT(report.out, Catch::Contains("reward    -5 .. 0, non-positive"));
  CHECK_THAT(report.out, !Catch::Contains("-0"));
}

TEST_CASE("the small things: equal sizes, singulars, a directory, -D literals") {
  // One module over every sensor: modular and monolithic tables are the same size.
  auto same = run_rewardc({"analyze", "-"}, "task t;\nsensor a : bool;\naction go;\nreward = a;\n");
  CHECK_THAT(same.out, Catch::Contains("(the same size)"));
  CHECK_THAT(same.out, !Catch::Contains("1.0x"));
  CHECK_THAT(same.out, Catch::Contains("monolithic   2 states x 1 action = 2 entries"));
  auto single =
      run_rewardc({"analyze", "-"},
                  "task t;\nsensor a : 0 .. 0;\naction go, stay;\nreward = a + (action == go);\n");
  CHECK_THAT(single.out, Catch::Contains("1 state x 2 actions"));
  // A module's table line counts states as the monolithic line does ('1 x 2 actions' was it).
  CHECK_THAT(same.out, Catch::Contains("  table     2 states x 1 action = 2 entries, 8 bytes\n"));
  auto action_only = run_rewardc(
      {"analyze", "-"},
      "task t;\nsensor a : 0 .. 3;\naction go, stay;\nreward = if action == go then 1 else 0;\n");
  CHECK_THAT(action_only.out,
             Catch::Contains("  table     1 state x 2 actions = 2 entries, 8 bytes\n"));
  auto directory = run_rewardc({"check", "/tmp"});
  CHECK(directory.exit_code == 1);
  CHECK_THAT(directory.err, Catch::Contains("rewardc: error: cannot read '/tmp': Is a directory"));
  for (const char* value : {"N=.5", "N=3.", "N=+2", "N=0x10", "N=inf", "N=1e", "N=-"}) {
    auto r = run_rewardc({"check", gridworld, "-D", value});
    INFO(value);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("is not a number"));
  }
  for (const char* value : {"N=3", "N=-2", "N=2.5", "N=1e1", "N=2E+0"}) {
    auto r = run_rewardc({"check", gridworld, "-D", value});
    INFO(value);
    CHECK_THAT(r.err, !Catch::Contains("is not a number"));
  }
}

TEST_CASE("check: a spec saved with a UTF-8 byte order mark", "[check]") {
  // It was reported as an invisible non-ASCII character at 1:1.
  auto ok = run_rewardc({"check", "-"},
                        "\xEF\xBB\xBFtask t;\nsensor a : 0 .. 3;\naction go;\nreward = a;\n");
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
  CHECK(ok.err.empty());
  auto bad = run_rewardc({"check", "-"}, "\xEF\xBB\xBFtask 3;\n");
  CHECK(bad.exit_code == 1);
  CHECK_THAT(bad.err, Catch::StartsWith("<stdin>:1:6: error:"));
  CHECK_THAT(bad.err, !Catch::Contains("\xEF\xBB\xBF"));
}

TEST_CASE("a -D override replaces a const array whole; a wrong count or kind names the -D") {
  const std::string language = source_path("tests/codegen/specs/language.rwd");
  auto plain = run_rewardc({"eval", language});
  CHECK(plain.exit_code == 0);
  CHECK(plain.out == "5\n");  // M = W[1] * 2 with W[1] = 2.5
  auto replaced = run_rewardc({"eval", language, "-D", "W={1, 3, -3, 0.1}"});
  CHECK(replaced.exit_code == 0);
  CHECK(replaced.out == "6\n");
  auto short_array = run_rewardc({"eval", language, "-D", "W={1,3}"});
  CHECK(short_array.exit_code == 1);
  CHECK(short_array.err == "rewardc: error: -D W: 'W' has 4 elements, but 2 values are given\n");
  auto scalar = run_rewardc({"check", language, "-D", "W=2"});
  CHECK(scalar.exit_code == 1);
  CHECK(scalar.err ==
        "rewardc: error: -D W: 'W' is a const array of 4 values; give them all, as in -D "
        "'W={...}'\n");
  auto array_for_const = run_rewardc({"check", language, "-D", "N={1,2}"});
  CHECK(array_for_const.exit_code == 1);
  CHECK(array_for_const.err ==
        "rewardc: error: -D N: 'N' is a const, not a const array; give one number, as in -D "
        "N=3\n");
  auto not_number = run_rewardc({"check", language, "-D", "W={1,x}"});
  CHECK(not_number.exit_code == 2);
  CHECK(not_number.err == "rewardc: error: -D W={1,x}: 'x' is not a number\n");
  auto unclosed = run_rewardc({"check", language, "-D", "W={1,2"});
  CHECK(unclosed.exit_code == 2);
  CHECK(unclosed.err ==
        "rewardc: error: -D W={1,2: an array's values end with '}', as in -D W={1,2}\n");
}
