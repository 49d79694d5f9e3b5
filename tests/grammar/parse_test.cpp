// The syntax tree: its shape for each kind of declaration and the spans it carries.
#include <catch2/catch.hpp>

#include "grammar/parse.hpp"

using namespace rewardc;

namespace {

ast::Spec parse_ok(const std::string& text) {
  grammar::SourceFile file("test.rwd", text);
  grammar::Diagnostics diagnostics;
  auto spec = grammar::parse(file, diagnostics);
  INFO(grammar::format_diagnostics(file, diagnostics));
  REQUIRE(spec);
  return std::move(*spec);
}

std::string text_of(const std::string& text, ast::Span span) {
  return text.substr(span.begin, span.end - span.begin);
}

template <typename T>
const T& as(const ast::Expr& expr) {
  if constexpr (std::is_same_v<T, ast::Number>) {
    return boost::get<T>(expr);
  } else {
    return boost::get<boost::spirit::x3::forward_ast<T>>(expr).get();
  }
}

}  // namespace

TEST_CASE("every declaration kind parses, with spans on names") {
  std::string text =
      "task demo;\nconst N = 3;\nsensor s[i : N][-1 .. 1] : {a, b} depends on s, q[i];\n"
      "sensor q[N] : bool latched;\naction up, down;\nlet l = s[0][0] == a;\nreward = l;\n";
  ast::Spec spec = parse_ok(text);
  REQUIRE(spec.declarations.size() == 7);
  const auto& task = boost::get<ast::TaskDecl>(spec.declarations[0]);
  CHECK(task.name.name == "demo");
  CHECK(text_of(text, task.name.span) == "demo");
  CHECK(text_of(text, task.span) == "task demo;");
  const auto& sensor = boost::get<ast::SensorDecl>(spec.declarations[2]);
  CHECK(sensor.name.name == "s");
  REQUIRE(sensor.dimensions.size() == 2);
  REQUIRE(sensor.dimensions[0].index_name.has_value());
  CHECK(sensor.dimensions[0].index_name->name == "i");
  CHECK_FALSE(sensor.dimensions[0].last.has_value());
  CHECK_FALSE(sensor.dimensions[1].index_name.has_value());
  CHECK(sensor.dimensions[1].last.has_value());
  const auto& members = boost::get<ast::EnumDomain>(sensor.domain).members;
  REQUIRE(members.size() == 2);
  CHECK(text_of(text, members[1].span) == "b");
  CHECK_FALSE(sensor.latched.has_value());
  REQUIRE(sensor.depends_on.size() == 2);
  CHECK(sensor.depends_on[1].name.name == "q");
  CHECK(text_of(text, sensor.depends_on[1].span) == "q[i]");
  const auto& q = boost::get<ast::SensorDecl>(spec.declarations[3]);
  REQUIRE(q.latched.has_value());
  CHECK(text_of(text, q.latched->span) == "latched");
  CHECK(boost::get<ast::BoolDomain>(&q.domain) != nullptr);
  const auto& actions = boost::get<ast::ActionDecl>(spec.declarations[4]);
  REQUIRE(actions.names.size() == 2);
  CHECK(text_of(text, actions.names[1].span) == "down");
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[6]);
  CHECK(text_of(text, reward.span) == "reward = l;");
}

TEST_CASE("operators of one level form a chain; lone operands are not wrapped") {
  std::string text = "task t;\nreward = 1 + 2 * 3 - 4;\n";
  ast::Spec spec = parse_ok(text);
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[1]);
  const auto& chain = as<ast::Chain>(reward.value);
  CHECK(text_of(text, chain.span) == "1 + 2 * 3 - 4");
  REQUIRE(chain.rest.size() == 2);
  CHECK(chain.rest[0].op == ast::BinaryOp::add);
  CHECK(chain.rest[1].op == ast::BinaryOp::subtract);
  CHECK(as<ast::Number>(chain.first).text == "1");
  const auto& product = as<ast::Chain>(chain.rest[0].operand);
  CHECK(text_of(text, product.span) == "2 * 3");
}

TEST_CASE("the body of a sum is a product term") {
  std::string text = "task t;\nreward = sum(i : 0 .. 2, j : 0 .. 1) a[i] * 2 + 1;\n";
  ast::Spec spec = parse_ok(text);
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[1]);
  const auto& chain = as<ast::Chain>(reward.value);
  REQUIRE(chain.rest.size() == 1);
  const auto& sum = as<ast::Sum>(chain.first);
  REQUIRE(sum.binders.size() == 2);
  CHECK(sum.binders[1].name.name == "j");
  CHECK(text_of(text, sum.span) == "sum(i : 0 .. 2, j : 0 .. 1) a[i] * 2");
}

TEST_CASE("if with elif branches") {
  std::string text = "task t;\nreward = if a then 1 elif b then 2 elif c then 3 else 4;\n";
  ast::Spec spec = parse_ok(text);
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[1]);
  const auto& node = as<ast::If>(reward.value);
  CHECK(node.branches.size() == 3);
  CHECK(as<ast::Number>(node.otherwise).text == "4");
}

TEST_CASE("numbers: integers, decimals, exponents; ranges without spaces") {
  std::string text = "task t;\nsensor s : 0..9;\nreward = 42 + 0.5 + 1e-3 + 2E+2;\n";
  ast::Spec spec = parse_ok(text);
  const auto& sensor = boost::get<ast::SensorDecl>(spec.declarations[1]);
  const auto& range = boost::get<ast::Range>(sensor.domain);
  CHECK(as<ast::Number>(range.low).text == "0");
  CHECK(as<ast::Number>(range.high).text == "9");
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[2]);
  const auto& chain = as<ast::Chain>(reward.value);
  CHECK(as<ast::Number>(chain.rest[1].operand).text == "1e-3");
  CHECK(as<ast::Number>(chain.rest[2].operand).text == "2E+2");
}

TEST_CASE("nesting up to the limit parses") {
  std::string text =
      "task t;\nreward = " + std::string(60, '(') + "1" + std::string(60, ')') + ";\n";
  parse_ok(text);
}

TEST_CASE("only a newline ends a line comment: a lone carriage return does not") {
  // Found by fuzzing: the lexical check took the rest of this line for comment, and allowed
  // its non-ASCII character; the grammar ended the comment at '\r', and its character
  // classes asserted on the byte 0xC3.
  ast::Spec spec = parse_ok("task t; // note\rsensor s\xC3\xA9 : bool;\naction go;\nreward = 1;\n");
  CHECK(spec.declarations.size() == 3);
  grammar::SourceFile file("f.rwd", "task t;\nsensor s : bool;\r\naction go;\rreward = s;\n");
  grammar::Diagnostics diagnostics;
  CHECK(grammar::parse(file, diagnostics));
  CHECK_FALSE(diagnostics.has_errors());
}

TEST_CASE("a non-ASCII byte where a name continues is an error, not an assertion") {
  for (const char* text : {"task t\xC3\xA9;\n", "task t;\nsensor \xC3\xA9 : bool;\n",
                           "task t; action go; reward = 1\xC3\xA9;\n", "\xFF"}) {
    grammar::SourceFile file("f.rwd", text);
    grammar::Diagnostics diagnostics;
    CHECK_FALSE(grammar::parse(file, diagnostics));
    CHECK(diagnostics.has_errors());
  }
}

// ---- all / any, const arrays, parametric lets ----------------------------------------------

TEST_CASE("all and any parse like sum, with their kind") {
  std::string text =
      "task t;\nreward = all(r : 0 .. 1, c : 0 .. 2) seen[r][c] and any(i : 0 .. 3) v[i];\n";
  ast::Spec spec = parse_ok(text);
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[1]);
  const auto& chain = as<ast::Chain>(reward.value);
  const auto& all = as<ast::Sum>(chain.first);
  CHECK(all.kind == ast::SumKind::all);
  REQUIRE(all.binders.size() == 2);
  CHECK(text_of(text, all.span) == "all(r : 0 .. 1, c : 0 .. 2) seen[r][c]");
  const auto& any = as<ast::Sum>(chain.rest.front().operand);
  CHECK(any.kind == ast::SumKind::any);
  CHECK(as<ast::Sum>(boost::get<ast::RewardDecl>(parse_ok("task t;\nreward = sum(i : 0 .. 1) "
                                                          "i;\n")
                                                     .declarations[1])
                         .value)
            .kind == ast::SumKind::sum);
}

TEST_CASE("a const array declaration: name, size and elements") {
  std::string text = "task t;\nconst W[N + 1] = {1, 2 * 3, -4};\nconst K = 2;\n";
  ast::Spec spec = parse_ok(text);
  REQUIRE(spec.declarations.size() == 3);
  const auto& array = boost::get<ast::ConstArrayDecl>(spec.declarations[1]);
  CHECK(array.name.name == "W");
  CHECK(text_of(text, ast::span_of(array.size)) == "N + 1");
  REQUIRE(array.elements.size() == 3);
  CHECK(text_of(text, ast::span_of(array.elements[1])) == "2 * 3");
  CHECK(text_of(text, array.span) == "const W[N + 1] = {1, 2 * 3, -4};");
  CHECK(boost::get<ast::ConstDecl>(spec.declarations[2]).name.name == "K");
}

TEST_CASE("a parametric let and its uses: calls with arguments, still indexable names") {
  std::string text =
      "task t;\nlet near(a, b) = a == b;\nlet plain = 1;\nreward = near(x[1], 2) + w[0];\n";
  ast::Spec spec = parse_ok(text);
  const auto& let = boost::get<ast::LetDecl>(spec.declarations[1]);
  REQUIRE(let.parameters.has_value());
  REQUIRE(let.parameters->size() == 2);
  CHECK(text_of(text, (*let.parameters)[1].span) == "b");
  CHECK_FALSE(boost::get<ast::LetDecl>(spec.declarations[2]).parameters.has_value());
  const auto& reward = boost::get<ast::RewardDecl>(spec.declarations[3]);
  const auto& chain = as<ast::Chain>(reward.value);
  const auto& call = as<ast::NameRef>(chain.first);
  CHECK(call.name.name == "near");
  REQUIRE(call.arguments.has_value());
  REQUIRE(call.arguments->size() == 2);
  CHECK(text_of(text, ast::span_of((*call.arguments)[0])) == "x[1]");
  CHECK(text_of(text, call.span) == "near(x[1], 2)");
  const auto& indexed = as<ast::NameRef>(chain.rest.front().operand);
  CHECK_FALSE(indexed.arguments.has_value());
  CHECK(indexed.indices.size() == 1);
}

TEST_CASE("a static sensor: the keyword before 'latched', with its span") {
  const std::string text =
      "task t;\nsensor p[4] : bool static;\nsensor q : 0 .. 2 static;\n"
      "sensor v : bool latched;\naction go;\nreward = 0;\n";
  ast::Spec spec = parse_ok(text);
  const auto& p = boost::get<ast::SensorDecl>(spec.declarations[1]);
  REQUIRE(p.is_static.has_value());
  CHECK(text_of(text, p.is_static->span) == "static");
  CHECK_FALSE(p.latched.has_value());
  const auto& q = boost::get<ast::SensorDecl>(spec.declarations[2]);
  CHECK(q.is_static.has_value());
  const auto& v = boost::get<ast::SensorDecl>(spec.declarations[3]);
  CHECK_FALSE(v.is_static.has_value());
  CHECK(v.latched.has_value());
}
