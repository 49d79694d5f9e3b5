// The decomposition, rule by rule: normalization, grouping, semantic splits, relevance,
// families, achievements, ranges, the arbiter, sizes, warnings and the verification.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/decompose/verification.hpp"
#include "tests/support/analysis.hpp"

using namespace rewardc::analyzer;
using rewardc::ArbiterKind;
using rewardc::testing::modules_sum;
using rewardc::testing::require_analysis;
using rewardc::testing::run_analysis;

namespace {

std::vector<std::string> names(const Model& model, const std::vector<SlotId>& slots) {
  std::vector<std::string> out;
  for (SlotId s : slots) {
    out.push_back(model.slots[static_cast<std::size_t>(s)].name);
  }
  return out;
}

std::vector<std::string> sensor_names(const Model& model, const Module& m) {
  std::vector<SlotId> slots;
  for (const SensorUse& use : m.sensors) {
    slots.push_back(use.slot);
  }
  return names(model, slots);
}

const Module& module_named(const Decomposition& d, const std::string& name) {
  auto it = std::find_if(d.modules.begin(), d.modules.end(),
                         [&](const Module& m) { return m.name == name; });
  INFO("module " << name);
  REQUIRE(it != d.modules.end());
  return *it;
}

// The reward-slot sets of all modules, for comparing groupings.
std::vector<std::vector<std::string>> groupings(const Model& model, const Decomposition& d) {
  std::vector<std::vector<std::string>> out;
  for (const Module& m : d.modules) {
    out.push_back(names(model, m.reward_slots));
  }
  std::sort(out.begin(), out.end());
  return out;
}

using Groups = std::vector<std::vector<std::string>>;

const char* header = "task t;\naction stay, go;\n";

}  // namespace

TEST_CASE("normalization distributes constant factors and flattens + and -", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\nsensor c : 0 .. 3;\n"
                            "reward = 2 * (a + b) - c / 4;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.terms.size() == 3);
  CHECK(d.terms[0].scale == std::vector<ScaleStep>{{false, 2}});
  CHECK(d.terms[1].scale == std::vector<ScaleStep>{{false, 2}});
  // c / 4 then the minus sign: applied in the order the spec computes them.
  CHECK(d.terms[2].scale == std::vector<ScaleStep>{{true, 4}, {false, -1}});
  CHECK(groupings(r.model, d) == Groups{{"a"}, {"b"}, {"c"}});
  // a=3, b=1, c=2: 2 * 4 - 0.5
  CHECK(modules_sum(r.model, d, {3, 1, 2}, 0) == 7.5);
}

TEST_CASE("lets and sums expand into one term per element", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a[2] : bool;\nsensor b[3] : 0 .. 2;\n"
                            "let t = a[0] + a[1];\n"
                            "reward = t + sum(i : 0 .. 2) b[i] * 3;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.terms.size() == 5);
  CHECK(groupings(r.model, d) == Groups{{"a[0]"}, {"a[1]"}, {"b[0]"}, {"b[1]"}, {"b[2]"}});
  REQUIRE(d.families.size() == 1);
  CHECK(d.families[0].name == "b[i]");
  CHECK(d.families[0].size == 3);
}

TEST_CASE("an if whose condition reads no sensor is resolved", "[decompose]") {
  auto r = run_analysis(std::string(header) +
                        "const K = 1;\nsensor a : 0 .. 3;\nsensor b : 0 .. 3;\n"
                        "reward = if K > 0 then a else b;\n");
  REQUIRE(r.decomposition);
  CHECK(groupings(r.model, *r.decomposition) == Groups{{"a"}});
  // b is never read, and a has no clause: by default a depends on b
  CHECK(sensor_names(r.model, r.decomposition->modules[0]) == std::vector<std::string>{"a", "b"});
  CHECK(r.decomposition->modules[0].sensors[1].why == Why::by_default);
}

TEST_CASE("terms sharing sensors are grouped by union-find", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\nsensor c : 0 .. 3;\n"
                            "sensor e : 0 .. 3;\nreward = a * b + b * c + e;\n");
  CHECK(groupings(r.model, *r.decomposition) == Groups{{"a", "b", "c"}, {"e"}});
  const Module& abc = r.decomposition->modules[0];
  CHECK(abc.pieces.size() == 2);
  CHECK(abc.split == SplitMethod::exact);
  CHECK(abc.split_parts == 1);
}

TEST_CASE("a term that reads only the action is a module of one state", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : bool;\n"
                            "reward = a + (if action == stay then -1 else 0);\n");
  const Module& m = module_named(*r.decomposition, "action");
  CHECK(m.states == 1);
  CHECK(m.reward_slots.empty());
  CHECK(m.reads_action);
  CHECK(m.reward_low == -1);
  CHECK(m.reward_high == 0);
  CHECK(modules_sum(r.model, *r.decomposition, {1}, 0) == 0);
  CHECK(modules_sum(r.model, *r.decomposition, {1}, 1) == 1);
}

TEST_CASE("constant terms go to no module: a warning and the offset", "[decompose]") {
  auto r = require_analysis(std::string(header) + "sensor a : bool;\nreward = a + 5 - 2 * 1;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.modules.size() == 1);
  CHECK(d.constant_offset == 3);
  CHECK(d.constant_terms.size() == 2);
  CHECK(std::count_if(d.warnings.begin(), d.warnings.end(), [](const Warning& w) {
          return w.message.find("constant term: ") != std::string::npos;
        }) == 2);
  CHECK_THAT(r.diagnostics, Catch::Contains("test.rwd:4:14: warning: constant term: "));
}

TEST_CASE("semantic refinement splits a term that is separable in fact", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : bool;\nsensor b : 0 .. 3;\n"
                            "reward = if a then b + 1 else b;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(groupings(r.model, d) == Groups{{"a"}, {"b"}});
  for (const Module& m : d.modules) {
    CHECK(m.split == SplitMethod::exact);
    CHECK(m.split_parts == 2);
    CHECK(m.split_samples == 8);
  }
  const Module& a = module_named(d, "a");
  CHECK(a.reward_low == 0);
  CHECK(a.reward_high == 1);
  for (int av = 0; av <= 1; ++av) {
    for (int bv = 0; bv <= 3; ++bv) {
      CHECK(modules_sum(r.model, d, {av, bv}, 0) == (av ? bv + 1 : bv));
    }
  }
}

TEST_CASE("semantic refinement finds separations a syntactic grouping misses", "[decompose]") {
  // One group through shared sensors, three independent parts in fact:
  // (a+b)^2 - b^2 - a^2 = 2ab couples a and b, but c only adds.
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\nsensor c : 0 .. 3;\n"
                            "sensor e : 0 .. 3;\n"
                            "reward = max(a + c, a + c) - a + (a + b) * (a + b) - b * b - a * a"
                            " + e * (c - c + 1);\n");
  CHECK(groupings(r.model, *r.decomposition) == Groups{{"a", "b"}, {"c"}, {"e"}});
}

TEST_CASE("non-separable terms stay together", "[decompose]") {
  const char* rewards[] = {"a * b", "max(a, b)", "if a > 0 and b > 0 then 1 else 0",
                           "min(a, b) + abs(a - b)"};
  for (const char* reward : rewards) {
    DYNAMIC_SECTION(reward) {
      auto r = require_analysis(std::string(header) + "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\n" +
                                "reward = " + reward + ";\n");
      CHECK(groupings(r.model, *r.decomposition) == Groups{{"a", "b"}});
      CHECK(r.decomposition->modules[0].split == SplitMethod::exact);
      CHECK(r.decomposition->modules[0].split_parts == 1);
    }
  }
}

TEST_CASE("a sensor that a term reads but does not depend on is not a reward sensor",
          "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\n"
                            "reward = a + b - b;\n");
  CHECK(groupings(r.model, *r.decomposition) == Groups{{"a"}});
}

TEST_CASE("large domains are split only with a proof", "[decompose]") {
  std::string sensors = "sensor a : 0 .. 2000;\nsensor b : 0 .. 2000;\n";
  SECTION("separable, proved by value classes") {
    auto r = require_analysis(std::string(header) + sensors +
                              "reward = if a > 1000 then b + 1 else b;\n");
    CHECK(groupings(r.model, *r.decomposition) == Groups{{"a"}, {"b"}});
    CHECK(r.decomposition->modules[0].split == SplitMethod::classes);
    // a's two classes times b's 2,001 values.
    CHECK(r.decomposition->modules[0].split_samples == 2 * 2001);
    CHECK(r.decomposition->verification == VerificationMethod::sampling);
    CHECK(r.decomposition->verification_states == 100'000);
    CHECK(r.decomposition->verification_walk_states == 100'000);
  }
  SECTION("separable, but random tests cannot prove it: kept together") {
    auto r = require_analysis(std::string(header) + sensors +
                              "reward = if a + 0 > 1000 then b + 1 else b;\n");
    CHECK(groupings(r.model, *r.decomposition) == Groups{{"a", "b"}});
    CHECK(r.decomposition->modules[0].split == SplitMethod::unproved);
    CHECK(r.decomposition->modules[0].split_samples > 0);
  }
  SECTION("not separable") {
    auto r = require_analysis(std::string(header) + sensors + "reward = a * b;\n");
    CHECK(groupings(r.model, *r.decomposition) == Groups{{"a", "b"}});
    CHECK(r.decomposition->modules[0].split == SplitMethod::randomized);
  }
  SECTION("the same seed gives the same samples") {
    DecomposeOptions seeded;
    seeded.seed = 7;
    auto r1 = require_analysis(std::string(header) + sensors + "reward = a * b;\n", seeded);
    auto r2 = require_analysis(std::string(header) + sensors + "reward = a * b;\n", seeded);
    CHECK(r1.decomposition->modules[0].split_samples == r2.decomposition->modules[0].split_samples);
  }
}

TEST_CASE("relevance follows depends-on chains", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : bool depends on b;\nsensor b : bool depends on c;\n"
                            "sensor c : bool depends on c;\nsensor e : bool depends on e;\n"
                            "sensor f : bool;\nreward = a + e;\n");
  const Decomposition& d = *r.decomposition;
  const Module& a = module_named(d, "a");
  CHECK(sensor_names(r.model, a) == std::vector<std::string>{"a", "b", "c"});
  CHECK(a.sensors[0].why == Why::reward);
  CHECK(a.sensors[2].why == Why::depends);
  CHECK(names(r.model, a.sensors[2].chain) == std::vector<std::string>{"a", "b", "c"});
  // `e depends on e`: it evolves on its own, and f is seen by no module.
  CHECK(sensor_names(r.model, module_named(d, "e")) == std::vector<std::string>{"e"});
  CHECK_THAT(r.diagnostics, Catch::Contains("sensor 'f' is unused"));
}

TEST_CASE("without depends-on a sensor depends on what no other module rewards", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor x : 0 .. 4;\nsensor g[2] : bool;\n"
                            "reward = g[0] + g[1];\n");
  const Decomposition& d = *r.decomposition;
  for (const Module& m : d.modules) {
    // x, and not the other module's g
    REQUIRE(m.sensors.size() == 2);
    CHECK(r.model.slots[static_cast<std::size_t>(m.sensors[0].slot)].name == "x");
    CHECK(m.sensors[0].why == Why::by_default);
    CHECK(m.sensors[0].chain == std::vector<SlotId>{m.reward_slots[0], m.sensors[0].slot});
    CHECK(m.states == 10);
  }
}

TEST_CASE("the default reaches the closure of clauses beyond it", "[decompose]") {
  // d has no clause, so the street-light module depends by default on r[1], whose clause
  // leads on to the other module's r[0].
  auto r = require_analysis(std::string(header) +
                            "sensor r[2] : bool depends on r;\nsensor l : bool depends on d;\n"
                            "sensor d : 0 .. 3;\n"
                            "reward = r[0] + (if d == 0 and l then 1 else 0);\n");
  const Decomposition& d = *r.decomposition;
  const Module& road = module_named(d, "r[0]");
  CHECK(sensor_names(r.model, road) == std::vector<std::string>{"r[0]", "r[1]"});
  CHECK(road.sensors[1].why == Why::depends);
  const Module& light = module_named(d, "l, d");
  CHECK(sensor_names(r.model, light) == std::vector<std::string>{"r[0]", "r[1]", "l", "d"});
  CHECK(light.sensors[1].why == Why::by_default);
  CHECK(names(r.model, light.sensors[1].chain) == std::vector<std::string>{"d", "r[1]"});
  CHECK(light.sensors[0].why == Why::depends);
  CHECK(names(r.model, light.sensors[0].chain) == std::vector<std::string>{"d", "r[1]", "r[0]"});
}

TEST_CASE("a clause on one sensor does not change another module's sensors", "[decompose]") {
  const std::string sensors = "sensor b : 0 .. 3;\nsensor c : 0 .. 3;\n";
  const std::string reward = "reward = a + b;\n";
  auto plain = require_analysis(std::string(header) + "sensor a : 0 .. 3;\n" + sensors + reward);
  auto clause = require_analysis(std::string(header) + "sensor a : 0 .. 3 depends on a;\n" +
                                 sensors + reward);
  // The clause changes a's own module: a evolves on its own, so it no longer sees c.
  CHECK(sensor_names(plain.model, module_named(*plain.decomposition, "a")) ==
        std::vector<std::string>{"a", "c"});
  CHECK(sensor_names(clause.model, module_named(*clause.decomposition, "a")) ==
        std::vector<std::string>{"a"});
  // And nothing else: b still has no clause and still sees c.
  for (const auto* r : {&plain, &clause}) {
    const Module& b = module_named(*r->decomposition, "b");
    CHECK(sensor_names(r->model, b) == std::vector<std::string>{"b", "c"});
    CHECK(b.sensors[1].why == Why::by_default);
    CHECK(b.states == 16);
  }
}

TEST_CASE("grid world: one family of N modules over x, y, visited[i]", "[decompose]") {
  auto r = require_analysis(
      "task gridworld;\nconst N = 10;\nconst SIZE = 20;\n"
      "sensor x : 0 .. SIZE-1;\nsensor y : 0 .. SIZE-1;\n"
      "sensor visited[N] : bool latched depends on x, y;\n"
      "action up, down, left, right;\n"
      "reward = sum(i : 0 .. N-1) visited[i] / N;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.families.size() == 1);
  const Family& f = d.families[0];
  CHECK(f.name == "visited[i]");
  CHECK(f.size == 10);
  CHECK(f.stride == std::vector<std::vector<std::int64_t>>{{0}, {0}, {1}});
  CHECK(f.axes == std::vector<FamilyAxis>{{0, 0, 9}});
  CHECK(d.modules.size() == 10);
  for (std::size_t m = 0; m < d.modules.size(); ++m) {
    const Module& mod = d.modules[m];
    CHECK(mod.family == 0);
    CHECK(mod.member == static_cast<std::int32_t>(m));
    CHECK(mod.states == 800);
    CHECK(mod.achievement);
    CHECK(sensor_names(r.model, mod) ==
          std::vector<std::string>{"x", "y", "visited[" + std::to_string(m) + "]"});
    CHECK(mod.reward_low == 0);
    CHECK(mod.reward_high == 0.1);
  }
  CHECK(d.recommended == ArbiterKind::nearest_neighbor);
  CHECK(d.monolithic_states.exact());
  CHECK(d.monolithic_states.value() == 400 * 1024);
  CHECK(d.verification == VerificationMethod::enumeration);
  CHECK(d.verification_states == 400 * 1024);
}

TEST_CASE("grid world: 800 states per goal module with or without clauses, and with one on x",
          "[decompose]") {
  // The case: a harmless `depends on x` on x used to switch every module to the
  // closure, and each goal module without a clause shrank to visited[i] alone (2 states).
  const std::string head = "task gridworld;\nconst N = 10;\nconst SIZE = 20;\n";
  const std::string tail =
      "action up, down, left, right;\nreward = sum(i : 0 .. N-1) visited[i] / N;\n";
  for (const std::string x :
       {"sensor x : 0 .. SIZE-1;\n", "sensor x : 0 .. SIZE-1 depends on x;\n"}) {
    for (const std::string visited : {"sensor visited[N] : bool latched;\n",
                                      "sensor visited[N] : bool latched depends on x, y;\n"}) {
      INFO(x << visited);
      auto r = require_analysis(head + x + "sensor y : 0 .. SIZE-1;\n" + visited + tail);
      const Decomposition& d = *r.decomposition;
      REQUIRE(d.families.size() == 1);
      CHECK(d.families[0].size == 10);
      REQUIRE(d.modules.size() == 10);
      for (std::size_t m = 0; m < d.modules.size(); ++m) {
        CHECK(d.modules[m].states == 800);
        CHECK(sensor_names(r.model, d.modules[m]) ==
              std::vector<std::string>{"x", "y", "visited[" + std::to_string(m) + "]"});
      }
    }
  }
}

TEST_CASE("families need the same shape in every member", "[decompose]") {
  SECTION("indices that are not affine in the binder make single modules") {
    auto r = require_analysis(std::string(header) +
                              "sensor a[5] : bool;\nreward = sum(i : 0 .. 2) a[i * i];\n");
    CHECK(r.decomposition->families.empty());
    CHECK(r.decomposition->modules.size() == 3);
  }
  SECTION("two families from one sum") {
    auto r = require_analysis(std::string(header) +
                              "sensor a[4] : bool;\nsensor b[4] : 0 .. 2;\n"
                              "reward = sum(i : 0 .. 3) (a[i] - b[3 - i]);\n");
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.families.size() == 2);
    CHECK(d.families[0].name == "a[i]");
    CHECK(d.families[1].name == "b[-i+3]");
    CHECK(d.families[1].stride == std::vector<std::vector<std::int64_t>>{{-1}});
    CHECK(d.modules.size() == 8);
    CHECK(d.recommended == ArbiterKind::greatest_mass);
  }
}

TEST_CASE("members that differ in constant factors of the binder form one family", "[decompose]") {
  auto analyze = [](const std::string& sum) {
    return require_analysis(std::string(header) +
                            "const N = 6;\nsensor v[N] : 0 .. 2;\nreward = " + sum + ";\n");
  };
  SECTION("(i + 1) * v[i]: the factor's expression is kept, its value is the member's") {
    auto r = analyze("sum(i : 0 .. N-1) (i + 1) * v[i]");
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.families.size() == 1);
    CHECK(d.families[0].name == "v[i]");
    CHECK(d.families[0].size == 6);
    CHECK(d.families[0].stride == std::vector<std::vector<std::int64_t>>{{1}});
    for (std::size_t m = 0; m < d.modules.size(); ++m) {
      const Term& t = d.terms[static_cast<std::size_t>(d.modules[m].pieces.at(0).term)];
      REQUIRE(t.scale.size() == 1);
      CHECK(t.scale[0].expr != no_expr);
      CHECK(t.scale[0].value == static_cast<double>(m + 1));
      CHECK(d.modules[m].reward_low == 0);
      CHECK(d.modules[m].reward_high == 2.0 * static_cast<double>(m + 1));
    }
  }
  SECTION("v[i] / (i + 1) and -i * v[i] over i : 1 .. N-1, and two binders' factors") {
    for (const std::string sum :
         {"sum(i : 0 .. N-1) v[i] / (i + 1)", "sum(i : 1 .. N-1) -i * v[i]",
          // i = 0 makes a constant term, not a member that would refuse the family
          "sum(i : 0 .. N-1) -i * v[i]", "sum(i : 0 .. N-1) v[i] * (i - 2.5) / 3",
          "sum(j : 0 .. 1) sum(i : 0 .. 2) (j + i + 1) * v[3 * j + i]"}) {
      INFO(sum);
      auto r = analyze(sum);
      const Decomposition& d = *r.decomposition;
      CHECK(d.families.size() == 1);
      CHECK(std::all_of(d.modules.begin(), d.modules.end(),
                        [](const Module& m) { return m.family >= 0; }));
    }
  }
  SECTION("a factor that is a constant of the spec is still the value: no family of N types") {
    auto r = analyze("sum(i : 0 .. 2) v[i] * N");
    REQUIRE(r.decomposition->families.size() == 1);
    const Term& t = r.decomposition->terms[0];
    CHECK(t.scale[0].expr == no_expr);
    CHECK(t.scale[0].value == 6);
  }
}

TEST_CASE("a sum over two binders of a 2-D sensor is one family, in mixed radix", "[decompose]") {
  auto analyze = [](const std::string& sum) {
    return require_analysis(std::string(header) +
                            "const R = 4;\nconst C = 5;\nsensor x : 0 .. 2 depends on x;\n"
                            "sensor seen[R][C] : bool latched depends on x;\nreward = " +
                            sum + ";\n");
  };
  SECTION("the whole grid: one stride, linear in the member") {
    auto r = analyze("sum(r : 0 .. R-1, c : 0 .. C-1) seen[r][c]");
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.families.size() == 1);
    const Family& f = d.families[0];
    CHECK(f.name == "seen[r][c]");
    CHECK(f.size == 20);
    REQUIRE(f.axes.size() == 2);
    CHECK(f.axes[0].low == 0);
    CHECK(f.axes[0].high == 3);
    CHECK(f.axes[1].low == 0);
    CHECK(f.axes[1].high == 4);
    CHECK(f.stride == std::vector<std::vector<std::int64_t>>{{0, 0}, {5, 1}});
    CHECK(f.linear(1));
    for (std::int32_t m = 0; m < f.size; ++m) {
      const Module& mod = d.modules[static_cast<std::size_t>(m)];
      CHECK(mod.member == m);
      CHECK(f.value(m, 0) == m / 5);
      CHECK(f.value(m, 1) == m % 5);
      CHECK(sensor_names(r.model, mod) ==
            std::vector<std::string>{"x", fmt::format("seen[{}][{}]", m / 5, m % 5)});
    }
  }
  SECTION("a sub-box, and a weight of both binders: strides per axis, not linear") {
    auto r = analyze("sum(r : 1 .. R-2, c : 1 .. C-2) (r + c) * seen[r][c]");
    const Decomposition& d = *r.decomposition;
    REQUIRE(d.families.size() == 1);
    const Family& f = d.families[0];
    CHECK(f.size == 6);
    CHECK(f.axes[0].low == 1);
    CHECK(f.axes[1].high == 3);
    CHECK(f.stride[1] == std::vector<std::int64_t>{5, 1});
    CHECK_FALSE(f.linear(1));
    CHECK(f.offset(1, 4) == 5 + 1);        // member 4: r = 2, c = 2
    CHECK(d.modules[5].reward_high == 5);  // r = 2, c = 3
  }
  SECTION("members that are no box fall back to one-binder families") {
    // The diagonal is missing: c runs 0 .. C-1 except where c == r, a constant term there.
    auto r = analyze("sum(r : 0 .. 1, c : 0 .. C-1) (if c == r then 0 else 1) * seen[r][c]");
    const Decomposition& d = *r.decomposition;
    CHECK_FALSE(d.families.empty());
    CHECK(std::all_of(d.families.begin(), d.families.end(),
                      [](const Family& f) { return f.axes.size() == 1; }));
  }
  SECTION("a nested sum is one family too, its inner binder fastest") {
    auto r = analyze("sum(r : 0 .. R-1) sum(c : 0 .. C-1) seen[r][c]");
    REQUIRE(r.decomposition->families.size() == 1);
    CHECK(r.decomposition->families[0].axes.size() == 2);
    CHECK(r.decomposition->families[0].size == 20);
  }
}

TEST_CASE("achievement modules: c * [s] with c > 0 over a latched bool", "[decompose]") {
  auto kind = [](const std::string& sensor, const std::string& reward) {
    auto r = require_analysis(std::string(header) + sensor + "reward = " + reward + ";\n");
    return r.decomposition->modules.at(0).achievement;
  };
  CHECK(kind("sensor s : bool latched;\n", "3 * s"));
  CHECK(kind("sensor s : bool latched;\n", "if s then 2 else 0"));
  CHECK_FALSE(kind("sensor s : bool;\n", "3 * s"));
  CHECK_FALSE(kind("sensor s : bool latched;\n", "-3 * s"));
  CHECK_FALSE(kind("sensor s : bool latched;\n", "if s then 0 else 1"));
  CHECK_FALSE(kind("sensor s : bool latched;\n", "s * (if action == stay then 1 else 2)"));
}

TEST_CASE("value ranges: exact by enumeration, else by interval arithmetic", "[decompose]") {
  SECTION("enumeration") {
    auto r = require_analysis(std::string(header) + "sensor a : -3 .. 2;\nreward = a * a * a;\n");
    const Module& m = r.decomposition->modules[0];
    CHECK(m.range_method == RangeMethod::enumeration);
    CHECK(m.reward_low == -27);
    CHECK(m.reward_high == 8);
    CHECK(m.sign == SignClass::mixed);
  }
  SECTION("interval arithmetic") {
    DecomposeOptions big;
    big.max_states = std::uint64_t{1} << 40;
    auto r = require_analysis(std::string(header) +
                                  "sensor a : 0 .. 3000;\nsensor b : 0 .. 3000;\n"
                                  "reward = -(a * b) / 1000;\n",
                              big);
    const Module& m = r.decomposition->modules[0];
    CHECK(m.range_method == RangeMethod::interval);
    CHECK(m.reward_low == -9000);
    CHECK(m.reward_high == 0);
    CHECK(m.sign == SignClass::non_positive);
  }
}

TEST_CASE("the arbiter follows the signs of the module rewards", "[decompose]") {
  std::string spec = std::string(header) + "sensor a : bool;\nsensor b : bool;\n";
  auto positive = require_analysis(spec + "reward = a + 2 * b;\n");
  CHECK(positive.decomposition->recommended == ArbiterKind::nearest_neighbor);
  CHECK(positive.decomposition->arbiter == ArbiterKind::nearest_neighbor);
  auto mixed = require_analysis(spec + "reward = a - 2 * b;\n");
  CHECK(mixed.decomposition->recommended == ArbiterKind::greatest_mass);
  CHECK_THAT(mixed.decomposition->arbiter_reason, Catch::Contains("'b'"));
  CHECK_THAT(mixed.decomposition->arbiter_reason, Catch::Contains("-2"));
  DecomposeOptions override;
  override.arbiter = ArbiterKind::min_worst_loss;
  auto chosen = require_analysis(spec + "reward = a - 2 * b;\n", override);
  CHECK(chosen.decomposition->recommended == ArbiterKind::greatest_mass);
  CHECK(chosen.decomposition->arbiter == ArbiterKind::min_worst_loss);
  CHECK(chosen.decomposition->arbiter_overridden);
}

TEST_CASE("module sizes are checked against --max-states and 64 bits", "[decompose]") {
  std::string spec = std::string(header) +
                     "sensor o[9] : {none, small, large} depends on o;\n"
                     "reward = if o[4] == large then -1 else 0;\n";
  CHECK(require_analysis(spec).decomposition->modules[0].states == 19683);
  DecomposeOptions small;
  small.max_states = 1000;
  auto refused = run_analysis(spec, small);
  CHECK_FALSE(refused.decomposition);
  CHECK_THAT(refused.diagnostics, Catch::Contains("test.rwd:4:10: error: the module of this "
                                                  "term has 19,683 states, more than "
                                                  "--max-states 1,000 allows"));
  CHECK_THAT(refused.diagnostics, Catch::Contains("o (9 elements, 3 values each)"));

  auto overflow = run_analysis(std::string(header) +
                               "sensor x[7] : 0 .. 1000;\n"
                               "reward = x[0] * x[1] * x[2] * x[3] * x[4] * x[5] * x[6];\n");
  CHECK_FALSE(overflow.decomposition);
  CHECK_THAT(overflow.diagnostics, Catch::Contains("would not fit 64 bits"));
}

TEST_CASE("state counts past 64 bits are kept as logarithms", "[decompose]") {
  StateCount count(400);
  for (int i = 0; i < 100; ++i) {
    count *= 2;
  }
  CHECK_FALSE(count.exact());
  CHECK(count.log2() == Approx(108.64).epsilon(1e-4));
  CHECK(count.text() == "about 2^108.6");
  CHECK(StateCount(1638400).text() == "1,638,400");
}

TEST_CASE("warnings: latched sensors no term reads, modules that see every sensor", "[decompose]") {
  auto latched = require_analysis(std::string(header) +
                                  "sensor s : bool latched;\nsensor a : bool depends on s;\n"
                                  "reward = a;\n");
  CHECK_THAT(latched.diagnostics, Catch::Contains("latched sensor 's' is read by no reward term"));
  // Beside a module that splits off, the module that sees everything is worth a warning.
  auto whole = require_analysis(std::string(header) +
                                "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\n"
                                "sensor c : bool depends on a, b;\nreward = a * b + c;\n");
  REQUIRE(whole.decomposition->modules.size() == 2);
  CHECK_THAT(whole.diagnostics, Catch::Contains("module 'c' sees every sensor"));
  CHECK_THAT(whole.diagnostics, !Catch::Contains("module 'a, b' sees every sensor"));
  // Alone it is not: the report's first line already says the sizes are the same.
  auto single = require_analysis(std::string(header) +
                                 "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\nreward = a * b;\n");
  REQUIRE(single.decomposition->modules.size() == 1);
  CHECK(single.diagnostics.empty());
}

TEST_CASE("the verification reports a module sum that differs from the reward", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 3;\nsensor b : 0 .. 3;\nreward = a + b;\n");
  Decomposition broken = *r.decomposition;
  broken.modules[1].pieces[0].multiplier = 2;
  rewardc::grammar::Diagnostics diagnostics;
  CHECK_FALSE(verify_decomposition(r.model, broken, diagnostics));
  REQUIRE(diagnostics.has_errors());
  CHECK_THAT(diagnostics.all()[0].message, Catch::Contains("internal error"));
  CHECK_THAT(diagnostics.all()[0].message, Catch::Contains("a=0, b=1, action=stay"));
}

TEST_CASE("sampled verification finds a broken module too", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor a : 0 .. 2000;\nsensor b : 0 .. 2000;\nreward = a + b;\n");
  REQUIRE(r.decomposition->verification == VerificationMethod::sampling);
  Decomposition broken = *r.decomposition;
  broken.modules[1].pieces[0].multiplier = 1.5;
  rewardc::grammar::Diagnostics diagnostics;
  CHECK_FALSE(verify_decomposition(r.model, broken, diagnostics));
  REQUIRE(diagnostics.has_errors());
  CHECK_THAT(diagnostics.all()[0].message, Catch::Contains("internal error"));
}

TEST_CASE("a family of 20,000 modules is verified on 10^5 states of the walk", "[decompose]") {
  auto r = require_analysis(
      "task g;\nconst N = 20000;\nsensor x : 0 .. 19;\nsensor y : 0 .. 19;\n"
      "sensor visited[N] : bool latched depends on x, y;\naction up, down;\n"
      "reward = sum(i : 0 .. N-1) visited[i] / N;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.verification == VerificationMethod::sampling);
  CHECK(d.verification_states >= 64);
  CHECK(d.verification_walk_states == 100'000);
}

TEST_CASE("sampling never drops a sensor that matters only rarely", "[decompose]") {
  // max over 20 bools changes at one point in 2^19: random tests would call it constant.
  std::string args;
  for (int i = 0; i < 20; ++i) {
    args += (i == 0 ? "" : ", ") + std::string("x[") + std::to_string(i) + "]";
  }
  auto r = require_analysis(std::string(header) + "sensor x[20] : bool;\n" +
                            "reward = sum(i : 0 .. 199) max(" + args + ") * i;\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 1);
  CHECK(d.modules[0].reward_slots.size() == 20);
  // The interactions are as rare: none is found, so nothing is split and it says so.
  CHECK(d.modules[0].split == SplitMethod::unproved);
  CHECK(d.modules[0].reward_high == 19900);
}

TEST_CASE("all groups share one budget for exact enumeration", "[decompose]") {
  // Two identical groups, each within the per-group bound of 2^28 operations (16,384 points
  // times a costly sum) but not both within the budget they share: the first is enumerated,
  // the second tested at random points, and the value ranges fall back to intervals.
  auto r = require_analysis(std::string(header) +
                            "sensor a[14] : bool;\nsensor b[14] : bool;\n"
                            "reward = sum(i : 0 .. 13, j : 0 .. 13, r : 0 .. 9) a[i] * a[j]\n"
                            "       + sum(i : 0 .. 13, j : 0 .. 13, r : 0 .. 9) b[i] * b[j];\n");
  const Decomposition& d = *r.decomposition;
  REQUIRE(d.modules.size() == 2);
  CHECK(d.modules[0].split == SplitMethod::exact);
  CHECK(d.modules[0].split_samples == 16384);
  CHECK(d.modules[1].split == SplitMethod::randomized);
  CHECK(d.modules[1].range_method == RangeMethod::interval);
  // Alone, the same group is enumerated: the budget, not the group's size, decided above.
  auto alone =
      require_analysis(std::string(header) + "sensor b[14] : bool;\n" +
                       "reward = sum(i : 0 .. 13, j : 0 .. 13, r : 0 .. 9) b[i] * b[j];\n");
  REQUIRE(alone.decomposition->modules.size() == 1);
  CHECK(alone.decomposition->modules[0].split == SplitMethod::exact);
}

TEST_CASE("the sampled verification counts drawing every slot in its budget", "[decompose]") {
  // Found by fuzzing: 400,000 unread slots and a cheap reward cost nothing to evaluate,
  // so 10^5 random states were drawn, 4 * 10^10 draws. Drawing a state costs its slots.
  auto r =
      require_analysis(std::string(header) +
                       "sensor s : bool depends on s;\nsensor g[200][1000] : bool;\nreward = s;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.verification == VerificationMethod::sampling);
  CHECK(d.verification_states >= 64);
  CHECK(d.verification_states <= (std::int64_t{1} << 26) / 200'001);
}

TEST_CASE("the verification's walk counts each piece at the cost of its term", "[decompose]") {
  // Found by fuzzing: a costly term split over many modules has as many pieces, each as
  // costly as the term; counted as one operation each, the walk ran 10^5 states (seconds).
  auto r = require_analysis(
      std::string(header) + "sensor x[20] : bool;\n" +
      "reward = sum(i : 1 .. 199) max(x[1], x[1], x[2], x[3]==x[3], x[5], x[6], x[7], x[8], "
      "x[9], x[10], x[11], x[12], x[13], x[14], x[15], x[16], x[1<7], x[18], x[19]) * i;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.verification == VerificationMethod::sampling);
  CHECK(d.verification_walk_states > 0);
  CHECK(d.verification_walk_states < 100'000);
}

// ---- all / any, const arrays, parametric lets ----------------------------------------------

TEST_CASE("all and any are one term each: never additive, one module over every slot read",
          "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor visited[4] : bool latched;\nsensor hit[3] : bool;\n"
                            "reward = (if all(i : 0 .. 3) visited[i] then 1 else 0)\n"
                            "       + 2 * any(j : 0 .. 2) hit[j];\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.terms.size() == 2);
  CHECK(groupings(r.model, d) == Groups{{"hit[0]", "hit[1]", "hit[2]"},
                                        {"visited[0]", "visited[1]", "visited[2]", "visited[3]"}});
  // The equation 6 reward is 1 only when every goal is visited.
  CHECK(modules_sum(r.model, d, {1, 1, 1, 1, 0, 0, 0}, 0) == 1);
  CHECK(modules_sum(r.model, d, {1, 1, 0, 1, 0, 1, 0}, 0) == 2);
}

TEST_CASE("a const-array weighted sum is still split per goal, one family", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "const W[3] = {1, 2, 4};\nsensor visited[3] : bool latched;\n"
                            "reward = sum(i : 0 .. 2) W[i] * visited[i];\n");
  const Decomposition& d = *r.decomposition;
  CHECK(d.terms.size() == 3);
  CHECK(groupings(r.model, d) == Groups{{"visited[0]"}, {"visited[1]"}, {"visited[2]"}});
  CHECK(modules_sum(r.model, d, {0, 1, 1}, 0) == 6);
}

TEST_CASE("a parametric let inside a sum splits like its body written inline", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor visited[3] : bool latched;\nsensor blocked[3] : bool;\n"
                            "let reached(i) = visited[i] and not blocked[i];\n"
                            "reward = sum(i : 0 .. 2) (if reached(i) then 1 else 0);\n");
  const Decomposition& d = *r.decomposition;
  CHECK(groupings(r.model, d) == Groups{{"visited[0]", "blocked[0]"},
                                        {"visited[1]", "blocked[1]"},
                                        {"visited[2]", "blocked[2]"}});
  REQUIRE(d.families.size() == 1);
  CHECK(d.families[0].size == 3);
}

TEST_CASE("different enumerations compared by name are one module over both", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor pass : {R, G, in_taxi};\nsensor dest : {R, G};\n"
                            "sensor x : 0 .. 3;\n"
                            "reward = (if pass == dest then 20 else 0) + x;\n");
  const Decomposition& d = *r.decomposition;
  CHECK(groupings(r.model, d) == Groups{{"pass", "dest"}, {"x"}});
  CHECK(modules_sum(r.model, d, {1, 1, 2}, 0) == 22);
  CHECK(modules_sum(r.model, d, {2, 0, 0}, 0) == 0);
}

TEST_CASE("achievements with static slots: c(P) * [s], paid once s is true", "[decompose]") {
  auto kind = [](const std::string& sensors, const std::string& reward) {
    auto r = require_analysis(std::string(header) + sensors + "reward = " + reward + ";\n");
    const Module& m = r.decomposition->modules.at(0);
    return m.achievement ? r.model.slots[static_cast<std::size_t>(m.achievement_slot)].name
                         : std::string("none");
  };
  const std::string both = "sensor s : bool latched;\nsensor p : bool static;\n";
  CHECK(kind(both, "p * s") == "s");
  CHECK(kind(both, "if p then 2 * s else s") == "s");
  CHECK(kind(both + "sensor q : bool static;\n", "(p + q) * s") == "s");
  // A negative c, a reward while s is false, or one that reads the
  // action: not an achievement.
  CHECK(kind(both, "(p - 1) * s") == "none");
  CHECK(kind(both, "p * (not s)") == "none");
  CHECK(kind(both, "p * s * (if action == stay then 1 else 2)") == "none");
  // A slot that may change within the episode is not P.
  CHECK(kind("sensor s : bool latched;\nsensor p : bool;\n", "p * s") == "none");
}

TEST_CASE("an achievement's payment is exact only where episodes never end", "[decompose]") {
  auto payment = [](const std::string& end) {
    auto r = require_analysis(
        "task goal;\nsensor x : 0 .. 3 depends on x;\nsensor v : bool latched depends on x;\n"
        "action go, stay;\nreward = 2 * v;\n" +
        end);
    REQUIRE(r.decomposition->modules.at(0).achievement);
    return achievement_payment(r.model);
  };
  CHECK(payment("terminates never;\n").exact);
  const PaymentRule when = payment("terminates when v and x == 3;\n");
  CHECK_FALSE(when.exact);
  CHECK_THAT(when.rule, Catch::StartsWith("approximate") && Catch::Contains("as if the episode "
                                                                            "went on for ever"));
  const PaymentRule undeclared = payment("");
  CHECK_FALSE(undeclared.exact);
  CHECK_THAT(undeclared.rule, Catch::Contains("the spec does not say when episodes end"));
}

TEST_CASE("a family is an achievement only if every member is", "[decompose]") {
  // A spec that once broke this: the first member of each family has the shape, later ones pay a
  // negative reward once their latched sensor is true. The kind was the first member's.
  auto kinds = [](const std::string& weights) {
    auto r = require_analysis(
        "task achsign;\n"
        "const W[4] = {" +
        weights +
        "};\n"
        "sensor x : 0 .. 3 depends on x;\n"
        "sensor visited[i : 4] : bool latched depends on x;\n"
        "sensor present[i : 4] : bool static;\n"
        "sensor got[i : 4] : bool latched depends on x;\n"
        "action go;\n"
        "reward = sum(i : 0 .. 3) (1.5 - i) * visited[i] + "
        "sum(i : 0 .. 3) W[i] * present[i] * got[i];\n");
    REQUIRE(r.decomposition->modules.size() == 8);
    REQUIRE(r.decomposition->families.size() == 2);
    std::string out;
    for (const Module& m : r.decomposition->modules) {
      out += m.achievement ? 'A' : '-';
    }
    return std::pair{out, r.decomposition->modules[4].achievement_refusal};
  };
  const auto [mixed, why] = kinds("1, 2, -1, 0.5");
  CHECK(mixed == "--------");
  CHECK_THAT(why, Catch::Contains("1 of its 4 members is not one (for i = 2"));
  CHECK(kinds("-1, 2, 1, 0.5").first == "--------");
  CHECK(kinds("1, 2, 1, -0.5").first == "--------");
  // Every member of the second family pays a positive amount: it is one; the first is not.
  const auto [positive, none] = kinds("1, 2, 1, 0.5");
  CHECK(positive == "----AAAA");
  CHECK(none.empty());
}

TEST_CASE("relabelling: one static slot that nothing else the module sees evolves with",
          "[decompose]") {
  auto relabel = [](const std::string& spec) {
    auto r = require_analysis(std::string(header) + spec);
    const Module& m = r.decomposition->modules.at(0);
    return m.relabel_slot >= 0 ? r.model.slots[static_cast<std::size_t>(m.relabel_slot)].name
                               : "no: " + m.relabel_refusal;
  };
  const std::string fruit =
      "sensor x : 0 .. 3 depends on x;\nsensor p : bool static;\n"
      "sensor v : bool latched depends on x;\n";
  CHECK(relabel(fruit + "reward = p * v;\n") == "p");
  CHECK(relabel("sensor x : 0 .. 3 depends on x;\nsensor p : 0 .. 2 static;\n"
                "sensor v : bool latched depends on x, p;\nreward = v;\n") == "no: v depends on p");
  CHECK(relabel("sensor x : 0 .. 3 depends on x;\nsensor p : bool static;\n"
                "sensor v : bool latched depends on x, p;\nreward = p * v;\n") ==
        "no: v depends on p");
  CHECK(relabel("sensor x : 0 .. 3;\nsensor p : bool static;\n"
                "sensor v : bool latched depends on x;\nreward = p * v;\n") ==
        "no: x has no 'depends on' clause, so it is taken to depend on p");
  CHECK(relabel("sensor x : 0 .. 3 depends on x;\nsensor p : bool static;\n"
                "sensor q : bool static;\nsensor v : bool latched depends on x;\n"
                "reward = (p + q) * v;\n") ==
        "no: it sees 2 static sensors (p, q); only a module with one is relabelled");
  CHECK(relabel("sensor x : 0 .. 3 depends on x;\nsensor p : 0 .. 64 static;\n"
                "sensor v : bool latched depends on x;\nreward = p * v;\n") ==
        "no: p has 65 values; at most 64 are relabelled");
  CHECK(relabel("sensor x : 0 .. 3 depends on x;\nsensor p : 0 .. 63 static;\n"
                "sensor v : bool latched depends on x;\nreward = p * v;\n") == "p");
  // Without static slots there is nothing to say.
  auto plain = require_analysis(std::string(header) + "sensor x : 0 .. 3;\nreward = x;\n");
  CHECK(plain.decomposition->modules.at(0).relabel_slot == -1);
  CHECK(plain.decomposition->modules.at(0).relabel_refusal.empty());
}

TEST_CASE("relabelling in a family: every member relabels its own static slot", "[decompose]") {
  auto r = require_analysis(std::string(header) +
                            "sensor x : 0 .. 3 depends on x;\nsensor p[i : 3] : bool static;\n"
                            "sensor v[i : 3] : bool latched depends on x;\n"
                            "reward = sum(i : 0 .. 2) p[i] * v[i];\n");
  REQUIRE(r.decomposition->families.size() == 1);
  REQUIRE(r.decomposition->modules.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    const Module& m = r.decomposition->modules[i];
    CHECK(m.achievement);
    REQUIRE(m.relabel_slot >= 0);
    CHECK(r.model.slots[static_cast<std::size_t>(m.relabel_slot)].name == fmt::format("p[{}]", i));
  }
  // Members whose latched slot depends on a static slot cannot relabel.
  auto mixed = require_analysis(std::string(header) +
                                "sensor x : 0 .. 3 depends on x;\nsensor p[i : 2] : bool static;\n"
                                "sensor v[i : 2] : bool latched depends on x, p[0];\n"
                                "reward = sum(i : 0 .. 1) p[i] * v[i];\n");
  for (const Module& m : mixed.decomposition->modules) {
    CHECK(m.relabel_slot == -1);
    CHECK_FALSE(m.relabel_refusal.empty());
  }
}

TEST_CASE("prev and became: a transition reward, over every pair of values", "[decompose]") {
  // x - prev(x) is 0 on every observation that is its own predecessor: a test of one
  // observation would find the module constant and drop it.
  auto r = require_analysis(
      "task moves;\n"
      "sensor x : 0 .. 4 depends on x;\n"
      "sensor y : 0 .. 2 depends on y;\n"
      "action left, right;\n"
      "reward = 0.5 * (x - prev(x)) + (if x == 4 and prev(y) == 2 then 1 else 0) + y;\n");
  const Decomposition& d = *r.decomposition;
  // The terms reading x and prev(y) tie x and y into one group, kept whole.
  REQUIRE(d.modules.size() == 1);
  const Module& m = d.modules[0];
  CHECK(m.split == SplitMethod::transition);
  CHECK(m.reward_slots == std::vector<SlotId>{0, 1});
  CHECK(m.previous_slots == std::vector<SlotId>{0, 1});
  CHECK(d.constant_terms.empty());
  // Over every (previous, reached) pair: 0.5 * (0 - 4) + 0 = -2 at the low end; 0.5 * 4 + 1 +
  // 2 = 5 at the high end. On the diagonal alone it would be 0 .. 3.
  CHECK(m.range_method == RangeMethod::enumeration);
  CHECK(m.reward_low == -2);
  CHECK(m.reward_high == 5);
  CHECK(m.sign == SignClass::mixed);
  // The verification checks transitions: 5 * 3 states reached, 5 * 3 previous values.
  CHECK(d.verification_over_transitions);
  CHECK(d.verification_states == 15 * 15);
}

TEST_CASE("became on a latched bool is an achievement paid once", "[decompose]") {
  auto analysis = [](const std::string& reward) {
    return require_analysis(
        "task once;\n"
        "sensor x : 0 .. 3 depends on x;\n"
        "sensor got[i : 3] : bool latched depends on x;\n"
        "sensor present[i : 3] : bool static;\n"
        "action go, back;\n"
        "reward = " +
        reward + ";\n");
  };
  {
    auto r = analysis("sum(i : 0 .. 2) became(got[i]) / 3");
    REQUIRE(r.decomposition->modules.size() == 3);
    for (const Module& m : r.decomposition->modules) {
      CHECK(m.achievement);
      CHECK(m.achievement_pays_once);
      CHECK(m.previous_slots.size() == 1);
      CHECK(m.reward_high == 1.0 / 3);
    }
  }
  {
    // With static slots the amount may depend on them, and be 0 for some.
    auto r = analysis("sum(i : 0 .. 2) 2 * present[i] * became(got[i])");
    for (const Module& m : r.decomposition->modules) {
      CHECK(m.achievement);
      CHECK(m.achievement_pays_once);
    }
  }
  {
    // Paid once and then latched as well: neither shape.
    auto r = analysis("sum(i : 0 .. 2) (became(got[i]) + got[i])");
    for (const Module& m : r.decomposition->modules) {
      CHECK_FALSE(m.achievement);
      CHECK_FALSE(m.achievement_pays_once);
    }
  }
  {
    // Paid when the sensor turns off (which a latched sensor never does) is no achievement.
    auto r = analysis("sum(i : 0 .. 2) (prev(got[i]) and not got[i])");
    for (const Module& m : r.decomposition->modules) {
      CHECK_FALSE(m.achievement);
    }
  }
  {
    // The latched form is still the latched kind.
    auto r = analysis("sum(i : 0 .. 2) got[i]");
    for (const Module& m : r.decomposition->modules) {
      CHECK(m.achievement);
      CHECK_FALSE(m.achievement_pays_once);
      CHECK(m.previous_slots.empty());
    }
  }
}

TEST_CASE("the reward reads prev only where the spec says so", "[decompose]") {
  auto r = require_analysis(
      "task mixed;\n"
      "sensor a : bool latched;\n"
      "sensor b : 0 .. 3;\n"
      "action go;\n"
      "reward = became(a) + b;\n");
  CHECK(r.model.reads_previous);
  REQUIRE(r.decomposition->modules.size() == 2);
  CHECK(r.decomposition->modules[0].previous_slots == std::vector<SlotId>{0});
  CHECK(r.decomposition->modules[1].previous_slots.empty());
  CHECK(r.decomposition->modules[1].split == SplitMethod::syntactic);
  auto plain = require_analysis("task plain;\nsensor a : bool latched;\naction go;\nreward = a;\n");
  CHECK_FALSE(plain.model.reads_previous);
  CHECK_FALSE(plain.decomposition->verification_over_transitions);
}
