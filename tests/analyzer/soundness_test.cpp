// Splits are made only where they are proved: needles on domains too large to enumerate, the
// value-class argument that decides them, and a seeded sweep of random specs with planted
// needles checked against the reference evaluator where the needles are.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <rewardc/rng.hpp>

#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/report/report.hpp"
#include "tests/support/analysis.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::modules_sum;
using rewardc::testing::require_analysis;
using rewardc::testing::run_analysis;

namespace {

// Whether the decomposition gives the spec's reward at one observation.
bool sums_to_reward(const Model& model, const Decomposition& d,
                    const std::vector<std::int32_t>& obs, std::int32_t action) {
  Evaluator evaluator(model);
  double reward = evaluator.reward(obs, action);
  double sum = modules_sum(model, d, obs, action);
  return std::fabs(reward - sum) <= 1e-9 * (1 + std::fabs(reward));
}

// The one module whose reward reads every slot of the spec.
const Module* module_reading_all(const Model& model, const Decomposition& d) {
  for (const Module& m : d.modules) {
    if (m.reward_slots.size() == model.slots.size()) {
      return &m;
    }
  }
  return nullptr;
}

std::string needle(int values) {
  return fmt::format(
      "task needle;\nsensor x : 0 .. {0};\nsensor y : 0 .. {0};\naction up, down, left, "
      "right;\nreward = if x == 123 and y == 77 then 10 else 0;\n",
      values - 1);
}

}  // namespace

TEST_CASE("a needle beyond the enumeration budget stays one module", "[soundness]") {
  DecomposeOptions options;
  options.max_states = std::uint64_t{1} << 41;  // 2^20 values per sensor kept whole
  for (int values : {1025, 2000, 1 << 20}) {
    INFO(values << " values per sensor");
    auto r = require_analysis(needle(values), options);
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.modules.size() == 1);
    const Module& m = d.modules[0];
    CHECK(m.reward_slots.size() == 2);
    CHECK(m.split == SplitMethod::classes);
    CHECK(m.reward_high == 10);
    CHECK(m.reward_low == 0);
    std::vector<std::int32_t> at_needle{123, 77};
    CHECK(modules_sum(r.model, d, at_needle, 0) == 10);
  }
}

TEST_CASE("value classes prove a split on domains too large to enumerate", "[soundness]") {
  // [x >= 500] * 4 + [y == 3] + 1, written as one term: separable, on 10^10 points.
  auto r = require_analysis(
      "task t;\nsensor x : 0 .. 99999;\nsensor y : 0 .. 99999;\naction go;\n"
      "reward = if x < 500 then (if y == 3 then 2 else 1) else (if y == 3 then 6 else 5);\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  for (const Module& m : d.modules) {
    CHECK(m.split == SplitMethod::classes);
    CHECK(m.split_parts == 2);
    CHECK(m.reward_slots.size() == 1);
  }
  // 2 classes of x times 3 of y.
  CHECK(d.modules[0].split_samples == 6);
  for (std::int32_t x : {0, 499, 500, 99999}) {
    for (std::int32_t y : {0, 2, 3, 4, 99999}) {
      CHECK(sums_to_reward(r.model, d, {x, y}, 0));
    }
  }
}

TEST_CASE("the three-joint arm and a shaped reward with a rare bonus stay together",
          "[soundness]") {
  SECTION("a target pose of a 128^3 arm") {
    auto r = require_analysis(
        "task arm;\nsensor j[3] : 0 .. 127;\naction inc, dec;\n"
        "reward = if j[0] == 64 and j[1] == 20 and j[2] == 100 then 1 else 0;\n");
    REQUIRE(r.decomposition->modules.size() == 1);
    CHECK(r.decomposition->modules[0].split == SplitMethod::classes);
    CHECK(r.decomposition->modules[0].reward_high == 1);
  }
  SECTION("a pose reached through arithmetic") {
    auto r = require_analysis(
        "task arm;\nsensor j[3] : 0 .. 127;\naction inc, dec;\n"
        "reward = if j[0] + j[1] == 100 and j[2] == 7 then 1 else 0;\n");
    REQUIRE(r.decomposition->modules.size() == 1);
  }
  SECTION("shaping plus a rare bonus: the bonus is not lost") {
    auto r = require_analysis(
        "task shaped;\nsensor x : 0 .. 2047;\nsensor y : 0 .. 2047;\naction go;\n"
        "reward = -abs(x - 500) / 1000 - abs(y - 300) / 1000\n"
        "  + (if x == 700 and y == 300 then 100 else 0);\n");
    const Decomposition& d = *r.decomposition;
    const Module* m = module_reading_all(r.model, d);
    REQUIRE(m != nullptr);
    CHECK(m->split == SplitMethod::unproved);
    CHECK(m->reward_high >= 99);
    CHECK(sums_to_reward(r.model, d, {700, 300}, 0));
    CHECK(sums_to_reward(r.model, d, {700, 301}, 0));
  }
}

TEST_CASE("the paper's equation 6 with 30 goals is not split", "[soundness]") {
  auto r = run_analysis(
      "task eq6;\nsensor visited[30] : bool latched;\naction go;\n"
      "reward = if sum(i : 0 .. 29) visited[i] == 30 then 1 else 0;\n");
  // Kept whole it has 2^30 states, over the default --max-states: an error, never a split.
  CHECK_FALSE(r.decomposition);
  CHECK(r.diagnostics.find("more than --max-states") != std::string::npos);
  DecomposeOptions options;
  options.max_states = std::uint64_t{1} << 31;
  auto big = run_analysis(
      "task eq6;\nsensor visited[30] : bool latched;\naction go;\n"
      "reward = if sum(i : 0 .. 29) visited[i] == 30 then 1 else 0;\n",
      options);
  REQUIRE(big.decomposition);
  REQUIRE(big.decomposition->modules.size() == 1);
  CHECK(big.decomposition->modules[0].reward_slots.size() == 30);
  CHECK(big.decomposition->modules[0].split == SplitMethod::unproved);
}

namespace {

// A random spec over a few sensors too large to enumerate together, with needles planted:
// conjunctions of equalities, a few separable pieces written as one term, and shaping.
struct PlantedSpec {
  std::string text;
  std::vector<std::vector<std::int32_t>> points;  // where the needles are, and next to them
};

PlantedSpec planted_spec(std::uint64_t seed) {
  rewardc::SplitMix64 rng(seed);
  auto below = [&](std::uint64_t n) { return static_cast<std::int32_t>(rng.next() % n); };
  const int sensors = 2 + below(3);
  const std::int32_t high = 1100 + below(4000);
  PlantedSpec spec;
  spec.text = fmt::format("task planted;\nsensor s[{}] : 0 .. {};\naction a, b;\nreward = 0",
                          sensors, high);
  std::vector<std::int32_t> base(static_cast<std::size_t>(sensors), 0);
  const int terms = 1 + below(4);
  for (int t = 0; t < terms; ++t) {
    int kind = below(4);
    int i = below(static_cast<std::uint64_t>(sensors));
    int j = (i + 1 + below(static_cast<std::uint64_t>(sensors - 1))) % sensors;
    std::int32_t ci = below(static_cast<std::uint64_t>(high) + 1);
    std::int32_t cj = below(static_cast<std::uint64_t>(high) + 1);
    std::int32_t c = 1 + below(9);
    switch (kind) {
      case 0:  // a needle
        spec.text +=
            fmt::format("\n  + (if s[{}] == {} and s[{}] == {} then {} else 0)", i, ci, j, cj, c);
        break;
      case 1:  // a needle under a threshold, and the action
        spec.text +=
            fmt::format("\n  + (if s[{}] == {} and s[{}] >= {} and action == b then {} else 0)", i,
                        ci, j, cj, c);
        break;
      case 2:  // separable, as one term
        spec.text += fmt::format(
            "\n  + (if s[{0}] < {1} then (if s[{2}] == {3} then 2 else 1) else (if s[{2}] == {3} "
            "then {4} else {5}))",
            i, ci, j, cj, 2 + c, 1 + c);
        break;
      default:  // shaping that makes the slot opaque, next to a needle on it
        spec.text += fmt::format(
            "\n  - abs(s[{0}] - {1}) / 100 + (if s[{0}] == {1} and s[{2}] == {3} then {4} else 0)",
            i, ci, j, cj, c * 10);
        break;
    }
    for (std::int32_t di : {-1, 0, 1}) {
      for (std::int32_t dj : {-1, 0, 1}) {
        std::vector<std::int32_t> p = base;
        p[static_cast<std::size_t>(i)] = std::clamp(ci + di, 0, high);
        p[static_cast<std::size_t>(j)] = std::clamp(cj + dj, 0, high);
        spec.points.push_back(p);
      }
    }
  }
  spec.text += ";\n";
  // The needles' coordinates combined: where two planted terms meet.
  std::vector<std::vector<std::int32_t>> combined;
  for (std::size_t a = 0; a < spec.points.size(); ++a) {
    for (std::size_t b = 0; b < spec.points.size(); b += 9) {
      std::vector<std::int32_t> p = spec.points[a];
      for (std::size_t k = 0; k < p.size(); ++k) {
        p[k] = p[k] == 0 ? spec.points[b][k] : p[k];
      }
      combined.push_back(p);
    }
  }
  spec.points.insert(spec.points.end(), combined.begin(), combined.end());
  for (int k = 0; k < 64; ++k) {
    std::vector<std::int32_t> p(static_cast<std::size_t>(sensors));
    for (auto& v : p) {
      v = below(static_cast<std::uint64_t>(high) + 1);
    }
    spec.points.push_back(p);
  }
  return spec;
}

}  // namespace

// REWARDC_SOUNDNESS_SPECS raises the count (docs/testing.md: the long run is 10,000).
TEST_CASE("random specs with planted needles: no unsound split", "[soundness]") {
  std::uint64_t count = 200;
  if (const char* env = std::getenv("REWARDC_SOUNDNESS_SPECS")) {
    count = std::strtoull(env, nullptr, 10);
  }
  std::uint64_t unsound = 0;
  std::uint64_t split = 0;
  // The analysis allocates no table, so modules of any size are analyzed: every spec counts.
  DecomposeOptions options;
  options.max_states = std::uint64_t{1} << 62;
  for (std::uint64_t seed = 1; seed <= count; ++seed) {
    PlantedSpec spec = planted_spec(seed);
    auto r = run_analysis(spec.text, options);
    INFO("seed " << seed << "\n" << spec.text << r.diagnostics);
    REQUIRE(r.decomposition);
    split += r.decomposition->modules.size() > 1 ? 1 : 0;
    for (const auto& p : spec.points) {
      for (std::int32_t action = 0; action < 2; ++action) {
        if (!sums_to_reward(r.model, *r.decomposition, p, action)) {
          ++unsound;
          FAIL_CHECK("the modules do not sum to the reward at a needle");
        }
      }
    }
  }
  CHECK(unsound == 0);
  // The sweep must exercise splits, not only groups kept whole.
  CHECK(split * 5 >= count);
  WARN(split << " of " << count << " specs split into several modules");
}

TEST_CASE("no module whose reward is always zero", "[soundness]") {
  // The split of a term that reads the action leaves (1 - 2) * term(lowest) to the module
  // `action`; here that is -0 for every action, and it used to be a module of range -0 .. -0.
  auto r = require_analysis(
      "task t;\nsensor a : 0 .. 3;\nsensor b : 0 .. 3;\naction go, stay;\n"
      "reward = if action == go then a + b else 0;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  for (const Module& m : d.modules) {
    CHECK(m.name != "action");
    CHECK(m.split_parts == 2);
  }
  // With a remainder that is not zero the module `action` stays, and the report counts it.
  const std::string kept_text =
      "task t;\nsensor a : 0 .. 3;\nsensor b : 0 .. 3;\naction go, stay;\n"
      "reward = if action == go then a + b + 1 else 0;\n";
  auto kept = require_analysis(kept_text);
  REQUIRE(kept.decomposition->modules.size() == 3);
  CHECK(kept.decomposition->modules[2].name == "action");
  rewardc::grammar::SourceFile source("test.rwd", kept_text);
  std::string text = report_text(kept.model, *kept.decomposition, source);
  CHECK_THAT(text, Catch::Contains("into 2 modules and a remainder that reads only the action, "
                                   "in module 'action'"));
}

TEST_CASE("pinning moves off a lowest value where a piece cannot be shown finite", "[soundness]") {
  // x + (1 / n where n is not 0), written as one term with a guard that an interval
  // enclosure cannot decide: the piece of the large slot's module is enclosed, not
  // enumerated (more than 2^16 points), so its pins must make the enclosure finite.
  const std::string term = "reward = if x + n == x then x else x + 1 / n;\n";
  SECTION("the lowest pin fails, the next candidate is taken") {
    const std::string text =
        "task p;\nsensor x : 0 .. 70000;\nsensor n : 0 .. 10;\naction a, b;\n" + term;
    auto r = require_analysis(text);
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.modules.size() == 2);
    CHECK(d.modules[0].split == SplitMethod::exact);
    CHECK(d.pin_values[1] == 1);  // n: 0 made the enclosure of module x's piece infinite
    for (std::int32_t x : {0, 1, 7, 69999, 70000}) {
      for (std::int32_t n : {0, 1, 2, 10}) {
        INFO("x = " << x << ", n = " << n);
        CHECK(sums_to_reward(r.model, d, {x, n}, 0));
      }
    }
    rewardc::grammar::SourceFile source("test.rwd", text);
    CHECK_THAT(report_text(r.model, d, source),
               Catch::Contains("pinned    n = 1 (other modules' sensors in its terms; at "
                               "their lowest values a part could not be shown finite)"));
    auto json = nlohmann::json::parse(report_json(r.model, d, source));
    CHECK(json["modules"][0]["split"]["pins"] ==
          nlohmann::json::parse(R"([{"sensor": "n", "value": 1}])"));
  }
  SECTION("no candidate works: the terms stay one module, with a warning") {
    const std::string text =
        "task p;\nsensor x : 0 .. 10;\nsensor n : 0 .. 70000;\naction a, b;\n" + term;
    auto r = require_analysis(text);
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.modules.size() == 1);
    CHECK(d.modules[0].split == SplitMethod::not_finite);
    CHECK_FALSE(split_decided(d.modules[0].split));
    CHECK(d.modules[0].reward_slots.size() == 2);
    CHECK(d.pin_values == std::vector<std::int32_t>{0, 0});
    CHECK(sums_to_reward(r.model, d, {3, 0}, 0));
    CHECK(sums_to_reward(r.model, d, {3, 5}, 1));
    CHECK_THAT(r.diagnostics, Catch::Contains("warning: these terms stay one module"));
    rewardc::grammar::SourceFile source("test.rwd", text);
    CHECK_THAT(report_text(r.model, d, source),
               Catch::Contains("not split: at every pin value tried some part could not be "
                               "shown finite"));
  }
}

TEST_CASE("a difference counts as none only within its computation's rounding bound",
          "[soundness][rounding]") {
  // A fixed relative tolerance (1e-9 of the magnitudes) took the 0.5 interaction beside 2e9
  // for noise, split a from b, and the modules summed to 2e9 where the reward is 2e9 + 0.5.
  auto hidden = require_analysis(
      "task tolhidden;\nsensor a : bool;\nsensor b : bool;\naction go;\n"
      "reward = 1000000000 * a + 1000000000 * b + 0.5 * (a and b);\n");
  {
    const Decomposition& d = *hidden.decomposition;
    REQUIRE(d.modules.size() == 1);
    CHECK(d.modules[0].reward_slots.size() == 2);
    Evaluator evaluator(hidden.model);
    const std::vector<std::int32_t> both{1, 1};
    CHECK(evaluator.reward(both, 0) == 2000000000.5);
    CHECK(modules_sum(hidden.model, d, {1, 1}, 0) == 2000000000.5);
    CHECK(d.verification_largest_difference == 0);
  }
  // The 0.5 beside -1e12 made c look unread: no module saw it, and the sum was 0.5 off.
  auto tiny = require_analysis(
      "task tinydiv;\nsensor n : 0 .. 3 depends on n;\nsensor c : bool depends on c;\n"
      "action go;\nreward = 1 / (n - 0.000000000001) + (if n == 0 and c then 0.5 else 0);\n");
  {
    const Decomposition& d = *tiny.decomposition;
    const SlotId c = rewardc::testing::slot_named(tiny.model, "c");
    CHECK(std::any_of(d.modules.begin(), d.modules.end(), [&](const Module& m) {
      return std::find(m.reward_slots.begin(), m.reward_slots.end(), c) != m.reward_slots.end();
    }));
    Evaluator evaluator(tiny.model);
    const std::vector<std::int32_t> lit{0, 1};
    CHECK(modules_sum(tiny.model, d, lit, 0) == evaluator.reward(lit, 0));
  }
  // A real split whose values round (0.1 + 0.7 is not 0.8 in doubles): the mixed difference
  // is not exactly zero, is within its bound, and the report says up to what.
  const std::string rounding_text =
      "task minsplit;\nsensor a : bool;\nsensor b : bool;\naction go;\n"
      "reward = min(0.1 * a + 0.7 * b, 5);\n";
  auto rounded = require_analysis(rounding_text);
  {
    const Decomposition& d = *rounded.decomposition;
    REQUIRE(d.modules.size() == 2);
    CHECK(d.modules[0].split_rounding_bound > 0);
    CHECK(d.modules[0].split_rounding_bound < 1e-15);
    rewardc::grammar::SourceFile source("test.rwd", rounding_text);
    const std::string text = report_text(rounded.model, d, source);
    CHECK_THAT(text, Catch::Contains("proved by enumerating 4 points, up to rounding: each "
                                     "difference taken as none is within the rounding bound"));
    const nlohmann::json json = nlohmann::json::parse(report_json(rounded.model, d, source));
    CHECK(json["modules"][0]["split"]["rounding_bound"].get<double>() ==
          d.modules[0].split_rounding_bound);
  }
  // Integer arithmetic is exact: no bound, and the report says exactly.
  const std::string exact_text =
      "task exact;\nsensor a : 0 .. 3;\nsensor b : 0 .. 3;\naction go;\n"
      "reward = 3 * a + 2 * b;\n";
  auto exact = require_analysis(exact_text);
  rewardc::grammar::SourceFile source("test.rwd", exact_text);
  const std::string text = report_text(exact.model, *exact.decomposition, source);
  CHECK_THAT(text, Catch::Contains("sum to the reward on all 16 states, exactly"));
  CHECK_THAT(text, !Catch::Contains("up to rounding"));
}

TEST_CASE("rounding bounds: exact operations have none, rounded ones a true one",
          "[soundness][rounding]") {
  using rewardc::analyzer::Bounded;
  namespace rounding = rewardc::analyzer::rounding;
  CHECK(rounding::add({3, 0}, {4, 0}).error == 0);
  CHECK(rounding::multiply({6, 0}, {7, 0}).error == 0);
  CHECK(rounding::divide({6, 0}, {3, 0}).error == 0);
  // 0.1 + 0.2 rounds: the bound is the exact error of the doubles' sum, 2^-55 (an error-free
  // transformation gives it), widened by a few units of its last place.
  const Bounded sum = rounding::add({0.1, 0}, {0.2, 0});
  CHECK(sum.value == 0.1 + 0.2);
  CHECK(sum.error >= 0x1p-55);
  CHECK(sum.error < 0x1p-55 * 1.001);
  // 1 / 3 rounds by 2^-54 / 3 (the remainder 2^-54 over 3): within a few units of that.
  const Bounded third = rounding::divide({1, 0}, {3, 0});
  CHECK(third.error >= 0x1p-54 / 3);
  CHECK(third.error < 0x1p-54 / 3 * 1.001);
  // An input's error propagates: (1 +- 1e-10) * 1e6 is within 1e-4.
  const Bounded scaled = rounding::multiply({1, 1e-10}, {1e6, 0});
  CHECK(scaled.error >= 1e-4);
  CHECK(scaled.error < 1.01e-4);
  // A divisor within its bound of zero has no bound at all.
  CHECK(!std::isfinite(rounding::divide({1, 0}, {1e-20, 1e-19}).error));
  CHECK(rounding::zero_within_bound({0, 0}));
  CHECK(!rounding::zero_within_bound({1e-300, 0}));
  CHECK(rounding::zero_within_bound({1e-17, 2e-17}));
}

TEST_CASE("the bounded evaluation computes the evaluator's values bit for bit",
          "[soundness][rounding]") {
  for (const char* text :
       {"task t;\nsensor a : 0 .. 4;\nsensor b : 0 .. 4;\naction go, stay;\n"
        "reward = min(a / 3 + b * 0.7, 2.5) - abs(a - b) / 7 + (if action == go then 0.1 else "
        "-0.3) * max(a, b);\n",
        "task u;\nsensor x : 0 .. 9;\nconst W[3] = {0.1, 0.2, 0.3};\naction go;\n"
        "reward = sum(i : 0 .. 2) W[i] / (x + 1) + (if x > 4 then 1 / 3 else 0);\n"}) {
    auto r = require_analysis(text);
    Evaluator evaluator(r.model);
    const std::int32_t top = r.model.slots.size() == 2 ? 4 : 9;
    for (std::int32_t a = 0; a <= top; ++a) {
      for (std::int32_t b = 0; b <= (r.model.slots.size() == 2 ? 4 : 0); ++b) {
        std::vector<std::int32_t> obs = r.model.slots.size() == 2 ? std::vector<std::int32_t>{a, b}
                                                                  : std::vector<std::int32_t>{a};
        for (std::int32_t action = 0; action < std::int32_t(r.model.actions.size()); ++action) {
          const double plain = evaluator.reward(obs, action);
          const Bounded bounded = evaluator.reward_bounded(obs, action);
          CHECK(std::memcmp(&plain, &bounded.value, sizeof plain) == 0);
          CHECK(std::isfinite(bounded.error));
          CHECK(bounded.error < 1e-14);
        }
      }
    }
  }
}
