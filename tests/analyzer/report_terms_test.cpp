// How the reports quote a module's terms: exactly as written (parentheses included), with the
// sign they enter the reward with, once per line (a sum member with its binder values), and
// the same in text, JSON and DOT.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "analyzer/report/report.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/reports.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::all_reports;
using rewardc::testing::Reports;
using rewardc::testing::require_analysis;

namespace {

Reports reports(const std::string& spec) {
  auto r = require_analysis(spec);
  return all_reports(r.model, *r.decomposition, rewardc::grammar::SourceFile("test.rwd", spec));
}

// The term lines of the text report, module after module, without the `terms` label.
std::vector<std::string> text_terms(const std::string& report) {
  std::vector<std::string> lines;
  bool in_terms = false;
  std::size_t begin = 0;
  while (begin < report.size()) {
    std::size_t end = report.find('\n', begin);
    std::string line = report.substr(begin, end - begin);
    begin = end + 1;
    if (line.rfind("  terms     ", 0) == 0) {
      in_terms = true;
    } else if (line.rfind("            ", 0) != 0) {
      in_terms = false;
    }
    if (in_terms) {
      lines.push_back(line.substr(12));
    }
  }
  return lines;
}

// The JSON report's terms, module after module, as `text @line:column` with the binders.
std::vector<std::string> json_terms(const nlohmann::json& report) {
  std::vector<std::string> out;
  for (const auto& module : report["modules"]) {
    for (const auto& term : module["terms"]) {
      std::string entry = term["text"].get<std::string>() + " @" +
                          std::to_string(term["line"].get<int>()) + ":" +
                          std::to_string(term["column"].get<int>());
      // value(): a field missing (as before these fields existed) fails the comparison, not
      // the program.
      if (term.value("factor", 1.0) != 1) {
        entry += " factor " + term["factor"].dump();
      }
      for (const auto& binder : term.value("binders", nlohmann::json::array())) {
        entry += " " + binder["name"].get<std::string>() + "=" + binder["lo"].dump() + ".." +
                 binder["hi"].dump();
      }
      if (term.value("count", 1) != 1) {
        entry += " count " + term["count"].dump();
      }
      out.push_back(entry);
    }
  }
  return out;
}

const std::string header =
    "task t;\nsensor a : 0 .. 3;\nsensor b : 0 .. 5;\nsensor c : 0 .. 2;\nsensor d : bool;\n"
    "sensor e : 0 .. 3;\nsensor f : 0 .. 3;\nsensor v[4] : 0 .. 2;\nsensor w[4] : bool;\n"
    "action north, dropoff;\n";
// The reward is on line 11.

}  // namespace

TEST_CASE("a term ending in a parenthesis keeps it, a subtracted term keeps its sign", "[report]") {
  // A taxi-like reward that once broke this: the closing parenthesis was cut, and `- 5 * b` read
  // `5 * b` next to a range `-25 .. 0`.
  Reports r = reports(header + "reward = 20 * (action == dropoff and a == c) + b - 5 * e;\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "20 * (action == dropoff and a == c)  (test.rwd:11:10)",
                                  "b  (test.rwd:11:48)",
                                  "- 5 * e  (test.rwd:11:52)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "20 * (action == dropoff and a == c) @11:10",
                                  "b @11:48",
                                  "- 5 * e @11:52",
                              });
  CHECK_THAT(r.dot, Catch::Contains("\\n20 * (action == dropoff and a == c)\""));
  CHECK_THAT(r.dot, Catch::Contains("\\n- 5 * e\""));
}

TEST_CASE("a term quotes every parenthesis it is written with", "[report]") {
  // `(c + 1) * e` lost its opening parenthesis, `((b))` and `(f)` both of theirs.
  Reports r = reports(header + "reward = -(a) + ((b)) + (c + 1) * e - (d) + (f);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "-(a)  (test.rwd:11:10)",
                                  "((b))  (test.rwd:11:17)",
                                  "(c + 1) * e  (test.rwd:11:25)",
                                  "- (d)  (test.rwd:11:39)",
                                  "(f)  (test.rwd:11:45)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "-(a) @11:10",
                                  "((b)) @11:17",
                                  "(c + 1) * e @11:25",
                                  "- (d) @11:39",
                                  "(f) @11:45",
                              });
  CHECK_THAT(r.dot, Catch::Contains("\\n(c + 1) * e\""));
  CHECK_THAT(r.dot, Catch::Contains("\\n((b))\""));
}

TEST_CASE("a term that a factor or a minus was distributed onto says so", "[report]") {
  // `a` and `b` each carry the 2, `c` the minus of `- (c - d)`, and `d` two minuses, so it
  // enters the reward with a plus; `(e + 1) / 4` leaves `e` divided by 4 and 1/4 to the offset.
  Reports r = reports(header + "reward = 2 * (a + b) - (c - d) + (e + 1) / 4 + -3 * (f);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "a  times 2  (test.rwd:11:15)",
                                  "b  times 2  (test.rwd:11:19)",
                                  "- c  (test.rwd:11:25)",
                                  "d  (test.rwd:11:29)",
                                  "e  divided by 4  (test.rwd:11:35)",
                                  "-3 * (f)  (test.rwd:11:48)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "a @11:15 factor 2.0",
                                  "b @11:19 factor 2.0",
                                  "- c @11:25",
                                  "d @11:29",
                                  "e @11:35 factor 0.25",
                                  "-3 * (f) @11:48",
                              });
  CHECK_THAT(r.dot, Catch::Contains("\\na  times 2\""));
  CHECK_THAT(r.dot, Catch::Contains("\\n- c\""));
}

TEST_CASE("a factor outside a negated group keeps the sign apart from the quote", "[report]") {
  Reports r = reports(header + "reward = a - 2 * (b + c * d);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "a  (test.rwd:11:10)",
                                  "- b  times 2  (test.rwd:11:19)",
                                  "- c * d  times 2  (test.rwd:11:23)",
                              });
}

TEST_CASE("the members of one sum in one module are one line with their binder values",
          "[report]") {
  // Every member reads c, so the four are one module; they were listed four times with the
  // same text and location.
  Reports r = reports(header +
                      "reward = sum(i : 0 .. 3) w[i] - sum(i : 0 .. 3) (if c == i then v[i] "
                      "else 0);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "w[i]  for i = 0 .. 3  (test.rwd:11:26)",
                                  "- (if c == i then v[i] else 0)  for i = 0 .. 3  "
                                  "(test.rwd:11:49)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "w[i] @11:26 i=0..3",
                                  "- (if c == i then v[i] else 0) @11:49 i=0..3 count 4",
                              });
  CHECK_THAT(r.dot, Catch::Contains("\\n- (if c == i then v[i] else 0)  for i = 0 .. 3\""));
  CHECK_THAT(r.dot, Catch::Contains("\\nw[i]  for i = 0 .. 3\""));
}

TEST_CASE("the members of a sum over two binders show both", "[report]") {
  Reports r = reports(
      "task t;\nsensor x : 0 .. 2;\nsensor u[2][3] : 0 .. 1;\naction go;\n"
      "reward = sum(i : 0 .. 1, j : 0 .. 2) x * u[i][j] - 0.5 * sum(k : 0 .. 1) (x == k);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "x * u[i][j]  for i = 0, j = 0 .. 2  (test.rwd:5:38)",
                                  "x * u[i][j]  for i = 1, j = 0 .. 2  (test.rwd:5:38)",
                                  "- (x == k)  times 0.5  for k = 0 .. 1  (test.rwd:5:74)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "x * u[i][j] @5:38 i=0..0 j=0..2 count 3",
                                  "x * u[i][j] @5:38 i=1..1 j=0..2 count 3",
                                  "- (x == k) @5:74 factor 0.5 k=0..1 count 2",
                              });
}

TEST_CASE("a term a let gives twice is one line that counts them", "[report]") {
  Reports r = reports(header + "let twice = a * b;\nreward = twice + twice;\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{"a * b  (2 terms)  (test.rwd:11:13)"});
  CHECK(json_terms(r.json) == std::vector<std::string>{"a * b @11:13 count 2"});
}

TEST_CASE("terms of an if that normalization resolves keep their own text and sign", "[report]") {
  Reports r = reports(
      "task t;\nconst K = 1;\nsensor a : 0 .. 3;\nsensor b : 0 .. 3;\n"
      "action go;\nreward = if K > 0 then a - 3 * (b) else 0;\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "a  (test.rwd:6:24)",
                                  "- 3 * (b)  (test.rwd:6:28)",
                              });
}

TEST_CASE("a term written over several lines and around a comment reads as one line", "[report]") {
  Reports r = reports(header + "reward = 2 * (a *  // the first\n  b /* and the second */ + c);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "a * b  times 2  (test.rwd:11:15)",
                                  "c  times 2  (test.rwd:12:28)",
                              });
}

TEST_CASE("a family quotes its terms once, with the family's binder values", "[report]") {
  Reports r = reports(header + "reward = sum(i : 0 .. 3) w[i] / 4;\n");
  CHECK_THAT(r.text, Catch::Contains("family w[i], i = 0 .. 3: 4 modules\n"
                                     "  terms     w[i] / 4  for i = 0 .. 3  (test.rwd:11:26)\n"));
  CHECK(json_terms(r.json) == std::vector<std::string>{"w[i] / 4 @11:26 i=0..3"});
  CHECK_THAT(r.dot, Catch::Contains(" states\\nw[i] / 4  for i = 0 .. 3\""));
}

TEST_CASE("a gap in a sum's values starts a new line, and a let's repeat is counted", "[report]") {
  // Member 2 resolves to the constant 0, so the module holds members 0, 1 and 3 only.
  Reports r = reports(
      "task g;\nconst K = 2;\nsensor c : 0 .. 2;\nsensor v[4] : 0 .. 2;\nlet t = c * v[0];\n"
      "action go;\n"
      "reward = sum(i : 0 .. 3) (if i != K then v[i] * c else 0) + sum(j : 0 .. 1) (t + t);\n");
  CHECK(text_terms(r.text) == std::vector<std::string>{
                                  "v[i] * c  for i = 0 .. 1  (test.rwd:7:42)",
                                  "v[i] * c  for i = 3  (test.rwd:7:42)",
                                  "c * v[0]  for j = 0 .. 1  (4 terms)  (test.rwd:5:9)",
                              });
  CHECK(json_terms(r.json) == std::vector<std::string>{
                                  "v[i] * c @7:42 i=0..1 count 2",
                                  "v[i] * c @7:42 i=3..3",
                                  "c * v[0] @5:9 j=0..1 count 4",
                              });
}
