// The Model the resolver builds: slots, domains, dimensions, latched and depends-on, actions.
#include <catch2/catch.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/require_model.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::require_model;
using rewardc::testing::run_front_end;

namespace {

std::vector<std::string> slot_names(const Model& model, const std::vector<SlotId>& slots) {
  std::vector<std::string> names;
  for (SlotId s : slots) {
    names.push_back(model.slots[static_cast<std::size_t>(s)].name);
  }
  return names;
}

}  // namespace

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
  CHECK(slot_names(model, e2.depends_on) == std::vector<std::string>{"x", "y", "present[2]"});
}

TEST_CASE("depends on an array name means all of its elements, without duplicates") {
  Model model = require_model(
      "task t;\nsensor road[-1 .. 1] : bool depends on road, road[0];\naction go;\nreward = 0;\n");
  for (SlotId s = 0; s < 3; ++s) {
    CHECK(slot_names(model, model.slots[static_cast<std::size_t>(s)].depends_on) ==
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
