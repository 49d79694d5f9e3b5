// `rewardc compile` as a user runs it: the header written whole or not at all, stdout, the
// options and their errors, name clashes, and generated headers that compile cleanly under
// g++ and clang++ with every warning an error, two of them in one translation unit.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <catch2/catch.hpp>

#include "tests/support/example_specs.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::read_file;
using rewardc::testing::run_command;
using rewardc::testing::run_rewardc;
using rewardc::testing::source_path;
using rewardc::testing::TempDir;
using rewardc::testing::examples::gridworld;
using rewardc::testing::examples::sid;

namespace {

namespace fs = std::filesystem;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
}

std::size_t file_count(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) {
    ++n;
  }
  return n;
}

}  // namespace

TEST_CASE("compile: writes the header, or stdout with -o -", "[compile]") {
  TempDir dir("rewardc_compile_test_out");
  fs::path out = dir.path / "agent.hpp";
  auto r = run_rewardc({"compile", gridworld, "-o", out.string()});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());
  std::string header = read_file(out);
  CHECK_THAT(header, Catch::Contains("namespace gridworld {"));
  CHECK_THAT(header, Catch::Contains("using Agent = rewardc::ModularAgent<Modules>;"));
  CHECK(file_count(dir.path) == 1);

  auto to_stdout = run_rewardc({"compile", gridworld, "-o", "-"});
  CHECK(to_stdout.exit_code == 0);
  CHECK(to_stdout.out == header);

  auto defined =
      run_rewardc({"compile", gridworld, "-D", "N=3", "-o", "-", "--namespace", "lab::grid3",
                   "--arbiter", "greatest_mass", "--learner", "global_greedy"});
  REQUIRE(defined.exit_code == 0);
  CHECK_THAT(defined.out, Catch::Contains("namespace lab::grid3 {"));
  CHECK_THAT(defined.out, Catch::Contains("family_size = 3;"));
  CHECK_THAT(defined.out, Catch::Contains("ArbiterKind::greatest_mass"));
  CHECK_THAT(defined.out, Catch::Contains("LearnerKind::global_greedy"));
  auto mean = run_rewardc({"compile", gridworld, "-o", "-", "--learner", "mean"});
  REQUIRE(mean.exit_code == 0);
  CHECK_THAT(mean.out, Catch::Contains("config.learner.kind = rewardc::LearnerKind::mean;"));
}

TEST_CASE("compile: nothing is written when anything fails", "[compile]") {
  TempDir dir("rewardc_compile_test_fail");
  fs::path out = dir.path / "agent.hpp";
  write_file(out, "previous\n");
  fs::path bad = dir.path / "bad.rwd";
  write_file(bad, "task t;\nsensor a : bool;\naction go;\nreward = b;\n");
  auto spec_error = run_rewardc({"compile", bad.string(), "-o", out.string()});
  CHECK(spec_error.exit_code == 1);
  CHECK_THAT(spec_error.err, Catch::Contains("bad.rwd:4:10: error: unknown name 'b'"));
  auto too_big = run_rewardc({"compile", sid, "-o", out.string(), "--namespace", "1x"});
  CHECK(too_big.exit_code == 2);
  CHECK_THAT(too_big.err, Catch::Contains("--namespace 1x"));
  CHECK(read_file(out) == "previous\n");
  CHECK(file_count(dir.path) == 2);  // bad.rwd and the untouched header, no temporary
}

TEST_CASE("compile: usage errors", "[compile]") {
  CHECK(run_rewardc({"compile", gridworld}).exit_code == 2);  // -o is required
  CHECK(run_rewardc({"compile", gridworld, "-o", "-", "--learner", "td"}).exit_code == 2);
  CHECK(run_rewardc({"compile", gridworld, "-o", "-", "--arbiter", "max"}).exit_code == 2);
  for (const char* ns : {"class", "a::", "::a", "a-b", "_x", "a__b"}) {
    auto r = run_rewardc({"compile", gridworld, "-o", "-", "--namespace", ns});
    INFO(ns);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
  }
}

TEST_CASE("compile: names that mangle alike are refused where declared", "[compile]") {
  TempDir dir("rewardc_compile_test_clash");
  fs::path spec = dir.path / "clash.rwd";
  write_file(spec,
             "task t;\nsensor class : bool;\nsensor class_ : bool;\naction go;\n"
             "reward = class + class_;\n");
  auto r = run_rewardc({"compile", spec.string(), "-o", "-"});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("clash.rwd:3:8: error: sensors 'class' and 'class_' both "
                                    "become 'class_' in C++; rename one"));
  CHECK(r.out.empty());
}

TEST_CASE("a constant reward has no agent: analyze, compile and run agree", "[compile]") {
  // analyze used to print a report of 0 modules with an arbiter chosen for them, and exit 0.
  const std::string spec = "task still;\nsensor x : 0 .. 4;\naction go;\nreward = 3;\n";
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"analyze", "-"},
        {"analyze", "-", "--format", "json"},
        {"compile", "-", "-o", "-"},
        {"run", "-", "--env", "gridworld", "--steps", "10"}}) {
    INFO(args[0]);
    auto r = run_rewardc(args, spec);
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("<stdin>:1:6: error: the reward is constant: no module has "
                                      "anything to learn, so there is no agent to generate or "
                                      "train"));
    CHECK_THAT(r.err, Catch::Contains("warning: constant term: its value 3"));
    CHECK(r.out.empty());
  }
}

// A compile-only check: the same whatever this build's flags, so only where they are on
// (REWARDC_COMPILE_CHECKS, off in the sanitizer pass).
#if REWARDC_COMPILE_CHECKS
TEST_CASE("compile: headers compile cleanly with g++ and clang++, two in one unit", "[compile]") {
  TempDir dir("rewardc_compile_test_cxx");
  std::string includes;
  for (const auto& [spec, ns] : std::vector<std::pair<std::string, std::string>>{
           {gridworld, "g"},
           {sid, "s"},
           {source_path("examples/fruit.rwd"), "f"},
           {source_path("tests/codegen/specs/names.rwd"), ""},
           {source_path("tests/codegen/specs/constructs.rwd"), ""},
           {source_path("tests/codegen/specs/ranges.rwd"), ""},
           {source_path("examples/taxi.rwd"), ""},
           {source_path("examples/weighted_grid.rwd"), ""},
           {source_path("examples/key_door.rwd"), ""},
           {source_path("examples/robot_battery.rwd"), ""}}) {
    fs::path header = dir.path / (fs::path(spec).stem().string() + ".hpp");
    std::vector<std::string> args{"compile", spec, "-o", header.string()};
    if (!ns.empty()) {
      args.insert(args.end(), {"--namespace", ns});
    }
    REQUIRE(run_rewardc(args).exit_code == 0);
    includes += "#include \"" + header.string() + "\"\n";
  }
  fs::path unit = dir.path / "unit.cpp";
  write_file(unit,
             includes +
                 "static_assert(ranges::Modules::reward_range(1, 5).low == -9.0);\n"
                 "static_assert(ranges::Modules::reward_range(0, 5).high == 6.0);\n"
                 "int main() {\n"
                 "  std::int32_t obs[64] = {};\n"
                 "  auto a = g::make_agent(g::layout());\n"
                 "  auto b = s::make_agent(s::layout());\n"
                 "  return static_cast<int>(g::reward(obs, 0) + s::reward(obs, 1) +\n"
                 "      f::module_reward(0, obs, 0) + class_::reward(obs, 0) +\n"
                 "      constructs::reward(obs, 2) + ranges::module_reward_range(7).low) +\n"
                 "      a.action_count() + b.action_count() +\n"
                 "      static_cast<int>(taxi::reward(obs, 5) +\n"
                 "      weighted_grid::module_reward(9, obs, 0) + key_door::reward(obs, 4) +\n"
                 "      robot_battery::module_reward(47, obs, 0)) +\n"
                 "      robot_battery::make_agent(robot_battery::layout()).action_count();\n"
                 "}\n");
  for (const char* compiler : {"/usr/bin/g++", "/usr/bin/clang++"}) {
    if (!fs::exists(compiler)) {
      WARN(compiler << " is not installed; skipped");
      continue;
    }
    DYNAMIC_SECTION(compiler) {
      auto r = run_command({compiler, "-std=c++20", "-fsyntax-only", "-Wall", "-Wextra",
                            "-Wpedantic", "-Werror", "-I" + source_path("runtime/include"),
                            unit.string()});
      INFO(r.err);
      CHECK(r.exit_code == 0);
      CHECK(r.err.empty());
    }
  }
}
#endif

TEST_CASE("compile --approximate: the generated agent pre-activates as rewardc run does",
          "[compile]") {
  // Equation 6's grid world: 45 residual pairs of 1600 states each; a bound of 5000 takes the
  // first three, as `run --preactivate` does (run_test.cpp).
  TempDir dir("rewardc_compile_test_preactivate");
  const fs::path header = dir.path / "all.hpp";
  REQUIRE(run_rewardc({"compile", source_path("examples/gridworld_all.rwd"), "--approximate", "-o",
                       header.string(), "--namespace", "all"})
              .exit_code == 0);
  const fs::path unit = dir.path / "unit.cpp";
  write_file(unit, "#include \"" + header.string() +
                       "\"\n"
                       "#include <cstdio>\n"
                       "int main() {\n"
                       "  rewardc::AgentConfig config = all::default_config();\n"
                       "  config.arbitration.enabled = true;\n"
                       "  config.merge.enabled = true;\n"
                       "  config.merge.max_merged_states = 5000;\n"
                       "  auto agent = all::make_agent(all::layout(), config);\n"
                       "  std::size_t skipped = 0;\n"
                       "  for (const auto& o : all::preactivate(agent)) {\n"
                       "    skipped += o.applied ? 0 : 1;\n"
                       "  }\n"
                       "  std::printf(\"%zu pairs, %zu skipped\\n\", all::residual_regions.size(), "
                       "skipped);\n"
                       "  for (const auto& m : agent.merged_modules()) {\n"
                       "    std::printf(\"%u %u %s %llu\\n\", m.first, m.second,\n"
                       "                rewardc::merge_trigger_name(m.trigger),\n"
                       "                static_cast<unsigned long long>(m.residual_marks));\n"
                       "  }\n"
                       "  const auto& t = agent.merged_table();\n"
                       "  for (std::uint32_t r : {0u, 1599u, 1600u, 4799u}) {\n"
                       "    std::printf(\"%u %llu %llu\\n\", t.key(r).merged,\n"
                       "                static_cast<unsigned long long>(t.key(r).first),\n"
                       "                static_cast<unsigned long long>(t.key(r).second));\n"
                       "  }\n"
                       "}\n");
  const fs::path program = dir.path / "unit";
  auto built =
      run_command({"/usr/bin/g++", "-std=c++20", "-O1", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                   "-ffp-contract=off", "-I" + source_path("runtime/include"), unit.string(),
                   "-o", program.string()});
  INFO(built.err);
  REQUIRE(built.exit_code == 0);
  auto ran = run_command({program.string()});
  REQUIRE(ran.exit_code == 0);
  // Module visited[i] sees x, y and visited[i] (state (x * 20 + y) * 2 + visited[i]): every
  // union state, in order of the pair of states, the lower module's first.
  CHECK(ran.out ==
        "45 pairs, 42 skipped\n"
        "0 1 residual 1600\n"
        "0 2 residual 1600\n"
        "0 3 residual 1600\n"
        "0 0 0\n"
        "0 799 799\n"
        "1 0 0\n"
        "2 799 799\n");
}

TEST_CASE("compile: -o writes into what it names: links, devices and FIFOs survive",
          "[compile][output]") {
  TempDir dir("rewardc_compile_test_outputs");
  SECTION("a symlink is followed and its target replaced") {
    fs::path target = dir.path / "real.hpp";
    fs::path link = dir.path / "link.hpp";
    write_file(target, "previous\n");
    fs::create_symlink("real.hpp", link);  // relative, against the link's folder
    auto r = run_rewardc({"compile", gridworld, "-o", link.string()});
    REQUIRE(r.exit_code == 0);
    CHECK(fs::is_symlink(link));
    CHECK_THAT(read_file(target), Catch::Contains("#pragma once"));
    CHECK(file_count(dir.path) == 2);  // no temporary left beside either
  }
  SECTION("a dangling symlink creates its target") {
    fs::path link = dir.path / "dangling.hpp";
    fs::create_symlink(dir.path / "new.hpp", link);
    REQUIRE(run_rewardc({"compile", gridworld, "-o", link.string()}).exit_code == 0);
    CHECK(fs::is_symlink(link));
    CHECK_THAT(read_file(dir.path / "new.hpp"), Catch::Contains("#pragma once"));
  }
  SECTION("a character device is written, not replaced") {
    // As root, renaming a temporary over /dev/null replaced the system's /dev/null.
    auto r = run_rewardc({"compile", gridworld, "-o", "/dev/null"});
    CHECK(r.exit_code == 0);
    CHECK(r.err.empty());
    CHECK(fs::is_character_file("/dev/null"));
    auto analyze = run_rewardc({"analyze", gridworld, "-o", "/dev/null"});
    CHECK(analyze.exit_code == 0);
    CHECK(fs::is_character_file("/dev/null"));
  }
  SECTION("a FIFO is written, and stays a FIFO") {
    fs::path fifo = dir.path / "pipe";
    REQUIRE(mkfifo(fifo.c_str(), 0600) == 0);
    std::string received;
    std::thread reader([&] {
      std::ifstream in(fifo, std::ios::binary);
      std::ostringstream buffer;
      buffer << in.rdbuf();
      received = buffer.str();
    });
    auto r = run_rewardc({"compile", gridworld, "-o", fifo.string()});
    reader.join();
    CHECK(r.exit_code == 0);
    CHECK(fs::is_fifo(fifo));
    CHECK_THAT(received, Catch::Contains("#pragma once"));
  }
  SECTION("a directory is an error") {
    auto r = run_rewardc({"compile", gridworld, "-o", dir.path.string()});
    CHECK(r.exit_code == 1);
    CHECK_THAT(r.err, Catch::Contains("Is a directory"));
  }
}

TEST_CASE("compile: -o naming an input is refused before anything is written",
          "[compile][output]") {
  TempDir dir("rewardc_compile_test_input");
  fs::path spec = dir.path / "g.rwd";
  const std::string text = read_file(gridworld);
  write_file(spec, text);
  fs::path alias = dir.path / "alias.rwd";
  fs::create_symlink(spec, alias);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"compile", spec.string(), "-o", spec.string()},
        std::vector<std::string>{"compile", spec.string(), "-o", alias.string()},
        std::vector<std::string>{"analyze", spec.string(), "-o", spec.string()},
        std::vector<std::string>{"run", spec.string(), "--env", "gridworld", "--steps", "10", "-o",
                                 (dir.path / "." / "g.rwd").string()}}) {
    auto r = run_rewardc(args);
    INFO(args[0] << " " << args.back());
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("rewardc: error: -o '"));
    CHECK_THAT(r.err, Catch::Contains("is the input"));
    CHECK(read_file(spec) == text);
  }
}

TEST_CASE("compile: -o /dev/null and -o /dev/stdout for a user who cannot create files in /dev",
          "[compile][output]") {
  if (geteuid() != 0 || !fs::exists("/usr/bin/setpriv")) {
    SUCCEED("needs root to run rewardc as another user");
    return;
  }
  auto as_nobody = [](const std::string& output) {
    return run_command({"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups",
                        REWARDC_BINARY, "compile", gridworld, "-o", output});
  };
  auto to_null = as_nobody("/dev/null");
  CHECK(to_null.exit_code == 0);
  CHECK(to_null.err.empty());
  auto to_stdout = as_nobody("/dev/stdout");
  CHECK(to_stdout.exit_code == 0);
  CHECK_THAT(to_stdout.out, Catch::Contains("#pragma once"));
  CHECK(fs::is_character_file("/dev/null"));
}

TEST_CASE("compile and run take --max-states as analyze does", "[compile]") {
  TempDir dir("rewardc_compile_test_max_states");
  fs::path spec = dir.path / "big.rwd";
  // One module of 8,192 x 4,096 = 2^25 states: over the default 2^24.
  write_file(spec,
             "task big;\nsensor x : 0 .. 8191;\nsensor y : 0 .. 4095;\naction up, down, left, "
             "right;\nreward = x * y / 1000;\n");
  for (const char* command : {"analyze", "compile", "run"}) {
    INFO(command);
    std::vector<std::string> args{command, spec.string(), "-o", "-"};
    if (std::string(command) == "run") {
      args.insert(args.end(), {"--env", "gridworld", "--steps", "10"});
    }
    auto refused = run_rewardc(args);
    CHECK(refused.exit_code == 1);
    CHECK_THAT(refused.err, Catch::Contains("raise --max-states"));
    args.insert(args.end(), {"--max-states", "2^26"});
    auto raised = run_rewardc(args);
    CHECK_THAT(raised.err, !Catch::Contains("--max-states"));
    if (std::string(command) != "run") {  // run then stops at the grid world's layout
      CHECK(raised.exit_code == 0);
    }
    args.back() = "2^x";
    CHECK(run_rewardc(args).exit_code == 2);
  }
}

TEST_CASE("compile: reward ranges keep the header the size of the spec unless they must not",
          "[compile]") {
  auto lines = [](const std::vector<std::string>& args) {
    auto r = run_rewardc(args);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    return std::count(r.out.begin(), r.out.end(), '\n');
  };
  // The grid world's members share one range: the header does not grow with N.
  CHECK(lines({"compile", gridworld, "-D", "N=10", "-o", "-"}) ==
        lines({"compile", gridworld, "-D", "N=1000", "-o", "-"}));
  // ranges.rwd: g's ranges are affine in the member and k's shared, so only h's table grows,
  // one line per member.
  const std::string ranges = source_path("tests/codegen/specs/ranges.rwd");
  CHECK(lines({"compile", ranges, "-D", "N=60", "-o", "-"}) ==
        lines({"compile", ranges, "-D", "N=6", "-o", "-"}) + 54);
}

TEST_CASE("compile --relabel: the default configuration relabels, where the spec allows it",
          "[compile]") {
  const std::string relabel = source_path("examples/fruit_relabel.rwd");
  auto header = run_rewardc({"compile", relabel, "-o", "-", "--relabel", "--learner", "mean"});
  INFO(header.err);
  REQUIRE(header.exit_code == 0);
  CHECK_THAT(header.out, Catch::Contains("  config.relabel = true;\n"));
  CHECK_THAT(header.out, Catch::Contains("  static constexpr bool relabels = true;\n"));
  // Without the flag the header still names the slots; the default configuration does not
  // relabel.
  auto plain = run_rewardc({"compile", relabel, "-o", "-"});
  REQUIRE(plain.exit_code == 0);
  CHECK_THAT(plain.out, Catch::Contains("  static constexpr bool relabels = true;\n"));
  CHECK(plain.out.find("config.relabel") == std::string::npos);

  auto sarsa = run_rewardc({"compile", relabel, "-o", "-", "--relabel", "--learner", "sarsa"});
  CHECK(sarsa.exit_code == 2);
  CHECK(sarsa.out.empty());
  CHECK(sarsa.err ==
        "rewardc: error: --relabel needs --learner q or mean, not sarsa: a relabelled transition "
        "is another state's, and sarsa bootstraps on the action the agent chooses in the real "
        "one\n");
  auto none = run_rewardc({"compile", gridworld, "-o", "-", "--relabel"});
  CHECK(none.exit_code == 1);
  CHECK(none.out.empty());
  CHECK_THAT(none.err, Catch::Contains("--relabel: no module sees a static sensor"));

  // --replay: the default configuration replays, with relabelling or without; the same
  // checks as run's.
  auto replayed = run_rewardc(
      {"compile", relabel, "-o", "-", "--relabel", "--replay", "4", "--learner", "mean"});
  INFO(replayed.err);
  REQUIRE(replayed.exit_code == 0);
  CHECK_THAT(replayed.out, Catch::Contains("  config.relabel = true;\n  config.replay = 4;\n"));
  CHECK_THAT(replayed.out, Catch::Contains("the --learner, --relabel and --replay 4.\n"));
  CHECK(plain.out.find("config.replay") == std::string::npos);
  auto zero = run_rewardc({"compile", relabel, "-o", "-", "--replay", "0"});
  REQUIRE(zero.exit_code == 0);
  CHECK(zero.out == plain.out);
  for (const auto& [args, message] :
       {std::pair<std::vector<std::string>, std::string>{
            {"--replay", "101"}, "rewardc: error: --replay 101: expected an integer in 0 .. 100\n"},
        {{"--replay", "1", "--learner", "sarsa"},
         "rewardc: error: --replay needs --learner q or mean, not sarsa: sarsa bootstraps on the "
         "action the agent chose when it learned, which a replayed update does not have\n"}}) {
    std::vector<std::string> full{"compile", relabel, "-o", "-"};
    full.insert(full.end(), args.begin(), args.end());
    auto refused = run_rewardc(full);
    CHECK(refused.exit_code == 2);
    CHECK(refused.out.empty());
    CHECK(refused.err == message);
  }
}
