// The Model the resolver builds: slots, domains, dimensions, latched and depends-on, actions.
#include <fmt/format.h>
#include <catch2/catch.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/require_model.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::require_model;
using rewardc::testing::run_front_end;

TEST_CASE("keywords are whole words: iffy, summary, android are names") {
  Model model = require_model(
      "task t;\nsensor iffy : bool;\nsensor summary : 0 .. 2;\nsensor android : bool;\n"
      "sensor notable : bool;\nsensor elsewhere : bool;\naction go;\n"
      "reward = iffy + summary + android + notable + elsewhere;\n");
  REQUIRE(model.sensors.size() == 5);
  CHECK(model.sensors[0].name == "iffy");
  CHECK(model.sensors[1].name == "summary");
}

TEST_CASE("comments and free whitespace") {
  Model model = require_model(
      "// a line comment\ntask /* inline */ t;\n/* a block\n comment */\n"
      "action go;   // trailing\nreward\n=\n1\n;");
  CHECK(model.task == "t");
}

TEST_CASE("slots are laid out in declaration order, arrays row-major") {
  Model model = require_model(
      "task t;\nsensor a : bool;\nsensor g[-1 .. 1][2] : 0 .. 3;\nsensor b[i : 2] : {p, q};\n"
      "action go;\nreward = 0;\n");
  std::vector<std::string> expected = {"a",       "g[-1][0]", "g[-1][1]", "g[0][0]", "g[0][1]",
                                       "g[1][0]", "g[1][1]",  "b[0]",     "b[1]"};
  REQUIRE(model.slots.size() == expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    CHECK(model.slots[i].name == expected[i]);
  }
  const Sensor& g = model.sensors[1];
  CHECK(g.first_slot == 1);
  CHECK(g.slot_count == 6);
  REQUIRE(g.dimensions.size() == 2);
  CHECK(g.dimensions[0].low == -1);
  CHECK(g.dimensions[0].high == 1);
  CHECK(g.dimensions[1].low == 0);
  CHECK(g.dimensions[1].high == 1);
  std::vector<std::int32_t> index{0, 1};
  CHECK(model.find_slot(1, index) == 4);
  std::vector<std::int32_t> outside{2, 0};
  CHECK_FALSE(model.find_slot(1, outside));
  CHECK(model.sensors[2].dimensions[0].index_name == "i");
}

TEST_CASE("domains: bool, integer ranges, enumerations") {
  Model model = require_model(
      "task t;\nconst HI = 7;\nsensor a : bool;\nsensor b : -2 .. HI;\nsensor c : {x, y, z};\n"
      "action go;\nreward = 0;\n");
  CHECK(model.slots[0].domain.kind == DomainKind::boolean);
  CHECK(model.slots[0].domain.size() == 2);
  CHECK(model.slots[1].domain.kind == DomainKind::integer);
  CHECK(model.slots[1].domain.low == -2);
  CHECK(model.slots[1].domain.high == 7);
  CHECK(model.slots[2].domain.kind == DomainKind::enumeration);
  CHECK(model.slots[2].domain.size() == 3);
  CHECK(model.parse_value(2, "y") == 1);
  CHECK_FALSE(model.parse_value(2, "w"));
  CHECK(model.parse_value(1, "-2") == -2);
  CHECK_FALSE(model.parse_value(1, "8"));
  CHECK(model.parse_value(0, "true") == 1);
  CHECK(model.format_value(2, 2) == "z");
}

TEST_CASE("the largest domain, 2^31 values, is accepted") {
  Model model = require_model("task t;\nsensor s : -2147483648 .. -1;\naction go;\nreward = 0;\n");
  CHECK(model.slots[0].domain.size() == (std::int64_t{1} << 31));
}

TEST_CASE("actions may be split over several declarations") {
  Model model = require_model("task t;\naction up, down;\naction stay;\nreward = 0;\n");
  REQUIRE(model.actions.size() == 3);
  CHECK(model.actions[2].name == "stay");
  CHECK(model.find_action("down") == 1);
}

TEST_CASE("latched and depends on, with named indices and later sensors") {
  Model model = require_model(
      "task t;\nsensor x : 0 .. 3;\nsensor eaten[i : 3] : bool latched depends on x, y, "
      "present[i];\nsensor y : 0 .. 3;\nsensor present[3] : bool;\naction go;\nreward = 0;\n");
  const Sensor& eaten = model.sensors[1];
  CHECK(eaten.latched);
  CHECK(eaten.has_depends);
  CHECK_FALSE(model.sensors[0].has_depends);
  const Slot& e2 = model.slots[static_cast<std::size_t>(eaten.first_slot + 2)];
  CHECK(model.slot_names(e2.depends_on) == std::vector<std::string>{"x", "y", "present[2]"});
}

TEST_CASE("depends on an array name means all of its elements, without duplicates") {
  Model model = require_model(
      "task t;\nsensor road[-1 .. 1] : bool depends on road, road[0];\naction go;\nreward = 0;\n");
  for (SlotId s = 0; s < 3; ++s) {
    CHECK(model.slot_names(model.slots[static_cast<std::size_t>(s)].depends_on) ==
          std::vector<std::string>{"road[-1]", "road[0]", "road[1]"});
  }
}

TEST_CASE("the IR: constant indices become slots, binder indices stay indexed") {
  Model model = require_model(
      "task t;\nsensor a[3] : bool;\naction go;\n"
      "reward = a[1] + sum(i : 0 .. 2) a[i];\n");
  const Node& root = model.node(model.reward);
  REQUIRE(root.op == Op::add);
  const Node& left = model.node(root.operands[0]);
  CHECK(left.op == Op::slot);
  CHECK(left.index == 1);
  CHECK(left.type.kind == TypeKind::boolean);
  const Node& sum = model.node(root.operands[1]);
  REQUIRE(sum.op == Op::sum);
  CHECK(model.binders[static_cast<std::size_t>(sum.index)].low == 0);
  CHECK(model.binders[static_cast<std::size_t>(sum.index)].high == 2);
  CHECK(model.node(sum.operands[0]).op == Op::indexed_slot);
}

TEST_CASE("elif chains become nested selects") {
  Model model = require_model(
      "task t;\nsensor v : 0 .. 3;\naction go;\n"
      "reward = if v == 0 then 1 elif v == 1 then 2 else 3;\n");
  const Node& outer = model.node(model.reward);
  REQUIRE(outer.op == Op::select);
  CHECK(model.node(outer.operands[2]).op == Op::select);
}

TEST_CASE("every semantic error of a file is reported in one run") {
  auto result = run_front_end(
      "task t;\nsensor s : bool;\naction go;\nlet a = s + unknown1;\nlet b = s * unknown2;\n"
      "reward = a + b + unknown3;\n");
  CHECK_FALSE(result.model);
  CHECK(result.error_count == 3);
  CHECK(result.diagnostics.find("test.rwd:4:13: error: unknown name 'unknown1'") !=
        std::string::npos);
  CHECK(result.diagnostics.find("test.rwd:5:13: error: unknown name 'unknown2'") !=
        std::string::npos);
  CHECK(result.diagnostics.find("test.rwd:6:18: error: unknown name 'unknown3'") !=
        std::string::npos);
}

TEST_CASE("long chains are bounded in depth, so no phase overflows its stack") {
  auto chain = [](int terms) {
    std::string text = "task t;\nsensor d : 0 .. 3;\naction go;\nreward = d";
    for (int i = 1; i < terms; ++i) {
      text += " + d";
    }
    return text + ";\n";
  };
  auto ok = run_front_end(chain(2400));
  CHECK(ok.model);
  auto deep = run_front_end(chain(100000));
  CHECK_FALSE(deep.model);
  CHECK(deep.error_count == 1);
  CHECK(deep.diagnostics.find("test.rwd:4:10: error: this expression nests more than 2500 "
                              "operations deep") == 0);
}

TEST_CASE("lets that double at each step are refused before they expand") {
  std::string text = "task t;\nsensor d : 0 .. 3;\naction go;\nlet a0 = d;\n";
  for (int i = 1; i <= 30; ++i) {
    text += "let a" + std::to_string(i) + " = a" + std::to_string(i - 1) + " + a" +
            std::to_string(i - 1) + ";\n";
  }
  text += "reward = a30;\n";
  auto result = run_front_end(text);
  CHECK_FALSE(result.model);
  CHECK(result.diagnostics.find("error: the reward expands to more than 1000000 operations") !=
        std::string::npos);
}

TEST_CASE("sum bounds may not use binders, of the same sum or an enclosing one") {
  for (std::string reward :
       {"sum(i : 0 .. 4) sum(j : 0 .. i) s[j]", "sum(i : 0 .. 4, j : 0 .. i) s[j]"}) {
    auto result =
        run_front_end("task t;\nsensor s[5] : bool;\naction go;\nreward = " + reward + ";\n");
    INFO(reward);
    CHECK_FALSE(result.model);
    CHECK(result.diagnostics.find("error: 'i' is a sum binder, but the bounds of a sum must be "
                                  "constant") != std::string::npos);
  }
}

TEST_CASE("a divisor with a sum inside is checked over all of the sum's elements") {
  auto bad = run_front_end(
      "task t;\nsensor a[2] : bool;\naction go;\nreward = 1 / (2 - sum(i : 0 .. 1) a[i]);\n");
  CHECK_FALSE(bad.model);
  CHECK(bad.diagnostics.find(
            "test.rwd:4:12: error: division by zero when a[0] = true, a[1] = true") == 0);
  auto ok = run_front_end(
      "task t;\nsensor a[2] : bool;\naction go;\nreward = 1 / (3 - sum(i : 0 .. 1) a[i]);\n");
  CHECK(ok.model);
}

TEST_CASE("an enumeration member may share its name with an action") {
  for (std::string order :
       {"sensor a : {stay, y};\naction stay, go;\n", "action stay, go;\nsensor a : {stay, y};\n"}) {
    auto result =
        run_front_end("task t;\n" + order +
                      "reward = (if a == stay then 1 else 0) + (if action == stay then 10 "
                      "else 0);\n");
    INFO(result.diagnostics);
    REQUIRE(result.model);
    rewardc::analyzer::Evaluator evaluator(*result.model);
    std::vector<std::int32_t> observation{0};
    CHECK(evaluator.reward(observation, 0) == 11);
    CHECK(evaluator.reward(observation, 1) == 1);
  }
}

TEST_CASE("a sum in a constant, or in a sum's bounds, may use its own binder") {
  auto result = run_front_end(
      "task t;\nconst N = sum(i : 0 .. 3) i;\naction go;\n"
      "reward = sum(i : 0 .. sum(k : 0 .. 2) k) i;\n");
  INFO(result.diagnostics);
  REQUIRE(result.model);
  CHECK(result.model->consts[0].value == 6);
  rewardc::analyzer::Evaluator evaluator(*result.model);
  CHECK(evaluator.reward({}, 0) == 0 + 1 + 2 + 3);
}

// ---- all / any, enumeration comparisons, const arrays, parametric lets ---------------------

TEST_CASE("all and any: one bool node per binder, the first binder outermost") {
  Model model = require_model(
      "task t;\nsensor seen[2][3] : bool;\naction go;\n"
      "reward = if all(r : 0 .. 1, c : 0 .. 2) seen[r][c] then 1 else 0;\n");
  const Node& select = model.node(model.reward);
  REQUIRE(select.op == Op::select);
  const Node& outer = model.node(select.operands[0]);
  REQUIRE(outer.op == Op::all);
  CHECK(outer.type.kind == TypeKind::boolean);
  CHECK(model.binders[static_cast<std::size_t>(outer.index)].name == "r");
  const Node& inner = model.node(outer.operands[0]);
  REQUIRE(inner.op == Op::all);
  CHECK(model.binders[static_cast<std::size_t>(inner.index)].name == "c");
  CHECK(model.node(inner.operands[0]).op == Op::indexed_slot);
}

TEST_CASE("an empty all or any warns with its value") {
  auto result = run_front_end(
      "task t;\nsensor s[2] : bool;\naction go;\n"
      "reward = (all(i : 1 .. 0) s[i]) + (any(j : 1 .. 0) s[j]);\n");
  REQUIRE(result.model);
  CHECK(result.diagnostics.find("test.rwd:4:19: warning: empty range 1 .. 0: this 'all' is true") !=
        std::string::npos);
  CHECK(result.diagnostics.find("test.rwd:4:44: warning: empty range 1 .. 0: this 'any' is "
                                "false") != std::string::npos);
}

TEST_CASE("different enumerations compare by member name: written out over shared members") {
  Model model = require_model(
      "task t;\nsensor pass : {R, G, Y, B, in_taxi};\nsensor dest : {R, G, Y, B};\naction go;\n"
      "reward = pass != dest;\n");
  const Node& root = model.node(model.reward);
  REQUIRE(root.op == Op::logical_not);
  // Four shared members: three ors over four (pass == m and dest == m).
  std::size_t ands = 0;
  std::size_t ors = 0;
  for (const Node& n : model.nodes) {
    ands += n.op == Op::logical_and ? 1 : 0;
    ors += n.op == Op::logical_or ? 1 : 0;
  }
  CHECK(ands == 4);
  CHECK(ors == 3);
}

TEST_CASE("const arrays: constant indices fold, binder indices make element nodes") {
  Model model = require_model(
      "task t;\nconst N = 3;\nconst W[N] = {0.5, N, N * 2};\nconst M = W[2] * 2 + W[0];\n"
      "sensor s[N] : bool;\naction go;\nreward = W[1] + sum(i : 0 .. N-1) W[i] * s[i] + M;\n");
  REQUIRE(model.const_arrays.size() == 1);
  CHECK(model.const_arrays[0].name == "W");
  CHECK(model.const_arrays[0].values == std::vector<double>{0.5, 3, 6});
  CHECK_FALSE(model.const_arrays[0].overridden);
  REQUIRE(model.consts.size() == 2);
  CHECK(model.consts[1].value == 12.5);
  std::size_t elements = 0;
  for (const Node& n : model.nodes) {
    if (n.op == Op::element) {
      ++elements;
      CHECK(n.index == 0);
      CHECK(model.node(n.operands[0]).op == Op::binder);
    }
  }
  CHECK(elements == 1);
}

TEST_CASE("a const array as a sum bound and in a sensor's size") {
  Model model = require_model(
      "task t;\nconst B[2] = {2, 4};\nsensor s[B[1]] : bool;\naction go;\n"
      "reward = sum(i : B[0] .. B[1] - 1) s[i];\n");
  CHECK(model.slots.size() == 4);
}

TEST_CASE("a -D override replaces a const array whole, and checks its shape") {
  const std::string text =
      "task t;\nconst N = 2;\nconst W[N] = {1, 2};\naction go;\nreward = W[0] + W[1];\n";
  rewardc::analyzer::ConstOverride array{"W", std::vector<double>{10, 20}};
  auto ok = run_front_end(text, "test.rwd", {array});
  REQUIRE(ok.model);
  CHECK(ok.model->const_arrays[0].values == std::vector<double>{10, 20});
  CHECK(ok.model->const_arrays[0].overridden);
  Evaluator evaluator(*ok.model);
  CHECK(evaluator.reward({}, 0) == 30);

  rewardc::analyzer::ConstOverride short_array{"W", std::vector<double>{1}};
  auto wrong_count = run_front_end(text, "test.rwd", {short_array});
  CHECK_FALSE(wrong_count.model);
  CHECK(wrong_count.diagnostics ==
        "rewardc: error: -D W: 'W' has 2 elements, but 1 value is given\n");

  rewardc::analyzer::ConstOverride scalar{"W", 3};
  auto scalar_for_array = run_front_end(text, "test.rwd", {scalar});
  CHECK_FALSE(scalar_for_array.model);
  CHECK(scalar_for_array.diagnostics ==
        "rewardc: error: -D W: 'W' is a const array of 2 values; give them all, as in -D "
        "'W={...}'\n");

  rewardc::analyzer::ConstOverride array_for_scalar{"N", std::vector<double>{1, 2}};
  auto array_for_const = run_front_end(text, "test.rwd", {array_for_scalar});
  CHECK_FALSE(array_for_const.model);
  CHECK(array_for_const.diagnostics ==
        "rewardc: error: -D N: 'N' is a const, not a const array; give one number, as in -D "
        "N=3\n");
}

TEST_CASE("a parametric let makes exactly the IR of its body written inline") {
  const std::string declarations =
      "task t;\nconst N = 3;\nsensor visited[N] : bool;\nsensor blocked[N] : bool;\n"
      "action go;\n";
  Model with_let = require_model(declarations +
                                 "let reached(i) = visited[i] and not blocked[i];\n"
                                 "reward = sum(k : 0 .. N-1) (if reached(k) then 1 else 0);\n");
  Model inline_body = require_model(
      declarations +
      "reward = sum(k : 0 .. N-1) (if visited[k] and not blocked[k] then 1 else 0);\n");
  auto shape = [](const Model& model) {
    std::vector<std::pair<Op, std::size_t>> nodes;
    std::vector<rewardc::analyzer::ExprId> stack{model.reward};
    while (!stack.empty()) {
      const Node& n = model.node(stack.back());
      stack.pop_back();
      nodes.emplace_back(n.op, n.operands.size());
      stack.insert(stack.end(), n.operands.begin(), n.operands.end());
    }
    return nodes;
  };
  CHECK(shape(with_let) == shape(inline_body));
  CHECK(with_let.lets.empty());  // parametric lets are not Model lets: each use is inlined
}

TEST_CASE("parametric lets: several parameters, types from the arguments, nested uses") {
  Model model = require_model(
      "task t;\nsensor light : {red, green};\nsensor d : 0 .. 3;\naction go;\n"
      "let same(a, b) = a == b;\nlet both(p, q) = same(p, q) and same(q, p);\n"
      "reward = both(light, green) + same(d, 2);\n");
  Evaluator evaluator(model);
  CHECK(evaluator.reward(std::vector<std::int32_t>{1, 2}, 0) == 2);
  CHECK(evaluator.reward(std::vector<std::int32_t>{0, 2}, 0) == 1);
  CHECK(evaluator.reward(std::vector<std::int32_t>{0, 1}, 0) == 0);
}

TEST_CASE("an unused parametric let is a warning: it is checked only where it is used") {
  auto result = run_front_end("task t;\naction go;\nlet unused(i) = nothing[i];\nreward = 0;\n");
  REQUIRE(result.model);
  CHECK(result.diagnostics.find("test.rwd:3:5: warning: 'unused' is never used; a let with "
                                "parameters is checked only where it is used") !=
        std::string::npos);
}

TEST_CASE("an error in a parametric let's body is reported once per use, with the use") {
  auto result = run_front_end(
      "task t;\nsensor v[2] : bool;\naction go;\nlet at(k) = v[k];\n"
      "reward = at(0) + at(2) + at(3);\n");
  CHECK_FALSE(result.model);
  CHECK(result.error_count == 2);
  CHECK(result.diagnostics.find("test.rwd:5:18: note: in this use of 'at'") != std::string::npos);
  CHECK(result.diagnostics.find("test.rwd:5:26: note: in this use of 'at'") != std::string::npos);
}

TEST_CASE("parametric lets that double at each level stop at the node limit, not the memory") {
  std::string text = "task t;\nsensor s : 0 .. 3;\naction go;\nlet f0(x) = x + s;\n";
  for (int k = 1; k <= 30; ++k) {
    text += fmt::format("let f{}(x) = f{}(x) + f{}(x);\n", k, k - 1, k - 1);
  }
  text += "reward = f30(1);\n";
  auto result = run_front_end(text);
  CHECK_FALSE(result.model);
  CHECK(result.diagnostics.find("error: the uses of lets with parameters expand to more than "
                                "2000000 operations") != std::string::npos);
}

TEST_CASE("division checks see through all, any and const arrays") {
  // any(...) is 0 when every v is false: a witness, found by halving boxes.
  auto any_divisor = run_front_end(
      "task t;\nsensor v[3] : bool;\naction go;\nreward = 1 / any(i : 0 .. 2) v[i];\n");
  CHECK_FALSE(any_divisor.model);
  CHECK(any_divisor.diagnostics.find("test.rwd:4:12: error: division by zero when v[0] = false, "
                                     "v[1] = false, v[2] = false") != std::string::npos);
  // 2 - all(...) is at least 1 by intervals; the any guards the sum.
  auto guarded = run_front_end(
      "task t;\nsensor v[3] : bool;\naction go;\n"
      "reward = 1 / (2 - all(i : 0 .. 2) v[i])\n"
      "       + (if any(i : 0 .. 2) v[i] then 1 / sum(j : 0 .. 2) v[j] else 0);\n");
  INFO(guarded.diagnostics);
  CHECK(guarded.model);
  CHECK(guarded.diagnostics.empty());
  // A const array element is exact for each binder value: W[1] = 0 is a constant zero.
  auto zero_weight = run_front_end(
      "task t;\nconst W[3] = {1, 0, 2};\nsensor v[3] : bool;\naction go;\n"
      "reward = sum(i : 0 .. 2) v[i] / W[i];\n");
  CHECK_FALSE(zero_weight.model);
  CHECK(zero_weight.diagnostics.find("test.rwd:5:31: error: division by zero when i = 1") !=
        std::string::npos);
}

TEST_CASE("a static sensor depends on no slot, by an empty clause") {
  Model model = require_model(
      "task t;\nsensor x : 0 .. 3;\nsensor present[2] : bool static;\naction go;\nreward = x;\n");
  const Sensor& present = model.sensors[1];
  CHECK(present.is_static);
  CHECK_FALSE(present.latched);
  CHECK(present.has_depends);
  CHECK_FALSE(model.sensors[0].is_static);
  for (std::int32_t k = 0; k < present.slot_count; ++k) {
    CHECK(model.slots[static_cast<std::size_t>(present.first_slot + k)].depends_on.empty());
  }
}
