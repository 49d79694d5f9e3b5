// How the reports show an approximate decomposition: honest about what is not proved, with each
// split's parts, fit and residual. The approximation is built by hand on the exact analysis of
// a small spec, with a fit worked out on paper, so these tests check the reports alone.
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "analyzer/report/approximation_view.hpp"
#include "analyzer/report/report.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/reports.hpp"

using rewardc::testing::all_reports;
using rewardc::testing::Reports;
using namespace rewardc::analyzer;
using rewardc::testing::require_analysis;
using rewardc::testing::slot_named;

namespace {

// Three bools that count only all together, two that count either, and c alone: the exact
// analysis keeps `a, b, d` and `e, f` together (neither separates) and splits off `c`.
const std::string spec =
    "task t;\n"
    "sensor a : bool;\nsensor b : bool;\nsensor d : bool;\n"
    "sensor e : bool;\nsensor f : bool;\nsensor c : 0 .. 2;\n"
    "action go, stay;\n"
    "reward = (if a and b and d then 1 else 0) + (if e or f then 1 else 0) + c;\n";

std::int32_t module_named(const Decomposition& d, const std::string& name) {
  for (std::size_t m = 0; m < d.modules.size(); ++m) {
    if (d.modules[m].name == name) {
      return static_cast<std::int32_t>(m);
    }
  }
  FAIL("no module " << name);
  return -1;
}

// The least-squares additive fit of [a and b and d] over its 8 equally weighted states, by
// hand: with s = 2x - 1, abd = (1 + s_a)(1 + s_b)(1 + s_d) / 8, whose additive part is
// 1/8 + (s_a + s_b + s_d) / 8 = -1/4 + (a + b + d) / 4. So each part is false: 0, true: 0.25
// and the constant -0.25. The residual abd - that is 0.25 at no bool true, 0 at one (3
// states), -0.25 at two (3) and 0.5 at three: largest 0.5 at all true, not zero on 5 of 8,
// RMS sqrt((0.0625 + 3 * 0.0625 + 0.25) / 8) = 0.25. Every pair of parts has a non-zero
// residual at each of its 4 assignments for some value of the third.
ApproximateSplit and_split(const Model& model, const Decomposition& d) {
  ApproximateSplit split;
  split.exact_module = module_named(d, "a, b, d");
  const Module& exact = d.modules[static_cast<std::size_t>(split.exact_module)];
  split.group = exact.name;
  split.terms = exact.terms;
  split.slots = exact.reward_slots;
  split.rule = "one part per reward sensor";
  for (const char* name : {"a", "b", "d"}) {
    FittedPart part;
    part.slots = {slot_named(model, name)};
    part.values = {0, 0.25};
    part.low = 0;
    part.high = 0.25;
    split.parts.push_back(part);
  }
  split.constant = -0.25;
  split.fitted_states = 8;
  split.domain_states = StateCount(8);
  split.residual.max_abs = 0.5;
  split.residual.rms = 0.25;
  split.residual.nonzero = 5;
  split.residual.nonzero_share = 0.625;
  split.residual.worst = {1, 1, 1};
  split.residual.worst_value = 0.5;
  split.residual.where = "everywhere but where exactly one of a, b, d is true";
  split.exact_states = 8;
  split.split_states = 6;
  split.applied = true;
  for (auto [p, q] : {std::pair{0, 1}, std::pair{0, 2}, std::pair{1, 2}}) {
    ResidualPair pair;
    pair.parts = {p, q};
    pair.slots = {split.parts[static_cast<std::size_t>(p)].slots[0],
                  split.parts[static_cast<std::size_t>(q)].slots[0]};
    pair.region = {0, 1, 2, 3};
    pair.max_abs = 0.5;
    split.pairs.push_back(pair);
  }
  return split;
}

// [e or f] = e + f - ef, and ef's additive part is -1/4 + (e + f) / 2 (as above), so the fit
// is 1/4 + e/2 + f/2 and the residual -ef + (additive part of ef): -0.25, 0.25, 0.25, -0.25.
// Two parts of 2 states save nothing on the group's 4, so it is not applied.
ApproximateSplit or_split(const Model& model, const Decomposition& d) {
  ApproximateSplit split;
  split.exact_module = module_named(d, "e, f");
  const Module& exact = d.modules[static_cast<std::size_t>(split.exact_module)];
  split.group = exact.name;
  split.terms = exact.terms;
  split.slots = exact.reward_slots;
  split.rule = "one part per reward sensor";
  for (const char* name : {"e", "f"}) {
    FittedPart part;
    part.slots = {slot_named(model, name)};
    part.values = {0, 0.5};
    part.high = 0.5;
    split.parts.push_back(part);
  }
  split.constant = 0.25;
  split.fitted_states = 4;
  split.domain_states = StateCount(4);
  split.residual = {0.25, 0.25, 4, 1, {0, 0}, -0.25, {}, "everywhere"};
  split.exact_states = 4;
  split.split_states = 4;
  split.not_applied = "its parts would have 4 states, no fewer than the group's 4";
  return split;
}

// The exact decomposition with `a, b, d` replaced by one fitted module per part, as
// decompose_approximately applies a split: a term per part with the group's span.
void apply(const Model& model, Decomposition& d, std::int32_t index) {
  ApproximateSplit& split = d.approximation.splits[static_cast<std::size_t>(index)];
  const Module exact = d.modules[static_cast<std::size_t>(split.exact_module)];
  std::vector<Module> fitted;
  for (std::size_t p = 0; p < split.parts.size(); ++p) {
    FittedPart& part = split.parts[p];
    Term term = d.terms[static_cast<std::size_t>(split.terms[0])];
    term.fitted_split = index;
    term.fitted_part = static_cast<std::int32_t>(p);
    term.reads = part.slots;
    d.terms.push_back(term);
    Module m;
    auto t = static_cast<std::int32_t>(d.terms.size() - 1);
    m.name = model.slots[static_cast<std::size_t>(part.slots[0])].name;
    m.pieces = {Piece{t, 1, {}}};
    m.terms = {t};
    m.reward_slots = part.slots;
    m.sensors = {SensorUse{part.slots[0], Why::reward, {}}};
    m.states = 2;
    m.reward_low = part.low;
    m.reward_high = part.high;
    m.split = SplitMethod::approximate;
    m.split_samples = static_cast<std::int64_t>(split.fitted_states);
    m.split_parts = static_cast<std::int32_t>(split.parts.size());
    fitted.push_back(m);
  }
  auto at = d.modules.begin() + split.exact_module;
  at = d.modules.erase(at);
  d.modules.insert(at, fitted.begin(), fitted.end());
  for (std::size_t p = 0; p < split.parts.size(); ++p) {
    split.parts[p].module = split.exact_module + static_cast<std::int32_t>(p);
  }
  // The fit's constant stays with the split: the agent does not pay it (docs/approximate.md).
  // The exact modules' candidates name modules that moved; these tests look at the fit only.
  d.merge_candidates.clear();
  d.merge_candidate_count = 0;
}

Reports reports(const Model& model, const Decomposition& d) {
  return all_reports(model, d, rewardc::grammar::SourceFile("test.rwd", spec));
}

// The lines of a text report from the one starting with `first` to the next empty line.
std::string section(const std::string& report, const std::string& first) {
  std::size_t begin = report.find("\n" + first);
  if (begin == std::string::npos) {
    return "";
  }
  std::size_t end = report.find("\n\n", begin + 1);
  return report.substr(begin + 1, end == std::string::npos ? std::string::npos : end - begin);
}

}  // namespace

TEST_CASE("the exact analysis keeps the two groups the tests fit", "[report][approximate]") {
  auto r = require_analysis(spec);
  std::vector<std::string> names;
  for (const Module& m : r.decomposition->modules) {
    names.push_back(m.name + " " + std::to_string(m.states));
  }
  CHECK(names == std::vector<std::string>{"a, b, d 8", "e, f 4", "c 3"});
}

TEST_CASE("an exact report says nothing of approximation", "[report][approximate]") {
  auto r = require_analysis(spec);
  Reports out = reports(r.model, *r.decomposition);
  CHECK(out.text.find("approximate") == std::string::npos);
  CHECK(out.text.find("fitted") == std::string::npos);
  CHECK(out.json["approximation"].is_null());
  for (const auto& module : out.json["modules"]) {
    CHECK(module["fitted"] == false);
    CHECK(module["fitted_part"].is_null());
  }
  CHECK(out.dot.find("fitted") == std::string::npos);
}

TEST_CASE("the text report of an approximate decomposition says it is not proved",
          "[report][approximate]") {
  auto r = require_analysis(spec);
  Decomposition d = *r.decomposition;
  d.approximation.enabled = true;
  d.approximation.splits = {and_split(r.model, d), or_split(r.model, d)};
  apply(r.model, d, 0);
  Reports out = reports(r.model, d);

  // The summary counts the fitted modules; the next line says what they cost. Modules: 3 of 2
  // states, e, f of 4 and c of 3, 2 actions each: 26 entries against 2^5 x 3 x 2 = 192.
  CHECK(out.text.rfind(
            "t: 5 modules (3 fitted) vs 1 monolithic table: 26 vs 192 entries (7.4x smaller)\n"
            "approximate decomposition: not proved; 3 modules are fitted by least squares to 1 "
            "group that the exact analysis keeps together, and their sum differs from the "
            "group's reward by up to 0.5\n",
            0) == 0);
  // A fitted module quotes no term: the group's text is under its split.
  CHECK(section(out.text, "module a\n") ==
        "module a\n"
        "  terms     fitted (approximate): part 1 of 3 of group 'a, b, d' (approximate splits, "
        "below)\n"
        "  sensors   a  reward\n"
        "  table     2 states x 2 actions = 4 entries, 16 bytes\n"
        "  reward    0 .. 0.25, non-negative (the fitted table's values)\n"
        "  split     approximate: fitted by least squares, not proved; with the other parts of "
        "group 'a, b, d' it sums to the group's reward only up to a residual of 0.5\n");
  CHECK(section(out.text, "approximate splits") ==
        "approximate splits  (least-squares fits of groups the exact analysis keeps together: "
        "approximate, not proved)\n"
        "  group a, b, d\n"
        "    terms     (if a and b and d then 1 else 0)  (test.rwd:9:10)\n"
        "    rule      one part per reward sensor\n"
        "    part 1    a: 0 .. 0.25, module a\n"
        "              a = false: 0, true: 0.25\n"
        "    part 2    b: 0 .. 0.25, module b\n"
        "              b = false: 0, true: 0.25\n"
        "    part 3    d: 0 .. 0.25, module d\n"
        "              d = false: 0, true: 0.25\n"
        "    constant  -0.25 (the fit's own: not in the offset, the agent does not pay it)\n"
        "    fitted    enumerated 8 of 8 states\n"
        "    residual  largest 0.5, RMS 0.25, not zero on 5 of the 8 states (62.5%)\n"
        "    where     everywhere but where exactly one of a, b, d is true\n"
        "    states    8 exact, 6 split: 2 saved\n"
        "    applied   yes: 3 fitted modules replace module 'a, b, d'\n"
        "  group e, f\n"
        "    terms     (if e or f then 1 else 0)  (test.rwd:9:45)\n"
        "    rule      one part per reward sensor\n"
        "    part 1    e: 0 .. 0.5\n"
        "              e = false: 0, true: 0.5\n"
        "    part 2    f: 0 .. 0.5\n"
        "              f = false: 0, true: 0.5\n"
        "    constant  0.25 (not applied)\n"
        "    fitted    enumerated 4 of 4 states\n"
        "    residual  largest 0.25, RMS 0.25, not zero on 4 of the 4 states (100%)\n"
        "    where     everywhere\n"
        "    states    4 exact, 4 split: none saved\n"
        "    applied   no: its parts would have 4 states, no fewer than the group's 4\n");
  // Proved is said only of the exact modules, checked only of the exact analysis.
  CHECK_THAT(
      out.text,
      Catch::Contains(
          "\nproof        approximate decomposition: not proved: 3 modules are "
          "fitted by least squares (approximate, differing from the reward by up to 0.5); of the 2 "
          "exact modules, every split is proved (1 module by construction, 1 "
          "module by enumeration)\n"));
  // The approximate pass checks the tables (3 of 2 entries), not that the modules sum to the
  // reward, which they do not.
  CHECK_THAT(out.text,
             Catch::Contains("\nchecked      each of the 3 fitted modules computes its table "
                             "exactly, on all 6 entries; the modules sum to the fit, not to the "
                             "reward (the residuals under approximate splits are the difference), "
                             "and the exact analysis's verification is not repeated here\n"));
  CHECK(out.text.find("\noffset ") == std::string::npos);  // no constant term, and no fit's
  // Never unqualified: only the exact modules are proved.
  CHECK(out.text.find("proof        every split is proved") == std::string::npos);
  CHECK(out.text.find("verified") == std::string::npos);
}

TEST_CASE("the JSON report carries every field of an approximate split", "[report][approximate]") {
  auto r = require_analysis(spec);
  Decomposition d = *r.decomposition;
  d.approximation.enabled = true;
  d.approximation.splits = {and_split(r.model, d), or_split(r.model, d)};
  d.approximation.weights = {FitWeight{{{slot_named(r.model, "a"), 1}}, 2, "a=true:2"}};
  apply(r.model, d, 0);
  nlohmann::json json = reports(r.model, d).json;
  const nlohmann::json& a = json["approximation"];
  CHECK(a["enabled"] == true);
  CHECK(a["proved"] == false);
  CHECK(a["fitted_modules"] == 3);
  CHECK(a["applied"] == 1);
  CHECK(a["max_abs"] == 0.5);
  CHECK(a["weights"] ==
        nlohmann::json::parse(
            R"([{"text": "a=true:2", "weight": 2.0, "assignment": {"a": "true"}}])"));
  REQUIRE(a["splits"].size() == 2);
  const nlohmann::json& s = a["splits"][0];
  CHECK(s["group"] == "a, b, d");
  CHECK(s["exact_module"] == 0);
  REQUIRE(s["terms"].size() == 1);
  CHECK(s["terms"][0]["text"] == "(if a and b and d then 1 else 0)");
  CHECK(s["terms"][0]["line"] == 9);
  CHECK(s["terms"][0]["column"] == 10);
  CHECK(s["slots"] == nlohmann::json::parse(
                          R"([{"name": "a", "id": 0}, {"name": "b", "id": 1},
                              {"name": "d", "id": 2}])"));
  CHECK(s["rule"] == "one part per reward sensor");
  REQUIRE(s["parts"].size() == 3);
  CHECK(s["parts"][1] == nlohmann::json::parse(R"({"slots": [{"name": "b", "id": 1}],
      "values": [0.0, 0.25], "range": [0.0, 0.25], "module": "b", "module_index": 1,
      "const_array": null})"));
  CHECK(s["constant"] == -0.25);
  CHECK(s["sampled"] == false);
  CHECK(s["fitted_states"] == 8);
  CHECK(s["domain_states"] == 8);
  CHECK(s["domain_states_log2"] == 3.0);
  CHECK(s["residual"] == nlohmann::json::parse(R"({"max_abs": 0.5, "rms": 0.25, "nonzero": 5,
      "nonzero_share": 0.625, "worst": {"a": "true", "b": "true", "d": "true"},
      "worst_value": 0.5, "common": {},
      "where": "everywhere but where exactly one of a, b, d is true"})"));
  CHECK(s["exact_states"] == 8);
  CHECK(s["split_states"] == 6);
  CHECK(s["saved_states"] == 2);
  CHECK(s["applied"] == true);
  CHECK(s["not_applied"].is_null());
  REQUIRE(s["pairs"].size() == 3);
  CHECK(s["pairs"][2] == nlohmann::json::parse(R"({"parts": [1, 2],
      "slots": [{"name": "b", "id": 1}, {"name": "d", "id": 2}], "region_size": 4,
      "region": [0, 1, 2, 3], "max_abs": 0.5})"));
  const nlohmann::json& o = a["splits"][1];
  CHECK(o["applied"] == false);
  CHECK(o["not_applied"] == "its parts would have 4 states, no fewer than the group's 4");
  CHECK(o["parts"][0]["module"].is_null());
  CHECK(o["saved_states"] == 0);

  // Per module: fitted or exact, and a fitted module quotes no term.
  std::vector<std::string> modules;
  for (const auto& m : json["modules"]) {
    modules.push_back(m["name"].get<std::string>() + (m["fitted"] ? " fitted " : " exact ") +
                      m["split"]["method"].get<std::string>() + " " +
                      std::to_string(m["terms"].size()));
  }
  CHECK(modules == std::vector<std::string>{"a fitted approximate 0", "b fitted approximate 0",
                                            "d fitted approximate 0", "e, f exact exact 1",
                                            "c exact syntactic 1"});
  CHECK(json["modules"][2]["fitted_part"] == nlohmann::json::parse(R"({"split": 0, "part": 2})"));
  CHECK(json["modules"][0]["split"]["decided"] == false);
  CHECK(json["constant_offset"] == 0);
  CHECK(json["verification"]["method"] == "fitted_tables");
  CHECK(json["verification"]["claim"] == "checked");
  CHECK(json["verification"]["entries"] == 6);
  CHECK(json["proof"].get<std::string>().rfind("approximate decomposition: not proved", 0) == 0);
}

TEST_CASE("the DOT report dashes fitted modules and names each split's residual",
          "[report][approximate]") {
  auto r = require_analysis(spec);
  Decomposition d = *r.decomposition;
  d.approximation.enabled = true;
  d.approximation.splits = {and_split(r.model, d), or_split(r.model, d)};
  apply(r.model, d, 0);
  std::string dot = reports(r.model, d).dot;
  CHECK_THAT(dot, Catch::Contains("  m0 [shape=box, style=dashed, label=\"a\\n2 states\\nfitted "
                                  "(approximate)\"];\n"));
  CHECK_THAT(dot, Catch::Contains("  m3 [shape=box, style=bold, label=\"e, f\\n4 states\\n(if e "
                                  "or f then 1 else 0)\"];\n"));
  CHECK_THAT(dot, Catch::Contains("  subgraph cluster_split0 {\n    style=dashed;\n    "
                                  "label=\"approximate split of a, b, d\\nresidual up to 0.5, RMS "
                                  "0.25\";\n    m0;\n    m1;\n    m2;\n  }\n"));
  CHECK(dot.find("cluster_split1") == std::string::npos);  // not applied: no boxes
  CHECK_THAT(dot, Catch::Contains("label=\"approximate decomposition: not proved:"));
}

TEST_CASE("an approximate analysis that applies no split is the exact one, and says so",
          "[report][approximate]") {
  auto r = require_analysis(spec);
  Decomposition d = *r.decomposition;
  d.approximation.enabled = true;
  d.approximation.splits = {or_split(r.model, d)};
  Reports out = reports(r.model, d);
  CHECK_THAT(out.text,
             Catch::Contains("\napproximate decomposition requested: 1 split proposed and none "
                             "applied, so every module is the exact analysis's\n"));
  CHECK_THAT(out.text, Catch::Contains("\nproof        every split is proved (1 module by "
                                       "construction, 2 modules by enumeration); no approximate "
                                       "split was applied\n"));
  CHECK_THAT(out.text, Catch::Contains("\nchecked      not repeated here: no split was applied"));
  CHECK(out.json["verification"]["method"] == "none");
  CHECK(out.json["approximation"]["proved"] == true);
  CHECK(out.json["approximation"]["applied"] == 0);
  CHECK(out.dot.find("fitted") == std::string::npos);
}

TEST_CASE("a fitted table is written out up to 8 entries, over several slots in mixed radix",
          "[report][approximate]") {
  auto r = require_analysis(spec);
  FittedPart part;
  part.slots = {slot_named(r.model, "a"), slot_named(r.model, "c")};
  part.values = {0, 0.001953125, -1.5, 0.25, 1000000, 2};
  CHECK(part_table_text(r.model, part) ==
        "(a, c) = (false, 0): 0, (false, 1): 0.00195, (false, 2): -1.5, (true, 0): 0.25, "
        "(true, 1): 1000000, (true, 2): 2");
  part.slots = {slot_named(r.model, "a"), slot_named(r.model, "b"), slot_named(r.model, "c")};
  part.values.assign(12, 0);
  CHECK(part_table_text(r.model, part).empty());
}
