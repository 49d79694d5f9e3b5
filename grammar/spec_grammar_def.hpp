// The definition of the `.rwd` grammar (see docs/language.md). Included by exactly one
// translation unit, spec_grammar.cpp, which instantiates it.
#pragma once

#include <boost/fusion/include/adapt_struct.hpp>
#include <boost/spirit/home/x3.hpp>

#include "grammar/ast.hpp"
#include "grammar/spec_grammar.hpp"

BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::NameRef, name, arguments, indices)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Unary, op, operand)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Operation, op, operand)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Chain, first, rest)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Branch, condition, value)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::If, branches, otherwise)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Call, function, arguments)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Range, low, high)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Binder, name, range)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Sum, kind, binders, body)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::ConstDecl, name, value)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::ConstArrayDecl, name, size, elements)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::Dimension, index_name, first, last)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::SensorDecl, name, dimensions, domain, is_static, latched,
                          depends_on)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::LetDecl, name, parameters, value)
BOOST_FUSION_ADAPT_STRUCT(rewardc::ast::TerminationDecl, never, condition)

namespace rewardc::grammar::x3_rules {

// ---- Parser building blocks ------------------------------------------------------------

// `expect(p, "';'")`: p must match here; otherwise parsing stops with "expected ';'".
// Unlike X3's `>`, the message is ours, so it reads as a sentence to the user.
template <typename Subject>
struct ExpectDirective : x3::unary_parser<Subject, ExpectDirective<Subject>> {
  using base_type = x3::unary_parser<Subject, ExpectDirective<Subject>>;
  static bool const is_pass_through_unary = true;
  static bool const handles_container = Subject::handles_container;

  constexpr ExpectDirective(Subject const& subject, const char* what, bool name = false)
      : base_type(subject), what(what), name(name) {}

  template <typename It, typename Context, typename RContext, typename Attribute>
  bool parse(It& first, It const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    if (this->subject.parse(first, last, context, rcontext, attr)) {
      return true;
    }
    It where = first;
    x3::skip_over(where, last, context);
    throw SyntaxError{where, what, false, name};
  }

  const char* what;
  bool name;
};

template <typename Subject>
constexpr auto expect(Subject const& subject, const char* what) {
  return ExpectDirective<typename x3::extension::as_parser<Subject>::value_type>(
      x3::as_parser(subject), what);
}

// `expect_name(identifier, "the sensor's name")`: as expect, and where a keyword stands in
// the name's place the message says that keywords are reserved.
template <typename Subject>
constexpr auto expect_name(Subject const& subject, const char* what) {
  return ExpectDirective<typename x3::extension::as_parser<Subject>::value_type>(
      x3::as_parser(subject), what, true);
}

// Counts nesting so that pathological input (10^5 parentheses) is an error, not a stack
// overflow.
template <typename Subject>
struct DepthGuard : x3::unary_parser<Subject, DepthGuard<Subject>> {
  using base_type = x3::unary_parser<Subject, DepthGuard<Subject>>;
  static bool const is_pass_through_unary = true;
  static bool const handles_container = Subject::handles_container;

  constexpr explicit DepthGuard(Subject const& subject) : base_type(subject) {}

  template <typename It, typename Context, typename RContext, typename Attribute>
  bool parse(It& first, It const& last, Context const& context, RContext& rcontext,
             Attribute& attr) const {
    ParseState& state = x3::get<state_tag>(context);
    if (state.depth >= max_nesting_depth) {
      It where = first;
      x3::skip_over(where, last, context);
      throw NestingTooDeep{where};
    }
    ++state.depth;
    struct Restore {
      ParseState& state;
      ~Restore() { --state.depth; }
    } restore{state};
    return this->subject.parse(first, last, context, rcontext, attr);
  }
};

struct DepthGen {
  template <typename Subject>
  constexpr auto operator[](Subject const& subject) const {
    return DepthGuard<typename x3::extension::as_parser<Subject>::value_type>(
        x3::as_parser(subject));
  }
};
inline constexpr DepthGen nested{};

// Fails the parse with a fixed message where a construct is recognised but not allowed.
struct Refuse : x3::parser<Refuse> {
  using attribute_type = x3::unused_type;
  static bool const has_attribute = false;

  constexpr explicit Refuse(const char* message) : message(message) {}

  template <typename It, typename Context, typename RContext, typename Attribute>
  bool parse(It& first, It const& last, Context const& context, RContext&, Attribute&) const {
    It where = first;
    x3::skip_over(where, last, context);
    throw SyntaxError{where, message, true};
  }

  const char* message;
};

// Sets a node's span once its rule has matched. X3 calls this after skipping leading
// whitespace, so the span starts at the node's first token.
struct Annotate {
  template <typename It, typename Attribute, typename Context>
  void on_success(It const& first, It const& last, Attribute& attr, Context const& context) const {
    if constexpr (std::is_base_of_v<ast::Located, Attribute>) {
      const ParseState& state = x3::get<state_tag>(context);
      attr.span = {static_cast<std::uint32_t>(first - state.begin),
                   static_cast<std::uint32_t>(last - state.begin)};
    }
  }
};

inline const auto word_char = x3::char_("a-zA-Z0-9_");
inline const auto digit = x3::char_("0-9");

// A keyword matches only as a whole word: `if` in `iffy` is not the keyword.
inline auto kw(const char* word) {
  return x3::lexeme[x3::lit(word) >> !word_char];
}

inline const auto keyword =
    x3::lexeme[(x3::lit("task") | "const" | "sensor" | "action" | "let" | "reward" | "bool" |
                "static" | "latched" | "depends" | "on" | "if" | "then" | "elif" | "else" | "sum" |
                "and" | "or" | "not" | "true" | "false" | "min" | "max" | "abs" | "all" | "any" |
                "terminates" | "prev" | "became") >>
               !word_char];

// X3 neither propagates attributes nor calls on_success with them in a rule whose right-hand
// side has a semantic action. So each such rule X is `X_action`, and X = X_action is a plain
// rule that gets its span like every other.
template <auto Member>
inline constexpr auto set_member =
    [](auto& ctx) { x3::_val(ctx).*Member = std::move(x3::_attr(ctx)); };

inline constexpr auto set_name = [](auto& ctx) {
  auto const& range = x3::_attr(ctx);
  x3::_val(ctx).name.assign(range.begin(), range.end());
};

inline constexpr auto set_text = [](auto& ctx) {
  auto const& range = x3::_attr(ctx);
  x3::_val(ctx).text.assign(range.begin(), range.end());
};

inline constexpr auto nothing = [](auto&) {};

// One precedence level: a lone operand stays itself, operators make a Chain.
inline constexpr auto build_chain = [](auto& ctx) {
  auto& attr = x3::_attr(ctx);
  ast::Expr& first = boost::fusion::at_c<0>(attr);
  std::vector<ast::Operation>& rest = boost::fusion::at_c<1>(attr);
  if (rest.empty()) {
    x3::_val(ctx) = std::move(first);
    return;
  }
  ast::Chain chain;
  chain.span = {ast::span_of(first).begin, rest.back().span.end};
  chain.first = std::move(first);
  chain.rest = std::move(rest);
  x3::_val(ctx) = std::move(chain);
};

// ---- Rules ----------------------------------------------------------------------------

// Widens the span of a parenthesized expression's node over its parentheses, so that a term
// quoted from its span reads as written: `20 * (a and b)`, not `20 * (a and b`. The resolver
// joins operand spans into a chain's, so the parentheses must be in the operand's own span.
struct WidenOverParentheses {
  template <typename It, typename Context>
  void on_success(It const& first, It const& last, ast::Expr& attr, Context const& context) const {
    const ParseState& state = x3::get<state_tag>(context);
    ast::Span span{static_cast<std::uint32_t>(first - state.begin),
                   static_cast<std::uint32_t>(last - state.begin)};
    boost::apply_visitor(
        [&](auto& node) {
          using T = std::decay_t<decltype(node)>;
          if constexpr (std::is_base_of_v<ast::Located, T>) {
            node.span = span;
          } else {
            node.get().span = span;
          }
        },
        attr);
  }
};

// Rule tags derive from Annotate so that every node gets its span.
struct identifier_class : Annotate {};
struct number_class : Annotate {};
struct bool_literal_class : Annotate {};
struct action_keyword_class : Annotate {};
struct name_ref_class : Annotate {};
struct negation_class : Annotate {};
struct negation_operation_class : Annotate {};
struct multiplicative_class : Annotate {};
struct multiplicative_operation_class : Annotate {};
struct additive_class : Annotate {};
struct additive_operation_class : Annotate {};
struct comparison_class : Annotate {};
struct comparison_operation_class : Annotate {};
struct not_class : Annotate {};
struct and_class : Annotate {};
struct and_operation_class : Annotate {};
struct or_class : Annotate {};
struct or_operation_class : Annotate {};
struct if_branch_class : Annotate {};
struct elif_branch_class : Annotate {};
struct if_class : Annotate {};
struct if_branches_class : Annotate {};
struct arithmetic_class : Annotate {};
struct call_class : Annotate {};
struct range_class : Annotate {};
struct binder_class : Annotate {};
struct sum_class : Annotate {};
struct primary_class : Annotate {};
struct parenthesized_class : WidenOverParentheses {};
struct unary_class : Annotate {};
struct not_level_class : Annotate {};
struct expression_class : Annotate {};
struct task_class : Annotate {};
struct const_class : Annotate {};
struct const_array_class : Annotate {};
struct dimension_class : Annotate {};
struct bool_domain_class : Annotate {};
struct enum_domain_class : Annotate {};
struct domain_class : Annotate {};
struct sensor_class : Annotate {};
struct action_class : Annotate {};
struct let_class : Annotate {};
struct reward_class : Annotate {};
struct declaration_class : Annotate {};
struct latched_class : Annotate {};
struct static_class : Annotate {};

const x3::rule<identifier_class, ast::Identifier> identifier = "name";
const x3::rule<number_class, ast::Number> number = "number";
const x3::rule<bool_literal_class, ast::BoolLiteral> bool_literal = "bool literal";
const x3::rule<action_keyword_class, ast::ActionKeyword> action_keyword = "action";
const x3::rule<name_ref_class, ast::NameRef> name_ref = "name";
// Rules of their own, so that X3 moves each list into its optional attribute whole.
struct arguments_class {};
const x3::rule<arguments_class, std::vector<ast::Expr>> arguments = "arguments";
struct parameters_class {};
const x3::rule<parameters_class, std::vector<ast::Identifier>> parameters = "parameters";
const x3::rule<negation_class, ast::Unary> negation = "negation";
const x3::rule<negation_operation_class, ast::Unary> logical_not = "not";
const x3::rule<multiplicative_class, ast::Expr> multiplicative = "product";
const x3::rule<multiplicative_operation_class, ast::Operation> multiplicative_operation = "product";
const x3::rule<additive_class, ast::Expr> additive = "sum";
const x3::rule<additive_operation_class, ast::Operation> additive_operation = "sum";
const x3::rule<comparison_class, ast::Expr> comparison = "comparison";
const x3::rule<comparison_operation_class, ast::Operation> comparison_operation = "comparison";
const x3::rule<and_class, ast::Expr> conjunction = "and";
const x3::rule<and_operation_class, ast::Operation> and_operation = "and";
const x3::rule<or_class, ast::Expr> disjunction = "or";
const x3::rule<or_operation_class, ast::Operation> or_operation = "or";
const x3::rule<if_branch_class, ast::Branch> if_branch = "if";
const x3::rule<elif_branch_class, ast::Branch> elif_branch = "elif";
const x3::rule<if_class, ast::If> if_expression = "if";
const x3::rule<if_branches_class, std::vector<ast::Branch>> if_branches = "if";
const x3::rule<arithmetic_class, ast::Expr> arithmetic = "arithmetic";
const x3::rule<call_class, ast::Call> call = "call";
const x3::rule<range_class, ast::Range> range = "range";
const x3::rule<binder_class, ast::Binder> binder = "binder";
const x3::rule<sum_class, ast::Sum> sum = "sum";
const x3::rule<primary_class, ast::Expr> primary = "operand";
const x3::rule<parenthesized_class, ast::Expr> parenthesized = "operand";
const x3::rule<unary_class, ast::Expr> unary = "operand";
const x3::rule<not_level_class, ast::Expr> not_level = "operand";
const x3::rule<expression_class, ast::Expr> expression = "expression";
const x3::rule<task_class, ast::TaskDecl> task_declaration = "task declaration";
const x3::rule<const_class, ast::ConstDecl> const_declaration = "const declaration";
const x3::rule<const_array_class, ast::ConstArrayDecl> const_array_declaration =
    "const array declaration";
const x3::rule<dimension_class, ast::Dimension> dimension = "dimension";
const x3::rule<bool_domain_class, ast::BoolDomain> bool_domain = "bool";
const x3::rule<enum_domain_class, ast::EnumDomain> enum_domain = "enumeration";
const x3::rule<domain_class, ast::Domain> domain = "domain";
const x3::rule<sensor_class, ast::SensorDecl> sensor_declaration = "sensor declaration";
const x3::rule<action_class, ast::ActionDecl> action_declaration = "action declaration";
const x3::rule<let_class, ast::LetDecl> let_declaration = "let declaration";
const x3::rule<reward_class, ast::RewardDecl> reward_declaration = "reward declaration";
const x3::rule<declaration_class, ast::Declaration> declaration = "declaration";
struct termination_class : Annotate {};
const x3::rule<termination_class, ast::TerminationDecl> termination_declaration =
    "termination declaration";
struct never_class : Annotate {};
const x3::rule<never_class, ast::Keyword> never_keyword = "never";
struct never_keyword_action_class {};
const x3::rule<never_keyword_action_class, ast::Keyword> never_keyword_action = "never keyword";
const x3::rule<latched_class, ast::Keyword> latched_keyword = "latched";
const x3::rule<static_class, ast::Keyword> static_keyword = "static";
struct identifier_action_class {};
const x3::rule<identifier_action_class, ast::Identifier> identifier_action = "identifier";
struct number_action_class {};
const x3::rule<number_action_class, ast::Number> number_action = "number";
struct bool_literal_action_class {};
const x3::rule<bool_literal_action_class, ast::BoolLiteral> bool_literal_action = "bool literal";
struct action_keyword_action_class {};
const x3::rule<action_keyword_action_class, ast::ActionKeyword> action_keyword_action =
    "action keyword";
struct task_declaration_action_class {};
const x3::rule<task_declaration_action_class, ast::TaskDecl> task_declaration_action =
    "task declaration";
struct bool_domain_action_class {};
const x3::rule<bool_domain_action_class, ast::BoolDomain> bool_domain_action = "bool domain";
struct enum_domain_action_class {};
const x3::rule<enum_domain_action_class, ast::EnumDomain> enum_domain_action = "enum domain";
struct action_declaration_action_class {};
const x3::rule<action_declaration_action_class, ast::ActionDecl> action_declaration_action =
    "action declaration";
struct reward_declaration_action_class {};
const x3::rule<reward_declaration_action_class, ast::RewardDecl> reward_declaration_action =
    "reward declaration";
struct latched_keyword_action_class {};
const x3::rule<latched_keyword_action_class, ast::Keyword> latched_keyword_action =
    "latched keyword";
struct static_keyword_action_class {};
const x3::rule<static_keyword_action_class, ast::Keyword> static_keyword_action = "static keyword";
const spec_type spec_rule = "spec";

// ---- Spanned wrappers of the rules with actions

const auto identifier_def = identifier_action;
const auto number_def = number_action;
const auto bool_literal_def = bool_literal_action;
const auto action_keyword_def = action_keyword_action;
const auto task_declaration_def = task_declaration_action;
const auto bool_domain_def = bool_domain_action;
const auto enum_domain_def = enum_domain_action;
const auto action_declaration_def = action_declaration_action;
const auto reward_declaration_def = reward_declaration_action;
const auto latched_keyword_def = latched_keyword_action;
const auto static_keyword_def = static_keyword_action;

// ---- Lexemes

const auto identifier_action_def =
    x3::raw[x3::lexeme[!keyword >> x3::char_("a-zA-Z_") >> *word_char]][set_name];

const auto number_action_def =
    x3::raw[x3::lexeme[+digit >> -('.' >> +digit) >>
                       -(x3::char_("eE") >> -x3::char_("+-") >> +digit)]][set_text];

const auto bool_literal_action_def = kw("true")[([](auto& ctx) { x3::_val(ctx).value = true; })] |
                                     kw("false")[([](auto& ctx) { x3::_val(ctx).value = false; })];

const auto action_keyword_action_def = kw("action")[nothing];

// ---- Expressions, loosest binding last

// `name(args)` is a use of a parametric let; min, max, abs, prev and became are keywords,
// parsed by `call`.
const auto name_ref_def = identifier >> -arguments >>
                          *('[' >> expect(expression, "an index expression") >> expect(']', "']'"));

const auto arguments_def = '(' >> (expect(expression, "an argument") % ',') >>
                           expect(')', "')' or ',' in the argument list");

const auto parameters_def = '(' >> (expect_name(identifier, "a parameter name") % ',') >>
                            expect(')', "')' or ',' in the parameter list");

const auto function_name = kw("min") >> x3::attr(ast::Function::min) |
                           kw("max") >> x3::attr(ast::Function::max) |
                           kw("abs") >> x3::attr(ast::Function::abs) |
                           kw("prev") >> x3::attr(ast::Function::prev) |
                           kw("became") >> x3::attr(ast::Function::became);

const auto call_def = function_name >> expect('(', "'(' after the function name") >>
                      (expect(expression, "an argument") % ',') >>
                      expect(')', "')' or ',' in the argument list");

const auto range_def = additive >> expect("..", "'..' in the range") >>
                       expect(additive, "the end of the range");

const auto binder_def = identifier >> expect(':', "':' after the binder's name") >>
                        expect(range, "a range");

const auto sum_kind = kw("sum") >> x3::attr(ast::SumKind::sum) |
                      kw("all") >> x3::attr(ast::SumKind::all) |
                      kw("any") >> x3::attr(ast::SumKind::any);

const auto sum_def = sum_kind >> expect('(', "'(' after 'sum', 'all' or 'any'") >>
                     (expect_name(binder, "a binder such as 'i : 0 .. N-1'") % ',') >>
                     expect(')', "')' or ',' after the binders") >>
                     expect(nested[multiplicative], "the body of the sum");

const auto primary_def =
    number | bool_literal | action_keyword | call | nested[sum] | name_ref | parenthesized |
    (&kw("if") >> Refuse("an 'if' inside a larger expression must be in parentheses"));

const auto parenthesized_def = '(' >> expect(expression, "an expression") >> expect(')', "')'");

const auto negation_def = '-' >> x3::attr(ast::UnaryOp::negate) >> expect(unary, "an operand");
const auto unary_def = nested[negation] | primary;

const auto multiplicative_operation_def = (x3::lit('*') >> x3::attr(ast::BinaryOp::multiply) |
                                           x3::lit('/') >> x3::attr(ast::BinaryOp::divide)) >>
                                          expect(unary, "an operand");
const auto multiplicative_def = (unary >> *multiplicative_operation)[build_chain];

const auto additive_operation_def = (x3::lit('+') >> x3::attr(ast::BinaryOp::add) |
                                     x3::lit('-') >> x3::attr(ast::BinaryOp::subtract)) >>
                                    expect(multiplicative, "an operand");
const auto additive_def = (multiplicative >> *additive_operation)[build_chain];
const auto arithmetic_def = additive;

const auto comparison_operator = x3::lit("==") >> x3::attr(ast::BinaryOp::equal) |
                                 x3::lit("!=") >> x3::attr(ast::BinaryOp::not_equal) |
                                 x3::lit("<=") >> x3::attr(ast::BinaryOp::less_equal) |
                                 x3::lit(">=") >> x3::attr(ast::BinaryOp::greater_equal) |
                                 x3::lit('<') >> x3::attr(ast::BinaryOp::less) |
                                 x3::lit('>') >> x3::attr(ast::BinaryOp::greater);

const auto comparison_operator_ahead = x3::lit("==") | "!=" | "<=" | ">=" | '<' | '>';

const auto comparison_operation_def = comparison_operator >>
                                      expect(additive, "an operand after the comparison");

const auto comparison_def =
    (additive >> x3::repeat(0, 1)[comparison_operation] >>
     ((!comparison_operator_ahead) |
      Refuse("comparisons do not chain; combine them with 'and'")))[build_chain];

const auto logical_not_def = kw("not") >> x3::attr(ast::UnaryOp::logical_not) >>
                             expect(not_level, "an operand of 'not'");
const auto not_level_def = nested[logical_not] | comparison;

const auto and_operation_def = kw("and") >> x3::attr(ast::BinaryOp::logical_and) >>
                               expect(not_level, "an operand of 'and'");
const auto conjunction_def = (not_level >> *and_operation)[build_chain];

const auto or_operation_def = kw("or") >> x3::attr(ast::BinaryOp::logical_or) >>
                              expect(conjunction, "an operand of 'or'");
const auto disjunction_def = (conjunction >> *or_operation)[build_chain];

const auto if_branch_def = kw("if") >> expect(expression, "a condition after 'if'") >>
                           expect(kw("then"), "'then'") >>
                           expect(expression, "a value after 'then'");
const auto elif_branch_def = kw("elif") >> expect(expression, "a condition after 'elif'") >>
                             expect(kw("then"), "'then'") >>
                             expect(expression, "a value after 'then'");
const auto if_branches_def = if_branch >> *elif_branch;
const auto if_expression_def = if_branches >>
                               expect(kw("else"), "'elif' or 'else': every 'if' needs an 'else'") >>
                               expect(expression, "a value after 'else'");

const auto expression_def = nested[if_expression | disjunction];

// ---- Declarations

const auto task_declaration_action_def =
    (kw("task") >> expect_name(identifier, "the task's name") >>
     expect(';', "';' after the task name"))[set_member<&ast::TaskDecl::name>];

const auto const_declaration_def = kw("const") >> expect_name(identifier, "the constant's name") >>
                                   expect('=', "'=' after the constant's name") >>
                                   expect(expression, "the constant's value") >>
                                   expect(';', "';' at the end of the const declaration");

// `const W[4] = {1, 2, 3, 4};`; only a const whose name is followed by '[' comes here.
const auto const_array_declaration_def = kw("const") >> identifier >> '[' >>
                                         expect(expression, "the array's size") >>
                                         expect(']', "']' after the array's size") >>
                                         expect('=', "'=' after the array's size") >>
                                         expect('{', "'{' and the array's elements") >>
                                         (expect(expression, "an element") % ',') >>
                                         expect('}', "'}' or ',' in the array's elements") >>
                                         expect(';', "';' at the end of the const declaration");

// The lookahead keeps a failed `name :` attempt from leaving the name in the attribute.
const auto dimension_def = '[' >> -(&(identifier >> ':') >> identifier >> ':') >>
                           expect(arithmetic, "a dimension size") >>
                           -(".." >> expect(arithmetic, "the end of the index range")) >>
                           expect(']', "']' or '..' in the dimension");

const auto bool_domain_action_def = kw("bool")[nothing];
const auto latched_keyword_action_def = kw("latched")[nothing];
const auto static_keyword_action_def = kw("static")[nothing];
const auto never_keyword_action_def = kw("never")[nothing];
const auto never_keyword_def = never_keyword_action;

const auto enum_domain_action_def =
    ('{' >> (expect_name(identifier, "an enumeration member") % ',') >>
     expect('}', "'}' or ',' in the enumeration"))[set_member<&ast::EnumDomain::members>];

// Only what continues with '..' is taken for a range, so that `int` is reported as a bad domain
// rather than as a range lacking its '..'.
const auto domain_def = bool_domain | enum_domain | (&(additive >> "..") >> range);

const auto sensor_declaration_def =
    kw("sensor") >> expect_name(identifier, "the sensor's name") >> *dimension >>
    expect(':', "':' and the sensor's domain") >>
    expect(domain, "a domain: 'bool', a range 'LO .. HI' or an enumeration '{a, b}'") >>
    -static_keyword >> -latched_keyword >>
    -(kw("depends") >> expect(kw("on"), "'on' after 'depends'") >>
      (expect_name(name_ref, "a sensor name") % ',')) >>
    expect(';', "';' at the end of the sensor declaration");

const auto action_declaration_action_def =
    (kw("action") >> (expect_name(identifier, "an action name") % ',') >>
     expect(';', "';' or ',' in the action declaration"))[set_member<&ast::ActionDecl::names>];

const auto let_declaration_def = kw("let") >> expect_name(identifier, "the name being defined") >>
                                 -parameters >> expect('=', "'=' after the let's name") >>
                                 expect(expression, "the let's value") >>
                                 expect(';', "';' at the end of the let declaration");

const auto reward_declaration_action_def =
    (kw("reward") >> expect('=', "'=' after 'reward'") >>
     expect(expression, "the reward expression") >>
     expect(';', "';' at the end of the reward declaration"))[set_member<&ast::RewardDecl::value>];

// `when` and `never` are words only here, not reserved.
const auto termination_declaration_def =
    kw("terminates") >> -never_keyword >>
    -(kw("when") >> expect(expression, "the condition after 'when'")) >>
    expect(';', "'when' and a condition, 'never', or ';' in the termination declaration");

const auto declaration_def = task_declaration |
                             (&(kw("const") >> identifier >> '[') >> const_array_declaration) |
                             const_declaration | sensor_declaration | action_declaration |
                             let_declaration | reward_declaration | termination_declaration;

const auto spec_rule_def = *declaration >> expect(x3::eoi, declaration_expected);

BOOST_SPIRIT_DEFINE(identifier, number, bool_literal, action_keyword, name_ref, arguments,
                    parameters, negation, logical_not, multiplicative, multiplicative_operation,
                    additive, additive_operation, comparison, comparison_operation, conjunction,
                    and_operation, disjunction, or_operation, if_branch, elif_branch, if_expression,
                    if_branches, arithmetic, call, range, binder, sum, primary, parenthesized,
                    unary, not_level, expression, task_declaration, const_declaration,
                    const_array_declaration, dimension, bool_domain, enum_domain, domain,
                    sensor_declaration, action_declaration, let_declaration, reward_declaration,
                    declaration, latched_keyword, static_keyword, identifier_action, number_action,
                    bool_literal_action, action_keyword_action, task_declaration_action,
                    bool_domain_action, enum_domain_action, action_declaration_action,
                    reward_declaration_action, latched_keyword_action, static_keyword_action,
                    termination_declaration, never_keyword, never_keyword_action)

// The public rule is a distinct object so that the header can declare it.
BOOST_SPIRIT_DEFINE(spec_rule)

}  // namespace rewardc::grammar::x3_rules
