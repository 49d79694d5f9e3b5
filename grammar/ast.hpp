// The syntax tree of a `.rwd` spec, as the parser produces it: no names resolved, no types,
// every node carrying the byte span it was parsed from so that later phases can point at it.
#pragma once

#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include <boost/optional.hpp>
#include <boost/spirit/home/x3/support/ast/variant.hpp>

#include "grammar/span.hpp"

namespace rewardc::ast {

// Base of every node the parser annotates with its span on success.
struct Located {
  Span span;
};

struct Identifier : Located {
  std::string name;
};

// The literal's text is kept so that the resolver can report out-of-range numbers where they
// are written, instead of the parser silently producing infinity.
struct Number : Located {
  std::string text;
};

struct BoolLiteral : Located {
  bool value = false;
};

// The keyword `action`: the action just taken.
struct ActionKeyword : Located {};

struct Unary;
struct Chain;
struct If;
struct Call;
struct Sum;
struct NameRef;

struct Expr : boost::spirit::x3::variant<
                  Number, BoolLiteral, ActionKeyword, boost::spirit::x3::forward_ast<NameRef>,
                  boost::spirit::x3::forward_ast<Unary>, boost::spirit::x3::forward_ast<Chain>,
                  boost::spirit::x3::forward_ast<If>, boost::spirit::x3::forward_ast<Call>,
                  boost::spirit::x3::forward_ast<Sum>> {
  using base_type::base_type;
  using base_type::operator=;
};

// A name, optionally called and indexed: a const, let, binder, enumeration member, sensor
// element or const array element; `reached(i)` (arguments present) uses a parametric let.
struct NameRef : Located {
  Identifier name;
  boost::optional<std::vector<Expr>> arguments;
  std::vector<Expr> indices;
};

enum class UnaryOp : std::uint8_t { negate, logical_not };

struct Unary : Located {
  UnaryOp op = UnaryOp::negate;
  Expr operand;
};

enum class BinaryOp : std::uint8_t {
  add,
  subtract,
  multiply,
  divide,
  equal,
  not_equal,
  less,
  less_equal,
  greater,
  greater_equal,
  logical_and,
  logical_or,
};

struct Operation : Located {
  BinaryOp op = BinaryOp::add;
  Expr operand;
};

// `first op1 operand1 op2 operand2 ...`, all operators of one precedence level, left to
// right; the resolver folds it left-associatively. Never empty: a lone operand is not
// wrapped in a Chain.
struct Chain : Located {
  Expr first;
  std::vector<Operation> rest;
};

struct Branch : Located {
  Expr condition;
  Expr value;
};

// `if c1 then v1 elif c2 then v2 ... else e`: branches in order, then the else value.
struct If : Located {
  std::vector<Branch> branches;
  Expr otherwise;
};

// prev(e): e on the previous observation; became(b): b and not prev(b).
enum class Function : std::uint8_t { min, max, abs, prev, became };

struct Call : Located {
  Function function = Function::min;
  std::vector<Expr> arguments;
};

struct Range : Located {
  Expr low;
  Expr high;
};

struct Binder : Located {
  Identifier name;
  Range range;
};

// `sum` adds its body's values; `all` and `any` combine bool bodies with and / or.
enum class SumKind : std::uint8_t { sum, all, any };

struct Sum : Located {
  SumKind kind = SumKind::sum;
  std::vector<Binder> binders;
  Expr body;
};

// ---- Declarations ----------------------------------------------------------------------

struct TaskDecl : Located {
  Identifier name;
};

struct ConstDecl : Located {
  Identifier name;
  Expr value;
};

// `const W[SIZE] = {e0, e1, ...};`: a constant array of numbers.
struct ConstArrayDecl : Located {
  Identifier name;
  Expr size;
  std::vector<Expr> elements;
};

// `[EXPR]` is a count (indices 0 .. EXPR-1), `[LO .. HI]` an inclusive range; either may
// name its index (`[i : 10]`).
struct Dimension : Located {
  boost::optional<Identifier> index_name;
  Expr first;
  boost::optional<Expr> last;
};

struct BoolDomain : Located {};

// A keyword that only marks something, kept for its location.
struct Keyword : Located {};

struct EnumDomain : Located {
  std::vector<Identifier> members;
};

struct Domain : boost::spirit::x3::variant<BoolDomain, Range, EnumDomain> {
  using base_type::base_type;
  using base_type::operator=;
};

struct SensorDecl : Located {
  Identifier name;
  std::vector<Dimension> dimensions;
  Domain domain;
  boost::optional<Keyword> is_static;  // `static`: constant within an episode
  boost::optional<Keyword> latched;
  // Empty when the declaration has no `depends on` clause (the clause names at least one).
  std::vector<NameRef> depends_on;
};

struct ActionDecl : Located {
  std::vector<Identifier> names;
};

// `let NAME = EXPR;`, or with parameters `let NAME(a, b) = EXPR;` (a macro: resolved at each
// use with the parameters bound to the arguments).
struct LetDecl : Located {
  Identifier name;
  boost::optional<std::vector<Identifier>> parameters;
  Expr value;
};

struct RewardDecl : Located {
  Expr value;
};

// `terminates when EXPR;` (the episode ends on the transition that reaches a state where the
// condition holds) or `terminates never;` (only a step cap cuts it). The grammar takes either
// part as optional; the resolver asks for exactly one.
struct TerminationDecl : Located {
  boost::optional<Keyword> never;
  boost::optional<Expr> condition;
};

struct Declaration : boost::spirit::x3::variant<TaskDecl, ConstDecl, ConstArrayDecl, SensorDecl,
                                                ActionDecl, LetDecl, RewardDecl, TerminationDecl> {
  using base_type::base_type;
  using base_type::operator=;
};

struct Spec {
  std::vector<Declaration> declarations;
};

// The span of whatever node an expression holds.
inline Span span_of(const Expr& expr) {
  return boost::apply_visitor(
      [](const auto& node) -> Span {
        using T = std::decay_t<decltype(node)>;
        if constexpr (std::is_base_of_v<Located, T>) {
          return node.span;
        } else {
          return node.get().span;
        }
      },
      expr);
}

}  // namespace rewardc::ast
