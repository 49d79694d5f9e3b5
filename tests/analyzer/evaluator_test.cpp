// Every construct of the language, resolved and evaluated, against values computed by hand.
#include <catch2/catch.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/require_model.hpp"

using rewardc::analyzer::Evaluator;
using rewardc::analyzer::Model;
using rewardc::testing::require_model;
using rewardc::testing::run_front_end;

namespace {

// The reward of `task t; <declarations> reward = <expr>;` with every slot at its lowest value
// unless `values` says otherwise (slot order).
double reward_of(const std::string& declarations, const std::string& expr,
                 std::vector<std::int32_t> values = {}, std::int32_t action = 0) {
  Model model =
      require_model("task t;\n" + declarations + "\naction a0, a1, a2;\nreward = " + expr + ";\n");
  std::vector<std::int32_t> observation;
  for (const auto& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  for (std::size_t i = 0; i < values.size(); ++i) {
    observation[i] = values[i];
  }
  Evaluator evaluator(model);
  return evaluator.reward(observation, action);
}

}  // namespace

TEST_CASE("arithmetic precedence and associativity") {
  CHECK(reward_of("", "1 + 2 * 3") == 7);
  CHECK(reward_of("", "(1 + 2) * 3") == 9);
  CHECK(reward_of("", "2 - 3 - 4") == -5);
  CHECK(reward_of("", "8 / 4 / 2") == 1);
  CHECK(reward_of("", "-2 * 3") == -6);
  CHECK(reward_of("", "- -2") == 2);
  CHECK(reward_of("", "10 / 4") == 2.5);
  CHECK(reward_of("", "1e-3 * 1000") == 1);
  CHECK(reward_of("", "0.5 + 2.25E1") == 23);
}

TEST_CASE("consts are numbers computed from earlier consts") {
  CHECK(reward_of("const a = 10;\nconst b = a / 4 + 1;", "b") == 3.5);
  CHECK(reward_of("const a = -3;\nconst b = abs(a) * max(a, 2, 1);", "b") == 6);
}

TEST_CASE("a const override (-D) replaces the value, and later consts see the new value") {
  auto result = run_front_end(
      "task t;\nconst N = 2;\nconst M = N * 10;\nsensor s[N] : bool;\n"
      "action go;\nreward = M;\n",
      "test.rwd", {{"N", 5}});
  INFO(result.diagnostics);
  REQUIRE(result.model);
  CHECK(result.model->slots.size() == 5);
  CHECK(result.model->consts[0].overridden);
  Evaluator evaluator(*result.model);
  std::vector<std::int32_t> observation(5, 0);
  CHECK(evaluator.reward(observation, 0) == 50);
}

TEST_CASE("a const override (-D) with an unknown name is an error with a suggestion") {
  auto result =
      run_front_end("task t;\nconst N = 2;\naction go;\nreward = N;\n", "test.rwd", {{"NN", 5}});
  CHECK_FALSE(result.model);
  CHECK(result.diagnostics ==
        "rewardc: error: -D NN: the spec has no const 'NN'; did you mean 'N'?\n");
}

TEST_CASE("bools are 0 and 1 as numbers; logic short-circuits") {
  std::string sensors = "sensor p : bool;\nsensor q : bool;";
  CHECK(reward_of(sensors, "p + q", {1, 1}) == 2);
  CHECK(reward_of(sensors, "p * 3", {1, 0}) == 3);
  CHECK(reward_of(sensors, "if p and q then 1 else 0", {1, 0}) == 0);
  CHECK(reward_of(sensors, "if p or q then 1 else 0", {0, 1}) == 1);
  CHECK(reward_of(sensors, "if not p then 1 else 0", {0, 0}) == 1);
  // `not` binds looser than comparisons, tighter than `and`; `and` tighter than `or`.
  CHECK(reward_of(sensors, "if not p == q then 1 else 0", {1, 0}) == 1);
  CHECK(reward_of(sensors, "if p or q and false then 1 else 0", {1, 0}) == 1);
  CHECK(reward_of(sensors, "if (p or q) and false then 1 else 0", {1, 0}) == 0);
  CHECK(reward_of(sensors, "if p == true then 5 else 6", {1, 0}) == 5);
}

TEST_CASE("comparisons on numbers") {
  std::string sensors = "sensor v : -3 .. 3;";
  CHECK(reward_of(sensors, "if v < 0 then 1 else 0", {-2}) == 1);
  CHECK(reward_of(sensors, "if v <= -2 then 1 else 0", {-2}) == 1);
  CHECK(reward_of(sensors, "if v > -2 then 1 else 0", {-2}) == 0);
  CHECK(reward_of(sensors, "if v >= 3 then 1 else 0", {3}) == 1);
  CHECK(reward_of(sensors, "if v != 3 then 1 else 0", {3}) == 0);
  CHECK(reward_of(sensors, "if v + 1 == 4 then 1 else 0", {3}) == 1);
  CHECK(reward_of(sensors, "v * 2", {-3}) == -6);
}

TEST_CASE("if / elif / else picks the first true branch") {
  std::string sensors = "sensor v : 0 .. 3;";
  std::string expr = "if v == 0 then 10 elif v == 1 then 20 elif v < 3 then 30 else 40";
  CHECK(reward_of(sensors, expr, {0}) == 10);
  CHECK(reward_of(sensors, expr, {1}) == 20);
  CHECK(reward_of(sensors, expr, {2}) == 30);
  CHECK(reward_of(sensors, expr, {3}) == 40);
  // A nested `if` in a value needs no parentheses; inside an operand it does.
  CHECK(reward_of(sensors, "if v > 1 then if v > 2 then 3 else 2 else 1", {2}) == 2);
  CHECK(reward_of(sensors, "1 + (if v > 1 then 10 else 0)", {3}) == 11);
}

TEST_CASE("min, max and abs") {
  std::string sensors = "sensor v : -5 .. 5;";
  CHECK(reward_of(sensors, "min(v, 2)", {-4}) == -4);
  CHECK(reward_of(sensors, "min(v, 2, 1)", {4}) == 1);
  CHECK(reward_of(sensors, "max(v, 2)", {-4}) == 2);
  CHECK(reward_of(sensors, "max(v)", {-4}) == -4);
  CHECK(reward_of(sensors, "abs(v)", {-4}) == 4);
}

TEST_CASE("enumerations compare by member, and order by declaration") {
  std::string sensors = "sensor e : {low, mid, high};\nsensor f : {none, high};";
  CHECK(reward_of(sensors, "if e == mid then 1 else 0", {1, 0}) == 1);
  CHECK(reward_of(sensors, "if mid == e then 1 else 0", {1, 0}) == 1);
  CHECK(reward_of(sensors, "if e < high then 1 else 0", {1, 0}) == 1);
  CHECK(reward_of(sensors, "if e >= high then 1 else 0", {1, 0}) == 0);
  // `high` belongs to both enumerations; the other operand decides which.
  CHECK(reward_of(sensors, "if f == high then 1 else 0", {0, 1}) == 1);
  CHECK(reward_of(sensors, "if e == high then 1 else 0", {2, 0}) == 1);
  // Members only in one enumeration need no context.
  CHECK(reward_of(sensors, "if (if e == low then mid else low) == e then 1 else 0", {1, 0}) == 0);
}

TEST_CASE("structurally equal enumerations are one type") {
  Model model = require_model(
      "task t;\nsensor a : {x, y};\nsensor b : {x, y};\naction go;\n"
      "reward = if a == b then 1 else 0;\n");
  CHECK(model.enumerations.size() == 1);
}

TEST_CASE("the action just taken compares with action names") {
  std::string expr = "if action == a1 then -0.1 elif action != a0 then 1 else 0";
  CHECK(reward_of("", expr, {}, 0) == 0);
  CHECK(reward_of("", expr, {}, 1) == -0.1);
  CHECK(reward_of("", expr, {}, 2) == 1);
}

TEST_CASE("lets expand where they are used") {
  std::string decls = "sensor v : 0 .. 9;\nlet twice = v * 2;\nlet more = twice + twice;";
  CHECK(reward_of(decls, "more", {3}) == 12);
  Model model =
      require_model("task t;\nsensor v : 0 .. 9;\nlet a = v + 1;\naction go;\nreward = a;\n");
  REQUIRE(model.lets.size() == 1);
  CHECK(model.reward == model.lets[0].value);
}

TEST_CASE("sum: binders, several binders, and the product-term body") {
  std::string decls = "sensor a[3] : 0 .. 9;";
  CHECK(reward_of(decls, "sum(i : 0 .. 2) a[i]", {1, 2, 3}) == 6);
  // The body extends over * and / but not over +.
  CHECK(reward_of(decls, "sum(i : 0 .. 2) a[i] * 2 + 1", {1, 2, 3}) == 13);
  CHECK(reward_of(decls, "sum(i : 0 .. 2) (a[i] * 2 + 1)", {1, 2, 3}) == 15);
  CHECK(reward_of(decls, "sum(i : 0 .. 2) i * a[i]", {1, 2, 3}) == 8);
  CHECK(reward_of(decls, "sum(i : 1 .. 2) a[i - 1] * a[i]", {1, 2, 3}) == 8);
  std::string grid = "sensor g[r : 0 .. 1][c : -1 .. 1] : 0 .. 9;";
  // Row-major slots: g[0][-1], g[0][0], g[0][1], g[1][-1], ...
  CHECK(reward_of(grid, "sum(i : 0 .. 1, j : -1 .. 1) g[i][j] * (i + 1)", {1, 2, 3, 4, 5, 6}) ==
        6 + 2 * 15);
  CHECK(reward_of(grid, "g[1][-1]", {1, 2, 3, 4, 5, 6}) == 4);
  CHECK(reward_of(decls, "sum(i : 0 .. 2, j : 0 .. 2) (if i == j then a[i] else 0)", {1, 2, 3}) ==
        6);
  // The body takes the `/ 2`: 2 * ((1 / 2) + (2 / 2) + (3 / 2)).
  CHECK(reward_of(decls, "2 * sum(i : 0 .. 2) a[i] / 2", {1, 2, 3}) == 6);
}

TEST_CASE("an empty sum is 0, with a warning") {
  auto result = run_front_end("task t;\nconst N = 0;\naction go;\nreward = sum(i : 0 .. N-1) i;\n");
  REQUIRE(result.model);
  CHECK(result.diagnostics.find("warning: empty range 0 .. -1: this sum is 0") !=
        std::string::npos);
  Evaluator evaluator(*result.model);
  CHECK(evaluator.reward({}, 0) == 0);
}

TEST_CASE("a guarded division by a sensor is accepted and evaluates") {
  std::string decls = "sensor d : 0 .. 4;";
  CHECK(reward_of(decls, "if d != 0 then 8 / d else 0", {4}) == 2);
  CHECK(reward_of(decls, "if d == 0 then 0 else 8 / d", {2}) == 4);
  CHECK(reward_of(decls, "if d > 0 and 8 / d > 3 then 1 else 0", {2}) == 1);
  CHECK(reward_of(decls, "8 / (d + 1)", {3}) == 2);
}

// ---- all / any, enumeration comparisons, const arrays, parametric lets ---------------------

TEST_CASE("all and any: true for every / some binder value; empty ranges are true / false") {
  const std::string v = "sensor v[3] : bool;";
  CHECK(reward_of(v, "all(i : 0 .. 2) v[i]", {1, 1, 1}) == 1);
  CHECK(reward_of(v, "all(i : 0 .. 2) v[i]", {1, 0, 1}) == 0);
  CHECK(reward_of(v, "any(i : 0 .. 2) v[i]", {0, 0, 1}) == 1);
  CHECK(reward_of(v, "any(i : 0 .. 2) v[i]", {0, 0, 0}) == 0);
  CHECK(reward_of(v, "all(i : 0 .. -1) v[i]") == 1);
  CHECK(reward_of(v, "any(i : 0 .. -1) v[i]", {1, 1, 1}) == 0);
  // Only v[1] and v[2] are read: v[0] false does not matter.
  CHECK(reward_of(v, "all(i : 1 .. 2) v[i]", {0, 1, 1}) == 1);
  // A bool counts 0 or 1: the paper's equation 6.
  CHECK(reward_of(v, "if all(i : 0 .. 2) v[i] then 1 else 0", {1, 1, 1}) == 1);
  CHECK(reward_of(v, "10 * any(i : 0 .. 2) (not v[i])", {1, 0, 1}) == 10);
}

TEST_CASE("all and any with several binders and with binders in the body's arithmetic") {
  const std::string seen = "sensor seen[2][2] : bool;";
  CHECK(reward_of(seen, "all(r : 0 .. 1, c : 0 .. 1) seen[r][c]", {1, 1, 1, 1}) == 1);
  CHECK(reward_of(seen, "all(r : 0 .. 1, c : 0 .. 1) seen[r][c]", {1, 1, 0, 1}) == 0);
  CHECK(reward_of(seen, "any(r : 0 .. 1, c : 0 .. 1) seen[r][c]", {0, 0, 0, 1}) == 1);
  // The diagonal: seen[0][0] and seen[1][1].
  CHECK(reward_of(seen, "all(r : 0 .. 1) seen[r][r]", {1, 0, 0, 1}) == 1);
  CHECK(reward_of("", "all(i : 1 .. 4) (i * i > i)") == 0);
  CHECK(reward_of("", "all(i : 2 .. 4) (i * i > i)") == 1);
  CHECK(reward_of("", "sum(j : 0 .. 3) any(i : 0 .. 3) (i == j and j < 2)") == 2);
}

TEST_CASE("different enumerations are equal when their members have the same name") {
  const std::string enums = "sensor pass : {R, G, Y, B, in_taxi};\nsensor dest : {R, G, Y, B};";
  // Slots: pass (ordinal), dest (ordinal).
  CHECK(reward_of(enums, "pass == dest", {0, 0}) == 1);
  CHECK(reward_of(enums, "pass == dest", {3, 3}) == 1);
  CHECK(reward_of(enums, "pass == dest", {1, 2}) == 0);
  CHECK(reward_of(enums, "pass == dest", {4, 0}) == 0);
  CHECK(reward_of(enums, "pass != dest", {4, 3}) == 1);
  CHECK(reward_of(enums, "pass != dest", {2, 2}) == 0);
  // Shared names at different ordinals.
  const std::string shifted = "sensor a : {x, y, z};\nsensor b : {z, y};";
  CHECK(reward_of(shifted, "a == b", {2, 0}) == 1);
  CHECK(reward_of(shifted, "a == b", {1, 1}) == 1);
  CHECK(reward_of(shifted, "a == b", {0, 0}) == 0);
  CHECK(reward_of(shifted, "b != a", {2, 1}) == 1);
}

TEST_CASE("const arrays: elements by constant and binder indices, in consts and sums") {
  const std::string w = "const W[4] = {1, 2.5, -3, 4};";
  CHECK(reward_of(w, "W[1]") == 2.5);
  CHECK(reward_of(w, "W[3 - 1]") == -3);
  CHECK(reward_of(w, "sum(i : 0 .. 3) W[i]") == 4.5);
  CHECK(reward_of(w, "sum(i : 0 .. 2) W[i + 1] * i") == 2.5 * 0 + -3 * 1 + 4 * 2);
  CHECK(reward_of(w + "\nconst M = W[0] * 2 + W[3];", "M") == 6);
  CHECK(reward_of("const N = 2;\nconst W[N] = {N, N * N};\nconst V[2] = {W[1], W[0]};", "V[0]") ==
        4);
  const std::string weighted = w + "\nsensor visited[4] : bool;";
  CHECK(reward_of(weighted, "sum(i : 0 .. 3) W[i] * visited[i]", {1, 0, 1, 1}) == 1 - 3 + 4);
  CHECK(reward_of(weighted, "sum(i : 0 .. 3) (if visited[i] then W[i] else 0)", {0, 1, 0, 0}) ==
        2.5);
  CHECK(reward_of(weighted, "visited[W[1] * 2 - 4]", {0, 1, 0, 0}) == 1);
}

TEST_CASE("parametric lets: the body with the arguments in place of the parameters") {
  const std::string decls =
      "const W[3] = {1, 2, 4};\nsensor visited[3] : bool;\nsensor blocked[3] : bool;\n"
      "let reached(i) = visited[i] and not blocked[i];\n"
      "let weighted(i, w) = if reached(i) then w else 0;";
  // Slots: visited[0..2], blocked[0..2].
  CHECK(reward_of(decls, "sum(i : 0 .. 2) (if reached(i) then W[i] else 0)", {1, 1, 1, 0, 1, 0}) ==
        5);
  CHECK(reward_of(decls, "sum(i : 0 .. 2) weighted(i, W[i] * 10)", {0, 1, 1, 0, 0, 1}) == 20);
  CHECK(reward_of(decls, "reached(2) + reached(0)", {1, 0, 1, 1, 0, 0}) == 1);
  // The parameter is an expression: `i + 1` moves the read.
  CHECK(reward_of(decls, "sum(i : 0 .. 1) reached(i + 1)", {0, 1, 1, 0, 0, 0}) == 2);
  CHECK(reward_of("let near(a, b) = abs(a - b) <= 1;", "near(3, 4) + near(1, 3) + near(2, 2)") ==
        2);
}

TEST_CASE("prev reads the observation before the transition; became is b and not prev(b)") {
  Model model = require_model(
      "task t;\nsensor x : 0 .. 9;\nsensor b : bool;\nsensor v[3] : bool;\naction a0;\n"
      "reward = 10 * became(b) + x - prev(x) + sum(i : 0 .. 2) 100 * became(v[i]) + "
      "1000 * prev(all(i : 0 .. 2) v[i]);\n");
  Evaluator evaluator(model);
  // slots: x, b, v[0], v[1], v[2]
  const std::vector<std::int32_t> before{3, 0, 1, 0, 0};
  const std::vector<std::int32_t> after{5, 1, 1, 1, 0};
  // 10 (b turned on) + 5 - 3 + 100 (only v[1] turned on) + 0 (not all v before)
  CHECK(evaluator.reward(after, 0, before) == 112);
  // Without a predecessor prev reads the observation itself: nothing became true.
  CHECK(evaluator.reward(after, 0) == 0);
  const std::vector<std::int32_t> full{5, 1, 1, 1, 1};
  CHECK(evaluator.reward(full, 0) == 1000);
  CHECK(evaluator.reward(after, 0, full) == 1000);
}
