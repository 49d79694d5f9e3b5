// The bad-input suite: every spec in tests/bad_input/cases/ must be refused, with exactly the
// diagnostics in its golden `.err` file. A few pathological inputs are generated here instead
// of being stored (10^5 nested parentheses), and a few checks make sure that what the
// compiler refuses is not also something it should accept.
//
// To regenerate the goldens after an intended change of wording, run the test with
// REWARDC_UPDATE_GOLDEN=1 and review the diff of tests/bad_input/cases/*.err.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "grammar/lexical_check.hpp"
#include "grammar/parse.hpp"
#include "tests/support/files.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/run_command.hpp"

namespace {

namespace fs = std::filesystem;
using rewardc::testing::read_file;
using rewardc::testing::run_front_end;

// Fewer cases than this means files went missing.
constexpr std::size_t min_case_count = 45;

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  REQUIRE(out);
  out << text;
}

bool updating_goldens() {
  const char* value = std::getenv("REWARDC_UPDATE_GOLDEN");
  return value != nullptr && std::string(value) == "1";
}

std::vector<fs::path> case_files() {
  fs::path folder = rewardc::testing::source_path("tests/bad_input/cases");
  std::vector<fs::path> cases;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.is_regular_file() && entry.path().extension() == ".rwd") {
      cases.push_back(entry.path());
    }
  }
  std::sort(cases.begin(), cases.end());
  return cases;
}

// A well-formed spec around one reward expression, for the generated cases.
std::string spec_with_reward(const std::string& reward) {
  return "task t;\nsensor b : bool;\naction stay;\nreward = " + reward + ";\n";
}

}  // namespace

TEST_CASE("every bad input is refused with its golden diagnostics", "[bad_input]") {
  const std::vector<fs::path> cases = case_files();
  REQUIRE(cases.size() >= min_case_count);
  const bool update = updating_goldens();
  for (const fs::path& rwd : cases) {
    const std::string name = rwd.filename().string();
    DYNAMIC_SECTION(name) {
      fs::path golden = rwd;
      golden.replace_extension(".err");
      rewardc::testing::FrontEndResult result = run_front_end(read_file(rwd), name);
      INFO("diagnostics:\n" << result.diagnostics);
      CHECK_FALSE(result.model.has_value());
      CHECK(result.error_count >= 1);
      if (update) {
        write_file(golden, result.diagnostics);
      }
      REQUIRE(fs::exists(golden));
      CHECK(result.diagnostics == read_file(golden));
    }
  }
}

TEST_CASE("every golden belongs to a case", "[bad_input]") {
  fs::path folder = rewardc::testing::source_path("tests/bad_input/cases");
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".err") {
      fs::path rwd = entry.path();
      rwd.replace_extension(".rwd");
      INFO(entry.path().filename().string());
      CHECK(fs::exists(rwd));
    }
  }
}

TEST_CASE("every diagnostic is located, quotes its line and has a caret", "[bad_input]") {
  for (const fs::path& rwd : case_files()) {
    const std::string name = rwd.filename().string();
    rewardc::testing::FrontEndResult result = run_front_end(read_file(rwd), name);
    std::istringstream lines(result.diagnostics);
    std::string line;
    std::vector<std::string> all;
    while (std::getline(lines, line)) {
      all.push_back(line);
    }
    INFO(name << ":\n" << result.diagnostics);
    REQUIRE_FALSE(all.empty());
    for (std::size_t i = 0; i < all.size(); ++i) {
      const std::string& header = all[i];
      if (header.rfind(" ", 0) == 0) {
        continue;  // a quoted source line or a caret line, checked with its header
      }
      INFO("line: " << header);
      // `NAME.rwd:LINE:COL: severity: message`
      REQUIRE(header.rfind(name + ":", 0) == 0);
      bool is_error = header.find(": error: ") != std::string::npos;
      bool is_note = header.find(": note: ") != std::string::npos;
      bool is_warning = header.find(": warning: ") != std::string::npos;
      REQUIRE((is_error || is_note || is_warning));
      if (is_note && (i + 1 >= all.size() || all[i + 1].rfind(" ", 0) != 0)) {
        continue;  // a note about the whole diagnostic, at its location
      }
      REQUIRE(i + 2 < all.size());
      const std::string& caret = all[i + 2];
      REQUIRE(caret.find('^') != std::string::npos);
      CHECK(caret.find_first_not_of(" \t~^") == std::string::npos);
    }
  }
}

TEST_CASE("independent semantic errors are all reported in one run", "[bad_input]") {
  // cases/several_errors.rwd: a latched integer, arithmetic on an enumeration, a misspelt
  // sensor, an unknown action and an index out of range.
  const std::string text =
      read_file(rewardc::testing::source_path("tests/bad_input/cases/several_errors.rwd"));
  rewardc::testing::FrontEndResult result = run_front_end(text, "several_errors.rwd");
  INFO(result.diagnostics);
  CHECK_FALSE(result.model.has_value());
  CHECK(result.error_count == 5);
}

TEST_CASE("a guarded division by a sensor that can be zero is accepted", "[bad_input]") {
  // The same spec as cases/division_by_sensor.rwd, with the guard.
  const std::string text =
      "task t;\n"
      "sensor d : 0 .. 3;\n"
      "action stay;\n"
      "reward = if d != 0 then 1 / d else 0;\n";
  rewardc::testing::FrontEndResult result = run_front_end(text, "guarded.rwd");
  INFO(result.diagnostics);
  CHECK(result.model.has_value());
  CHECK(result.error_count == 0);
  CHECK(result.diagnostics.empty());
}

TEST_CASE("10^5 nested parentheses are a nesting error, not a crash", "[bad_input]") {
  constexpr std::size_t depth = 100000;
  const std::string reward = std::string(depth, '(') + "1" + std::string(depth, ')');
  rewardc::testing::FrontEndResult result = run_front_end(spec_with_reward(reward), "deep.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK_FALSE(result.model.has_value());
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.rfind("deep.rwd:4:", 0) == 0);
  CHECK(result.diagnostics.find("error: expressions nest more than 64 levels deep") !=
        std::string::npos);
}

TEST_CASE("10^5 nested negations and nots are a nesting error, not a crash", "[bad_input]") {
  constexpr std::size_t depth = 100000;
  for (const std::string& prefix : {std::string("-"), std::string("- "), std::string("not ")}) {
    std::string reward;
    reward.reserve(depth * prefix.size() + 1);
    for (std::size_t i = 0; i < depth; ++i) {
      reward += prefix;
    }
    reward += prefix == "not " ? "b" : "1";
    DYNAMIC_SECTION("prefix '" << prefix << "'") {
      rewardc::testing::FrontEndResult result = run_front_end(spec_with_reward(reward), "deep.rwd");
      INFO(result.diagnostics.substr(0, 400));
      CHECK_FALSE(result.model.has_value());
      CHECK(result.error_count == 1);
      CHECK(result.diagnostics.rfind("deep.rwd:4:", 0) == 0);
      CHECK(result.diagnostics.find("error: expressions nest more than 64 levels deep") !=
            std::string::npos);
    }
  }
}

TEST_CASE("a chain of 10^4 terms is a depth error, not a stack overflow", "[bad_input]") {
  std::string reward = "b";
  for (int i = 1; i < 10000; ++i) {
    reward += " + b";
  }
  rewardc::testing::FrontEndResult result = run_front_end(spec_with_reward(reward), "long.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK_FALSE(result.model.has_value());
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.rfind("long.rwd:4:10: error: this expression nests more than", 0) == 0);
}

TEST_CASE("3000 lets each built on the one before are a depth error, not a crash", "[bad_input]") {
  std::string text = "task t;\nsensor x : 0 .. 3;\naction stay;\nlet a0 = x;\n";
  for (int i = 1; i <= 3000; ++i) {
    text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " + 1;\n";
  }
  text += "reward = a3000;\n";
  rewardc::testing::FrontEndResult result = run_front_end(text, "lets.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK_FALSE(result.model.has_value());
  // Reported once, at the first let that is too deep; the lets built on it stay quiet.
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.find("error: this expression nests more than") != std::string::npos);
}

TEST_CASE("a division too costly to check gives up with a warning", "[bad_input]") {
  // a15 is 2^15 copies of x: trying its 4 values for each of 501 binder values would take
  // seconds in a Debug build without the bound on the work of division checks.
  std::string text = "task t;\nsensor x : 0 .. 3;\naction stay;\nlet a0 = x;\n";
  for (int i = 1; i <= 15; ++i) {
    text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " + a" +
            std::to_string(i - 1) + ";\n";
  }
  text += "reward = sum(i : 0 .. 500) 1 / (a15 + i + 1);\n";
  rewardc::testing::FrontEndResult result = run_front_end(text, "costly.rwd");
  INFO(result.diagnostics);
  CHECK(result.model.has_value());
  CHECK(result.error_count == 0);
  // The divisor is non-zero (a15 + i + 1 >= 1), but even its enclosure costs 2^16 operations
  // for each of the 501 values of i: the warning says which bound stopped the check.
  CHECK(result.diagnostics.find("costly.rwd:20:30: warning: could not decide whether this "
                                "divisor can be zero: the division checks of this spec used up "
                                "their 33,554,432 operations") == 0);
}

TEST_CASE(
    "a divisor the check cannot decide is a warning at the '/' that says what it could "
    "not decide",
    "[bad_input]") {
  // Never zero (x - 2y is an integer), but no box of the search excludes the line x = 2y
  // until it is one point: the search stops at its bound.
  rewardc::testing::FrontEndResult result = run_front_end(
      "task t;\nsensor x : 0 .. 1000000;\nsensor y : 0 .. 1000000;\naction go;\n"
      "reward = 1 / (x - 2 * y + 0.5);\n",
      "line.rwd");
  CHECK(result.model.has_value());
  CHECK(result.diagnostics ==
        "line.rwd:5:12: warning: could not decide whether this divisor can be zero: of the "
        "values of x, y that it reads, 1,048,576 tries found no zero and did not prove there is "
        "none; where it is zero the reward is infinite or NaN, so guard it with 'if'\n"
        " reward = 1 / (x - 2 * y + 0.5);\n"
        "            ^~~~~~~~~~~~~~~~~~~\n");
}

TEST_CASE("guarded and provably non-zero divisors are accepted without a warning", "[bad_input]") {
  // Each used to warn "could not check ... guard it with 'if'" at the let: 2^20 values.
  rewardc::testing::FrontEndResult result = run_front_end(
      "task t;\nsensor v[20] : bool;\nsensor d : 0 .. 1000000;\naction go;\n"
      "let s = sum(j : 0 .. 19) v[j];\nlet t = 1 + s;\n"
      "reward = (if s > 0 then 1 / s else 0) + 1 / t + (if d > 0 then 3 / d else 0) + "
      "(d == 0 or 1 / d < 1) + 1 / (max(d, 1) + s);\n",
      "guarded.rwd");
  CHECK(result.model.has_value());
  CHECK(result.diagnostics.empty());
}

TEST_CASE("the rewardc binary refuses a bad case with status 1 and no output", "[bad_input]") {
  const std::string path =
      rewardc::testing::source_path("tests/bad_input/cases/unknown_name_suggestion.rwd");
  rewardc::testing::CommandResult result = rewardc::testing::run_rewardc({"check", path});
  CHECK(result.exit_code == 1);
  CHECK(result.out.empty());
  CHECK(result.err.find("error: unknown sensor 'visted'; did you mean 'visited'?") !=
        std::string::npos);
}

TEST_CASE("a spec longer than 1 MiB is refused at the byte past the limit", "[bad_input][limits]") {
  std::string text = "task t;\nsensor b : bool;\naction stay;\nreward = b;\n";
  while (text.size() <= rewardc::grammar::max_spec_bytes) {
    text += "// padding that takes the spec past its size limit\n";
  }
  rewardc::testing::FrontEndResult result = run_front_end(text, "big.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK_FALSE(result.model.has_value());
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.find("big.rwd:") == 0);
  CHECK(result.diagnostics.find("error: the spec is longer than 1048576 bytes (1 MiB)") !=
        std::string::npos);
  // At the limit itself, the spec is read.
  text.resize(rewardc::grammar::max_spec_bytes);
  text.back() = '\n';
  CHECK(run_front_end(text, "limit.rwd").error_count == 0);
}

TEST_CASE("the rewardc binary reads no more of a spec than the limit", "[bad_input][limits]") {
  // A spec on stdin that never ends would fill memory if it were read whole; an over-long
  // file is refused the same way.
  std::string text = "task t;\nsensor b : bool;\naction stay;\nreward = b;\n";
  text += std::string(rewardc::grammar::max_spec_bytes, ' ');
  fs::path path = fs::temp_directory_path() / "rewardc_bad_input_big.rwd";
  write_file(path, text);
  rewardc::testing::CommandResult result = rewardc::testing::run_rewardc({"check", path.string()});
  fs::remove(path);
  CHECK(result.exit_code == 1);
  CHECK(result.err.find("error: the spec is longer than 1048576 bytes") != std::string::npos);
}

TEST_CASE("names of 255 characters are accepted, longer ones refused", "[bad_input][limits]") {
  const std::string name(rewardc::grammar::max_name_length, 'n');
  std::string text = "task t;\nsensor " + name + " : bool;\naction stay;\nreward = " + name + ";\n";
  CHECK(run_front_end(text).error_count == 0);
  // The stored case tests/bad_input/cases/name_too_long.rwd has the message and location.
  text = "task t;\nsensor " + name + "x : bool;\naction stay;\nreward = " + name + "x;\n";
  rewardc::testing::FrontEndResult result = run_front_end(text, "long_name.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK(result.error_count == 2);  // one per line with a name too long
  CHECK(result.diagnostics.find("long_name.rwd:2:8: error: this name has 256 characters; a name "
                                "may have at most 255") == 0);
}

TEST_CASE("more than 10^4 declarations are refused at the first one too many",
          "[bad_input][limits]") {
  // Each action of a list counts, so that one list cannot get around the limit.
  std::string text = "task t;\nsensor b : bool;\nreward = b;\naction a0";
  for (int k = 1; k < 9997; ++k) {
    text += ", a" + std::to_string(k);
  }
  text += ";\n";
  CHECK(run_front_end(text).error_count == 0);  // 10,000 declarations
  text.insert(text.size() - 2, ", a9997");
  rewardc::testing::FrontEndResult result = run_front_end(text, "many.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.find("error: the spec has more than 10000 declarations") !=
        std::string::npos);
  CHECK(result.diagnostics.find("^~~~~\n") != std::string::npos);  // under `a9997`

  std::string consts = "task t;\n";
  for (int k = 0; k < 10000; ++k) {
    consts += "const c" + std::to_string(k) + " = 1;\n";
  }
  result = run_front_end(consts, "consts.rwd");
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.find("consts.rwd:10001:1: error: the spec has more than 10000 "
                                "declarations") == 0);
}

TEST_CASE("more than 4096 sensors are refused once", "[bad_input][limits]") {
  std::string text = "task t;\naction stay;\n";
  for (int k = 0; k < 4100; ++k) {
    text += "sensor s" + std::to_string(k) + " : bool;\n";
  }
  text += "reward = s0;\n";
  rewardc::testing::FrontEndResult result = run_front_end(text, "sensors.rwd");
  INFO(result.diagnostics.substr(0, 400));
  CHECK_FALSE(result.model.has_value());
  CHECK(result.error_count == 1);
  CHECK(result.diagnostics.find("sensors.rwd:4099:8: error: the spec declares more than 4096 "
                                "sensors; declare an array") == 0);
}
