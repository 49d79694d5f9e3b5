// The compound expressions (arithmetic, logic, comparisons, if, min/max/abs, sums) and the
// operand types each accepts, so that a mistyped spec is refused with a precise message.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

namespace {

Span join(Span a, Span b) {
  return {std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

const char* op_text(ast::BinaryOp op) {
  switch (op) {
    case ast::BinaryOp::add:
      return "+";
    case ast::BinaryOp::subtract:
      return "-";
    case ast::BinaryOp::multiply:
      return "*";
    case ast::BinaryOp::divide:
      return "/";
    case ast::BinaryOp::equal:
      return "==";
    case ast::BinaryOp::not_equal:
      return "!=";
    case ast::BinaryOp::less:
      return "<";
    case ast::BinaryOp::less_equal:
      return "<=";
    case ast::BinaryOp::greater:
      return ">";
    case ast::BinaryOp::greater_equal:
      return ">=";
    case ast::BinaryOp::logical_and:
      return "and";
    case ast::BinaryOp::logical_or:
      return "or";
  }
  return "?";
}

Op ir_op(ast::BinaryOp op) {
  switch (op) {
    case ast::BinaryOp::add:
      return Op::add;
    case ast::BinaryOp::subtract:
      return Op::subtract;
    case ast::BinaryOp::multiply:
      return Op::multiply;
    case ast::BinaryOp::divide:
      return Op::divide;
    case ast::BinaryOp::equal:
      return Op::equal;
    case ast::BinaryOp::not_equal:
      return Op::not_equal;
    case ast::BinaryOp::less:
      return Op::less;
    case ast::BinaryOp::less_equal:
      return Op::less_equal;
    case ast::BinaryOp::greater:
      return Op::greater;
    case ast::BinaryOp::greater_equal:
      return Op::greater_equal;
    case ast::BinaryOp::logical_and:
      return Op::logical_and;
    case ast::BinaryOp::logical_or:
      return Op::logical_or;
  }
  return Op::add;
}

}  // namespace

ExprId Resolver::resolve_chain(const ast::Chain& chain, Place place) {
  const ast::BinaryOp first_op = chain.rest.front().op;
  const bool comparison =
      first_op >= ast::BinaryOp::equal && first_op <= ast::BinaryOp::greater_equal;
  if (comparison) {
    // The grammar allows one comparison per chain.
    return resolve_comparison(chain.first, first_op, chain.rest.front().operand, chain.span, place);
  }
  ExprId left = resolve(chain.first, place);
  Span left_span = span_of(chain.first);
  for (const ast::Operation& operation : chain.rest) {
    ExprId right = resolve(operation.operand, place);
    Span right_span = span_of(operation.operand);
    // The last operation is the whole chain, whose span includes the parentheses around it.
    Span span = &operation == &chain.rest.back() ? chain.span : join(left_span, right_span);
    left = (left == no_expr || right == no_expr)
               ? no_expr
               : resolve_binary(operation.op, span, left, right, left_span, right_span);
    if (left != no_expr && operation.op == ast::BinaryOp::divide) {
      // The division check points here, not at the divisor's own span (a let's, elsewhere).
      division_spans_.emplace(left, Span{operation.span.begin, right_span.end});
    }
    left_span = join(left_span, right_span);
  }
  return left;
}

ExprId Resolver::resolve_binary(ast::BinaryOp op, Span span, ExprId left, ExprId right,
                                Span left_span, Span right_span) {
  Type lt = type_of(left);
  Type rt = type_of(right);
  if (op == ast::BinaryOp::logical_and || op == ast::BinaryOp::logical_or) {
    bool ok = true;
    for (auto [type, where] : {std::pair{lt, left_span}, std::pair{rt, right_span}}) {
      if (type.kind != TypeKind::boolean) {
        diagnostics_.error(where, fmt::format("'{}' needs bool operands, not {}", op_text(op),
                                              model_.type_name(type)));
        ok = false;
      }
    }
    if (!ok) {
      return no_expr;
    }
    return add(Node{ir_op(op), {TypeKind::boolean}, span, 0, -1, {left, right}});
  }
  bool ok = true;
  for (auto [type, where] : {std::pair{lt, left_span}, std::pair{rt, right_span}}) {
    if (!is_numeric(type)) {
      diagnostics_.error(where, type.kind == TypeKind::enumeration
                                    ? fmt::format("no arithmetic on enumeration values: '{}' needs "
                                                  "numbers, not {}",
                                                  op_text(op), model_.type_name(type))
                                    : fmt::format("'{}' needs numbers, not {}", op_text(op),
                                                  model_.type_name(type)));
      ok = false;
    }
  }
  if (!ok) {
    return no_expr;
  }
  return add(Node{ir_op(op), {TypeKind::number}, span, 0, -1, {left, right}});
}

ExprId Resolver::resolve_comparison(const ast::Expr& left_expr, ast::BinaryOp op,
                                    const ast::Expr& right_expr, Span span, Place place) {
  ExprId left = no_expr;
  ExprId right = no_expr;
  // A bare member or action name takes its meaning from the other operand.
  if (is_contextual(left_expr) && !is_contextual(right_expr)) {
    right = resolve(right_expr, place);
    if (right == no_expr) {
      return no_expr;
    }
    left = resolve(left_expr, place, type_of(right));
  } else {
    left = resolve(left_expr, place);
    if (left == no_expr) {
      return no_expr;
    }
    right = resolve(right_expr, place, type_of(left));
  }
  if (left == no_expr || right == no_expr) {
    return no_expr;
  }
  Type lt = type_of(left);
  Type rt = type_of(right);
  bool ok = (is_numeric(lt) && is_numeric(rt)) || lt == rt;
  if (!ok && (lt.kind == TypeKind::action || rt.kind == TypeKind::action)) {
    Type other = lt.kind == TypeKind::action ? rt : lt;
    diagnostics_.error(
        span,
        fmt::format("'action' compares only with action names, as in 'action == {}', not "
                    "with {} {}",
                    model_.actions.empty() ? "stay" : model_.actions.front().name,
                    other.kind == TypeKind::enumeration ? "an" : "a", model_.type_name(other)));
    return no_expr;
  }
  if (!ok && lt.kind == TypeKind::enumeration && rt.kind == TypeKind::enumeration &&
      (op == ast::BinaryOp::equal || op == ast::BinaryOp::not_equal)) {
    return compare_enumerations(op, span, left, right);
  }
  if (!ok && lt.kind == TypeKind::enumeration && rt.kind == TypeKind::enumeration) {
    diagnostics_.error(span, fmt::format("cannot order {} against {}: different enumerations "
                                         "compare only with '==' and '!=', by member name",
                                         model_.type_name(lt), model_.type_name(rt)));
    return no_expr;
  }
  if (!ok) {
    diagnostics_.error(
        span, fmt::format("cannot compare {} with {}", model_.type_name(lt), model_.type_name(rt)));
    return no_expr;
  }
  if (lt.kind == TypeKind::action && op != ast::BinaryOp::equal && op != ast::BinaryOp::not_equal) {
    diagnostics_.error(span, "actions have no order; compare them with '==' or '!='");
    return no_expr;
  }
  return add(Node{ir_op(op), {TypeKind::boolean}, span, 0, -1, {left, right}});
}

// Two different enumerations compare by member name: `pass == dest` is true when both hold
// a member of the same name. Written out as `(pass == R and dest == R) or ...` over the
// members they share, so that every later phase sees only ops it already handles.
ExprId Resolver::compare_enumerations(ast::BinaryOp op, Span span, ExprId left, ExprId right) {
  Type lt = type_of(left);
  Type rt = type_of(right);
  const auto& left_members = model_.enumerations[static_cast<std::size_t>(lt.enumeration)].members;
  const auto& right_members = model_.enumerations[static_cast<std::size_t>(rt.enumeration)].members;
  const Node& ln = model_.node(left);
  const Node& rn = model_.node(right);
  if (ln.op == Op::constant && rn.op == Op::constant &&
      left_members[static_cast<std::size_t>(ln.value)] !=
          right_members[static_cast<std::size_t>(rn.value)]) {
    diagnostics_.error(span, fmt::format("'{}' and '{}' are different members, so this "
                                         "comparison is always {}",
                                         left_members[static_cast<std::size_t>(ln.value)],
                                         right_members[static_cast<std::size_t>(rn.value)],
                                         op == ast::BinaryOp::equal ? "false" : "true"));
    return no_expr;
  }
  ExprId result = no_expr;
  for (std::size_t l = 0; l < left_members.size(); ++l) {
    auto r = std::find(right_members.begin(), right_members.end(), left_members[l]);
    if (r == right_members.end()) {
      continue;
    }
    ExprId left_is = add(Node{Op::constant, lt, span, static_cast<double>(l), -1, {}});
    ExprId right_is =
        add(Node{Op::constant, rt, span, static_cast<double>(r - right_members.begin()), -1, {}});
    ExprId both =
        add(Node{Op::logical_and,
                 {TypeKind::boolean},
                 span,
                 0,
                 -1,
                 {add(Node{Op::equal, {TypeKind::boolean}, span, 0, -1, {left, left_is}}),
                  add(Node{Op::equal, {TypeKind::boolean}, span, 0, -1, {right, right_is}})}});
    result = result == no_expr
                 ? both
                 : add(Node{Op::logical_or, {TypeKind::boolean}, span, 0, -1, {result, both}});
  }
  if (result == no_expr) {
    diagnostics_.error(span, fmt::format("{} and {} share no member, so this comparison is "
                                         "always {}",
                                         model_.type_name(lt), model_.type_name(rt),
                                         op == ast::BinaryOp::equal ? "false" : "true"));
    return no_expr;
  }
  if (op == ast::BinaryOp::not_equal) {
    result = add(Node{Op::logical_not, {TypeKind::boolean}, span, 0, -1, {result}});
  }
  return result;
}

ExprId Resolver::resolve_if(const ast::If& node, Place place) {
  std::vector<std::pair<ExprId, ExprId>> branches;
  bool ok = true;
  std::optional<Type> result;
  Span result_span;
  auto unify = [&](ExprId value, Span where) {
    Type type = type_of(value);
    if (type.kind == TypeKind::action) {
      diagnostics_.error(where, "an 'if' cannot produce an action");
      ok = false;
      return;
    }
    if (!result) {
      result = type;
      result_span = where;
      return;
    }
    if (is_numeric(*result) && is_numeric(type)) {
      if (type.kind == TypeKind::number) {
        result = type;
      }
      return;
    }
    if (!(*result == type)) {
      auto& d =
          diagnostics_.error(where, fmt::format("this branch is {}, but an earlier one is {}",
                                                model_.type_name(type), model_.type_name(*result)));
      d.notes.push_back({result_span, "the earlier branch"});
      ok = false;
    }
  };
  for (const ast::Branch& branch : node.branches) {
    ExprId condition = resolve(branch.condition, place);
    ExprId value = resolve(branch.value, place);
    if (condition != no_expr && type_of(condition).kind != TypeKind::boolean) {
      diagnostics_.error(
          span_of(branch.condition),
          fmt::format("a condition must be a bool, not {}", model_.type_name(type_of(condition))));
      ok = false;
    }
    if (condition == no_expr || value == no_expr) {
      ok = false;
      continue;
    }
    unify(value, span_of(branch.value));
    branches.emplace_back(condition, value);
  }
  ExprId otherwise = resolve(node.otherwise, place);
  if (otherwise == no_expr) {
    return no_expr;
  }
  unify(otherwise, span_of(node.otherwise));
  if (!ok) {
    return no_expr;
  }
  // `if a then x elif b then y else z` is select(a, x, select(b, y, z)).
  ExprId result_id = otherwise;
  for (auto it = branches.rbegin(); it != branches.rend(); ++it) {
    result_id =
        add(Node{Op::select, *result, node.span, 0, -1, {it->first, it->second, result_id}});
  }
  return result_id;
}

// prev(e) and became(b) read the observation before the transition: `became(b)` is `b and
// not prev(b)`, true on the transition that turns b on. Only the reward may read it (a const,
// an index or a sum bound must be known without an observation; the termination condition is
// refused where it is declared), one step back only, and not the action, which is the
// transition's own.
ExprId Resolver::resolve_previous(const ast::Call& call, Place place) {
  const char* name = call.function == ast::Function::prev ? "prev" : "became";
  if (call.arguments.size() != 1) {
    diagnostics_.error(call.span, fmt::format("'{}' takes one argument, but {} are given", name,
                                              call.arguments.size()));
    return no_expr;
  }
  if (place != Place::reward) {
    diagnostics_.error(call.span,
                       fmt::format("'{}' reads the previous observation, so it cannot be used in "
                                   "{}",
                                   name,
                                   place == Place::constant ? "a constant expression"
                                                            : "an index, which must be constant"));
    return no_expr;
  }
  const ast::Expr& argument = call.arguments.front();
  ExprId value = resolve(argument, place);
  if (value == no_expr) {
    return no_expr;
  }
  const std::uint8_t flags = reads(value);
  const char* refusal = nullptr;
  if ((flags & reads_previous) != 0) {
    refusal = "reads 'prev' or 'became' already; only one step back is kept";
  } else if ((flags & reads_action) != 0) {
    refusal = "reads 'action', which is the transition's own, not the previous observation's";
  } else if ((flags & reads_sensor) == 0) {
    refusal = "reads no sensor, so it is the same on every observation";
  }
  if (refusal != nullptr) {
    diagnostics_.error(span_of(argument), fmt::format("the argument of '{}' {}", name, refusal));
    return no_expr;
  }
  if (call.function == ast::Function::became && type_of(value).kind != TypeKind::boolean) {
    diagnostics_.error(span_of(argument), fmt::format("'became' needs a bool, not {}",
                                                      model_.type_name(type_of(value))));
    return no_expr;
  }
  ExprId before = add(Node{Op::previous, type_of(value), call.span, 0, -1, {value}});
  if (call.function == ast::Function::prev) {
    return before;
  }
  ExprId was_not = add(Node{Op::logical_not, {TypeKind::boolean}, call.span, 0, -1, {before}});
  return add(Node{Op::logical_and, {TypeKind::boolean}, call.span, 0, -1, {value, was_not}});
}

ExprId Resolver::resolve_call(const ast::Call& call, Place place) {
  if (call.function == ast::Function::prev || call.function == ast::Function::became) {
    return resolve_previous(call, place);
  }
  const char* name = call.function == ast::Function::min   ? "min"
                     : call.function == ast::Function::max ? "max"
                                                           : "abs";
  if (call.function == ast::Function::abs && call.arguments.size() != 1) {
    diagnostics_.error(call.span, fmt::format("'abs' takes one argument, but {} are given",
                                              call.arguments.size()));
    return no_expr;
  }
  std::vector<ExprId> arguments;
  bool ok = true;
  for (const ast::Expr& argument : call.arguments) {
    ExprId id = resolve(argument, place);
    if (id == no_expr) {
      ok = false;
      continue;
    }
    if (!is_numeric(type_of(id))) {
      diagnostics_.error(span_of(argument), fmt::format("'{}' needs numbers, not {}", name,
                                                        model_.type_name(type_of(id))));
      ok = false;
      continue;
    }
    arguments.push_back(id);
  }
  if (!ok) {
    return no_expr;
  }
  Op op = call.function == ast::Function::min   ? Op::min
          : call.function == ast::Function::max ? Op::max
                                                : Op::abs;
  return add(Node{op, {TypeKind::number}, call.span, 0, -1, std::move(arguments)});
}

ExprId Resolver::resolve_sum(const ast::Sum& sum, Place place) {
  std::size_t locals_before = locals_.size();
  std::vector<std::int32_t> binders;
  bool ok = true;
  for (const ast::Binder& binder : sum.binders) {
    // Ranges are constant, so that every index can be checked and a sum is a fixed family.
    // The binders in scope so far may not appear in these bounds (a sum inside them may
    // use its own).
    std::size_t outer_bound_locals = bound_locals_;
    bound_locals_ = locals_.size();
    std::optional<std::int32_t> low = constant_integer(binder.range.low, "a sum's lower bound");
    std::optional<std::int32_t> high = constant_integer(binder.range.high, "a sum's upper bound");
    bound_locals_ = outer_bound_locals;
    if (!check_local_name(binder.name)) {
      ok = false;
    }
    if (!low || !high) {
      ok = false;
      continue;
    }
    std::int64_t size = std::int64_t{*high} - *low + 1;
    if (size > max_sum_range) {
      diagnostics_.error(binder.range.span,
                         fmt::format("a sum ranges over at most {} values; {} .. {} has {}",
                                     max_sum_range, *low, *high, size));
      ok = false;
      continue;
    }
    if (size <= 0) {
      diagnostics_.warning(binder.range.span,
                           fmt::format("empty range {} .. {}: this {}", *low, *high,
                                       sum.kind == ast::SumKind::sum   ? "sum is 0"
                                       : sum.kind == ast::SumKind::all ? "'all' is true"
                                                                       : "'any' is false"));
    }
    auto id = static_cast<std::int32_t>(model_.binders.size());
    model_.binders.push_back(Binder{binder.name.name, binder.name.span, *low, *high});
    locals_.push_back(Local{binder.name.name, id});
    binders.push_back(id);
  }
  ExprId body = no_expr;
  if (ok) {
    body = resolve(sum.body, place);
  }
  locals_.resize(locals_before);
  if (body == no_expr) {
    return no_expr;
  }
  if (sum.kind != ast::SumKind::sum) {
    const char* name = sum.kind == ast::SumKind::all ? "all" : "any";
    if (type_of(body).kind != TypeKind::boolean) {
      diagnostics_.error(span_of(sum.body), fmt::format("'{}' needs a bool body, not {}", name,
                                                        model_.type_name(type_of(body))));
      return no_expr;
    }
    Op op = sum.kind == ast::SumKind::all ? Op::all : Op::any;
    ExprId result = body;
    for (auto it = binders.rbegin(); it != binders.rend(); ++it) {
      result = add(Node{op, {TypeKind::boolean}, sum.span, 0, *it, {result}});
    }
    return result;
  }
  if (!is_numeric(type_of(body))) {
    diagnostics_.error(span_of(sum.body),
                       fmt::format("a sum adds numbers, not {}", model_.type_name(type_of(body))));
    return no_expr;
  }
  ExprId result = body;
  for (auto it = binders.rbegin(); it != binders.rend(); ++it) {
    result = add(Node{Op::sum, {TypeKind::number}, sum.span, 0, *it, {result}});
  }
  return result;
}

}  // namespace rewardc::analyzer::resolver_detail
