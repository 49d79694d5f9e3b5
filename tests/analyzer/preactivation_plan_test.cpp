// Pre-activation's plan: an approximate decomposition's residual pairs as merged states,
// computed by hand on a tiny case, within the bound or skipped with why, and keyed exactly as
// the dynamic agent keys its merged modules' rows.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <string>
#include <vector>

#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/dynamic/preactivation.hpp"
#include "tests/support/analysis.hpp"

using namespace rewardc::analyzer;
using rewardc::MergedPairState;
using rewardc::testing::require_analysis;

namespace {

Slot slot(const char* name, std::int32_t low, std::int32_t high) {
  Slot s;
  s.name = name;
  s.domain = {DomainKind::integer, low, high, -1};
  return s;
}

Module module_over(std::vector<SlotId> sensors) {
  Module m;
  m.name = "m";
  for (SlotId s : sensors) {
    m.sensors.push_back({s, Why::reward, {}});
  }
  return m;
}

ResidualPair pair_of(std::int32_t p, std::int32_t q, std::vector<SlotId> slots,
                     std::vector<std::uint64_t> region) {
  ResidualPair r;
  r.parts = {p, q};
  r.slots = std::move(slots);
  r.region = std::move(region);
  r.max_abs = 0.5;
  return r;
}

// Slots a (0 .. 1), b (1 .. 3), c (0 .. 1); module 0 sees a, b; module 1 b, c; module 2 c. One
// applied split into parts that became modules 1, 0, 2, with three residual pairs, and one split
// not applied, whose pairs are not pre-activated.
struct TinyCase {
  Model model;
  Decomposition decomposition;

  TinyCase() {
    model.slots = {slot("a", 0, 1), slot("b", 1, 3), slot("c", 0, 1)};
    decomposition.modules = {module_over({0, 1}), module_over({1, 2}), module_over({2})};
    decomposition.approximation.enabled = true;
    ApproximateSplit split;
    split.applied = true;
    for (std::int32_t module : {1, 0, 2}) {
      FittedPart part;
      part.module = module;
      split.parts.push_back(part);
    }
    // Parts 1 and 0 (modules 0 and 1) where (a, c) is (0, 1) or (1, 0).
    split.pairs.push_back(pair_of(1, 0, {0, 2}, {1, 2}));
    // Parts 0 and 2 (modules 1 and 2) where c is 1.
    split.pairs.push_back(pair_of(0, 2, {2}, {1}));
    // Parts 1 and 2 (modules 0 and 2) wherever a is 0 or 1: every one of 2 x 3 x 2 states.
    split.pairs.push_back(pair_of(1, 2, {0}, {0, 1}));
    decomposition.approximation.splits.push_back(split);
    ApproximateSplit rejected = split;
    rejected.applied = false;
    decomposition.approximation.splits.push_back(rejected);
  }
};

}  // namespace

TEST_CASE("pre-activation plan: the residual pairs' merged states by hand", "[preactivation]") {
  const TinyCase t;
  const std::vector<ResidualPairRegion> regions = residual_pair_regions(t.decomposition);
  REQUIRE(regions.size() == 3);
  CHECK(regions[0].modules == std::array<std::uint32_t, 2>{0, 1});
  CHECK(regions[0].first_sensors == std::vector<std::int32_t>{0, 1});
  CHECK(regions[0].second_sensors == std::vector<std::int32_t>{1, 2});
  CHECK(regions[1].modules == std::array<std::uint32_t, 2>{1, 2});
  CHECK(regions[2].modules == std::array<std::uint32_t, 2>{0, 2});
  CHECK(regions[2].split == 0);
  CHECK(regions[2].pair == 2);

  const std::vector<PlannedPair> plan = preactivation_plan(t.model, t.decomposition, 10);
  REQUIRE(plan.size() == 3);
  // Module 0's state is a x 3 + (b - 1), module 1's (b - 1) x 2 + c. (a, c) = (0, 1) for each
  // b: (0, 1), (1, 3), (2, 5); (1, 0): (3, 0), (4, 2), (5, 4).
  CHECK(plan[0].fits);
  CHECK(plan[0].states == 6);
  CHECK(plan[0].keys ==
        std::vector<MergedPairState>{{0, 1}, {1, 3}, {2, 5}, {3, 0}, {4, 2}, {5, 4}});
  // c = 1 for each b: module 1's (b - 1) x 2 + 1, module 2's 1.
  CHECK(plan[1].fits);
  CHECK(plan[1].keys == std::vector<MergedPairState>{{1, 1}, {3, 1}, {5, 1}});
  // 12 states, and 10 - 6 - 3 = 1 left.
  CHECK_FALSE(plan[2].fits);
  CHECK(plan[2].states == 12);
  CHECK(plan[2].keys.empty());
  CHECK(plan[2].skipped == "union of 12 states does not fit --max-merged-states 10 (1 left)");

  const std::vector<PlannedPair> tight = preactivation_plan(t.model, t.decomposition, 5);
  CHECK_FALSE(tight[0].fits);
  CHECK(tight[0].skipped == "union of 6 states does not fit --max-merged-states 5");
  CHECK(tight[1].fits);  // a later pair may still fit
  CHECK_FALSE(tight[2].fits);
}

TEST_CASE("pre-activation plan: a union too large is counted, not enumerated", "[preactivation]") {
  Model model;
  Decomposition d;
  std::vector<SlotId> low;
  std::vector<SlotId> high;
  for (SlotId s = 0; s < 40; ++s) {
    model.slots.push_back(slot("s", 0, 3));
    (s < 20 ? low : high).push_back(s);
  }
  d.modules = {module_over(low), module_over(high)};
  ApproximateSplit split;
  split.applied = true;
  split.parts.resize(2);
  split.parts[0].module = 0;
  split.parts[1].module = 1;
  split.pairs.push_back(pair_of(0, 1, {0}, {0}));  // 4^39 states
  d.approximation.splits.push_back(split);
  const std::vector<PlannedPair> plan = preactivation_plan(model, d, 1'000'000);
  REQUIRE(plan.size() == 1);
  CHECK_FALSE(plan[0].fits);
  CHECK(plan[0].skipped == "union of over 2^64 states does not fit --max-merged-states 1000000");
}

TEST_CASE("pre-activation plan: keys are the dynamic agent's states of the two modules",
          "[preactivation]") {
  // Module of a sees a and b, module of c sees b and c (their `depends on` clauses).
  auto r = require_analysis(R"(task tiny;
sensor a : 0 .. 1 depends on a, b;
sensor b : 1 .. 3 depends on b;
sensor c : bool depends on c, b;
action go, stay;
reward = a + 2 * c;
)");
  Decomposition d = *r.decomposition;
  std::int32_t of_a = -1;
  std::int32_t of_c = -1;
  for (std::size_t k = 0; k < d.modules.size(); ++k) {
    if (d.modules[k].reward_slots == std::vector<SlotId>{0}) {
      of_a = static_cast<std::int32_t>(k);
    } else if (d.modules[k].reward_slots == std::vector<SlotId>{2}) {
      of_c = static_cast<std::int32_t>(k);
    }
  }
  REQUIRE(of_a >= 0);
  REQUIRE(of_c >= 0);
  REQUIRE(d.modules[static_cast<std::size_t>(of_a)].sensors.size() == 2);
  REQUIRE(d.modules[static_cast<std::size_t>(of_c)].sensors.size() == 2);
  // A split whose parts became those modules, the residual where (a, c) is (0, 1) or (1, 0).
  ApproximateSplit split;
  split.applied = true;
  split.parts.resize(2);
  split.parts[0].module = of_c;
  split.parts[1].module = of_a;
  split.pairs.push_back(pair_of(0, 1, {0, 2}, {1, 2}));
  d.approximation.enabled = true;
  d.approximation.splits.push_back(split);
  const std::vector<PlannedPair> plan = preactivation_plan(r.model, d, 100);
  REQUIRE(plan.size() == 1);
  REQUIRE(plan[0].fits);
  const std::vector<MergedPairState>& keys = plan[0].keys;
  CHECK(keys.size() == 6);
  // Over every observation: the pair of the two modules' indices, the lower module first, is
  // a key exactly where (a, c) is in the region.
  DynamicModules modules(r.model, d);
  const auto first = static_cast<std::int32_t>(std::min(of_a, of_c));
  const auto second = static_cast<std::int32_t>(std::max(of_a, of_c));
  std::size_t found = 0;
  for (std::int32_t a = 0; a <= 1; ++a) {
    for (std::int32_t b = 1; b <= 3; ++b) {
      for (std::int32_t c = 0; c <= 1; ++c) {
        const std::array<std::int32_t, 3> obs{a, b, c};
        // Lone modules: module k is group k's only member.
        const MergedPairState key{modules.index(first, 0, obs), modules.index(second, 0, obs)};
        const bool in_region = (a == 0 && c == 1) || (a == 1 && c == 0);
        INFO(a << " " << b << " " << c);
        CHECK(std::binary_search(keys.begin(), keys.end(), key) == in_region);
        found += in_region ? 1 : 0;
      }
    }
  }
  CHECK(found == keys.size());
}
