// Signs and recommendations only from what is proved: an interval enclosure that may be wider
// than the true range never becomes "has negative rewards" or "opposite signs", and a family's
// range line names the members that reach its ends and its narrowest member.
#include <algorithm>
#include <string>

#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "analyzer/report/report.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/reports.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::all_reports;
using rewardc::testing::require_analysis;

namespace {

// A 2001 x 2001 pair, too many points to enumerate, beside a latched bonus; `r` is the pair's
// term.
std::string wide_pair(const std::string& r) {
  return "task signs;\n"
         "sensor z : 0 .. 2000 depends on z;\n"
         "sensor w : 0 .. 2000 depends on w;\n"
         "sensor g : bool latched depends on z;\n"
         "action go;\n"
         "reward = " +
         r + " + g;\n";
}

const Module& pair_module(const Decomposition& d) {
  auto it = std::find_if(d.modules.begin(), d.modules.end(),
                         [](const Module& m) { return m.name == "z, w"; });
  REQUIRE(it != d.modules.end());
  return *it;
}

bool has_opposite_signs(const Decomposition& d) {
  return std::any_of(
      d.merge_candidates.begin(), d.merge_candidates.end(), [](const MergeCandidate& c) {
        return std::find(c.reasons.begin(), c.reasons.end(), MergeReason::opposite_signs) !=
               c.reasons.end();
      });
}

}  // namespace

TEST_CASE("a square is never negative: its enclosure starts at 0", "[report][signs]") {
  // The case: the product of two independent intervals reached -4, and the report
  // said "has negative rewards (down to -4)", recommended greatest mass and "opposite signs".
  auto r = require_analysis(wide_pair("(z - w) * (z - w) / 1000000"));
  const Module& m = pair_module(*r.decomposition);
  CHECK(m.range_method == RangeMethod::interval);
  CHECK(m.reward_low == 0.0);
  CHECK(m.sign == SignClass::non_negative);
  CHECK(r.decomposition->recommended == ArbiterKind::nearest_neighbor);
  CHECK_FALSE(has_opposite_signs(*r.decomposition));
}

TEST_CASE("an enclosure reaching below 0 where no reward below 0 is seen decides no sign",
          "[report][signs]") {
  // -(z - w) * (w - z) is the same square, which interval arithmetic cannot see.
  const std::string spec = wide_pair("- (z - w) * (w - z) / 1000000");
  auto r = require_analysis(spec);
  const Decomposition& d = *r.decomposition;
  const Module& m = pair_module(d);
  CHECK(m.reward_low < 0);
  CHECK(m.seen_low >= 0);
  CHECK(m.sign == SignClass::undecided);
  CHECK(d.recommended == ArbiterKind::nearest_neighbor);
  CHECK_THAT(d.arbiter_reason, Catch::Contains("no module's reward is proved negative") &&
                                   Catch::Contains("may be wider than the true range"));
  CHECK_FALSE(has_opposite_signs(d));
  auto reports = all_reports(r.model, d, rewardc::grammar::SourceFile("signs.rwd", spec));
  CHECK_THAT(reports.text, Catch::Contains("sign undecided (interval arithmetic"));
  CHECK_THAT(reports.text, !Catch::Contains("has negative rewards"));
  bool found = false;
  for (const auto& module : reports.json["modules"]) {
    if (module["name"] == "z, w") {
      found = true;
      CHECK(module["sign"] == "undecided");
      CHECK(module["reward_seen"].is_array());
    }
  }
  CHECK(found);
}

TEST_CASE("a reward seen below 0 proves the sign an enclosure cannot", "[report][signs]") {
  // (z - w) * (z + w) = z^2 - w^2 reaches -4 and 4; the enclosure says -8 .. 8.
  auto r = require_analysis(wide_pair("(z - w) * (z + w) / 1000000"));
  const Decomposition& d = *r.decomposition;
  const Module& m = pair_module(d);
  CHECK(m.reward_low == -8.0);
  CHECK(m.seen_low < 0);
  CHECK(m.seen_low >= -4.0);
  CHECK(m.seen_high > 0);
  CHECK(m.sign == SignClass::mixed);
  CHECK(d.recommended == ArbiterKind::greatest_mass);
  CHECK_THAT(d.arbiter_reason, Catch::Contains("at one of its states; its interval enclosure "
                                               "reaches down to -8"));
  CHECK(has_opposite_signs(d));
}

TEST_CASE("a family's range line names its ends' members and its narrowest", "[report]") {
  // W = {3, 1, 4, 1, 5}: the line used to read "from 0 .. 0.214 for i = 0 to 0 .. 0.357 for
  // i = 4", as if every member lay between; the narrowest is i = 1.
  const std::string spec =
      "task weights;\n"
      "const W[5] = {3, 1, 4, 1, 5};\n"
      "sensor x : 0 .. 4 depends on x;\n"
      "sensor v[i : 5] : bool latched depends on x;\n"
      "action go;\n"
      "reward = sum(i : 0 .. 4) W[i] / 14 * v[i];\n";
  auto r = require_analysis(spec);
  auto reports =
      all_reports(r.model, *r.decomposition, rewardc::grammar::SourceFile("w.rwd", spec));
  CHECK_THAT(reports.text,
             Catch::Contains("over the members (lowest 0 at i = 0; highest 0.35714285714285715 "
                             "at i = 4; narrowest 0 .. 0.07142857142857142 at i = 1)"));
  CHECK(reports.json["modules"][0]["member_ranges"]["narrowest"]["binders"] == "i = 1");
}
