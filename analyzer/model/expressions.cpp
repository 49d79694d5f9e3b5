// Expressions turned into the typed IR: literals and names bound to what they denote, so
// that later phases only ever see well-typed nodes; compound forms are in operators.cpp.
#include <charconv>
#include <cmath>
#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer::resolver_detail {

ExprId Resolver::resolve(const ast::Expr& expr, Place place, std::optional<Type> context) {
  struct Visitor {
    Resolver& self;
    Place place;
    std::optional<Type> context;

    ExprId operator()(const ast::Number& number) const {
      double value = 0;
      const std::string& text = number.text;
      auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
        self.diagnostics_.error(number.span,
                                fmt::format("number '{}' is out of range of a double", text));
        return no_expr;
      }
      return self.add(Node{Op::constant, {TypeKind::number}, number.span, value, -1, {}});
    }
    ExprId operator()(const ast::BoolLiteral& literal) const {
      return self.add(
          Node{Op::constant, {TypeKind::boolean}, literal.span, literal.value ? 1.0 : 0.0, -1, {}});
    }
    ExprId operator()(const ast::ActionKeyword& keyword) const {
      if (place != Place::reward) {
        self.diagnostics_.error(keyword.span, "'action' can be used only in 'let' and 'reward'");
        return no_expr;
      }
      return self.add(Node{Op::action, {TypeKind::action}, keyword.span, 0, -1, {}});
    }
    ExprId operator()(const x3::forward_ast<ast::NameRef>& ref) const {
      return self.resolve_name(ref.get(), place, context);
    }
    ExprId operator()(const x3::forward_ast<ast::Unary>& node) const {
      const ast::Unary& unary = node.get();
      ExprId operand = self.resolve(unary.operand, place);
      if (operand == no_expr) {
        return no_expr;
      }
      Type type = self.type_of(operand);
      if (unary.op == ast::UnaryOp::negate) {
        if (!is_numeric(type)) {
          self.diagnostics_.error(span_of(unary.operand),
                                  fmt::format("cannot negate {}", self.model_.type_name(type)));
          return no_expr;
        }
        return self.add(Node{Op::negate, {TypeKind::number}, unary.span, 0, -1, {operand}});
      }
      if (type.kind != TypeKind::boolean) {
        self.diagnostics_.error(span_of(unary.operand), fmt::format("'not' needs a bool, not {}",
                                                                    self.model_.type_name(type)));
        return no_expr;
      }
      return self.add(Node{Op::logical_not, {TypeKind::boolean}, unary.span, 0, -1, {operand}});
    }
    ExprId operator()(const x3::forward_ast<ast::Chain>& chain) const {
      return self.resolve_chain(chain.get(), place);
    }
    ExprId operator()(const x3::forward_ast<ast::If>& node) const {
      return self.resolve_if(node.get(), place);
    }
    ExprId operator()(const x3::forward_ast<ast::Call>& call) const {
      return self.resolve_call(call.get(), place);
    }
    ExprId operator()(const x3::forward_ast<ast::Sum>& sum) const {
      return self.resolve_sum(sum.get(), place);
    }
  };
  return boost::apply_visitor(Visitor{*this, place, context}, expr);
}

ExprId Resolver::resolve_name(const ast::NameRef& ref, Place place, std::optional<Type> context) {
  const std::string& name = ref.name.name;
  for (auto it = locals_.rbegin(); it != locals_.rend(); ++it) {
    if (it->name == name) {
      if (!ref.indices.empty()) {
        diagnostics_.error(ref.span, fmt::format("'{}' is a number, not an array", name));
        return no_expr;
      }
      if (static_cast<std::size_t>(locals_.rend() - it) <= bound_locals_) {
        diagnostics_.error(ref.span, fmt::format("'{}' is a sum binder, but the bounds of a sum "
                                                 "must be constant (numbers and consts)",
                                                 name));
        return no_expr;
      }
      return add(Node{Op::binder, {TypeKind::number}, ref.span, 0, it->binder, {}});
    }
  }
  auto found = globals_.find(name);
  if (found != globals_.end()) {
    const GlobalName& global = found->second;
    if (global.kind == NameKind::failed) {
      return no_expr;
    }
    if (global.kind != NameKind::sensor && global.kind != NameKind::action &&
        !ref.indices.empty()) {
      diagnostics_.error(ref.span, fmt::format("'{}' is not an array", name));
      return no_expr;
    }
    switch (global.kind) {
      case NameKind::failed:
        return no_expr;
      case NameKind::constant: {
        const Const& c = model_.consts[static_cast<std::size_t>(global.index)];
        return add(Node{Op::constant, {TypeKind::number}, ref.span, c.value, -1, {}});
      }
      case NameKind::let: {
        if (place != Place::reward) {
          auto& d = diagnostics_.error(
              ref.span, fmt::format("'{}' is a let; {} may use only numbers and consts", name,
                                    place == Place::constant ? "a constant" : "an index"));
          d.notes.push_back({global.span, fmt::format("'{}' declared here", name)});
          return no_expr;
        }
        return model_.lets[static_cast<std::size_t>(global.index)].value;
      }
      case NameKind::sensor:
        return resolve_sensor(ref, global.index, place);
      case NameKind::action:
        if (context && context->kind == TypeKind::action) {
          return add(Node{Op::constant,
                          {TypeKind::action},
                          ref.span,
                          static_cast<double>(global.index),
                          -1,
                          {}});
        }
        if (context && context->kind == TypeKind::enumeration && ref.indices.empty() &&
            members_.count(name) != 0) {
          break;  // also a member of an enumeration: resolved as one below
        }
        diagnostics_.error(ref.span,
                           fmt::format("action name '{}' can only be compared with 'action', "
                                       "as in 'action == {}'",
                                       name, name));
        return no_expr;
    }
  }
  if (ref.indices.empty()) {
    auto member = members_.find(name);
    if (member != members_.end()) {
      const auto& enums = member->second;
      std::int32_t chosen = -1;
      if (context && context->kind == TypeKind::enumeration) {
        for (const auto& entry : enums) {
          if (entry.first == context->enumeration) {
            chosen = entry.first;
          }
        }
        if (chosen < 0) {
          diagnostics_.error(ref.span, fmt::format("'{}' is not a member of {}", name,
                                                   model_.type_name(*context)));
          return no_expr;
        }
      } else if (enums.size() == 1) {
        chosen = enums.front().first;
      } else {
        auto& d = diagnostics_.error(
            ref.span, fmt::format("'{}' is a member of several enumerations; compare it with a "
                                  "sensor to say which",
                                  name));
        for (const auto& entry : enums) {
          d.notes.push_back(
              {entry.second, fmt::format("a member of {}",
                                         model_.type_name({TypeKind::enumeration, entry.first}))});
        }
        return no_expr;
      }
      const auto& members = model_.enumerations[static_cast<std::size_t>(chosen)].members;
      auto ordinal = std::find(members.begin(), members.end(), name) - members.begin();
      return add(Node{Op::constant,
                      {TypeKind::enumeration, chosen},
                      ref.span,
                      static_cast<double>(ordinal),
                      -1,
                      {}});
    }
  }
  if (context && context->kind == TypeKind::enumeration) {
    std::string message =
        fmt::format("'{}' is not a member of {}", name, model_.type_name(*context));
    const auto& members =
        model_.enumerations[static_cast<std::size_t>(context->enumeration)].members;
    message += grammar::did_you_mean(name, members);
    diagnostics_.error(ref.span, message);
    return no_expr;
  }
  if (report_undeclared_use(ref.name)) {
    return no_expr;
  }
  if (context && context->kind == TypeKind::action) {
    std::vector<std::string> names;
    for (const Action& a : model_.actions) {
      names.push_back(a.name);
    }
    std::string message = fmt::format("unknown action '{}'", name);
    message += grammar::did_you_mean(name, names);
    diagnostics_.error(ref.span, message);
    return no_expr;
  }
  std::string message =
      fmt::format("unknown {} '{}'", ref.indices.empty() ? "name" : "sensor", name);
  message += grammar::did_you_mean(name, visible_names());
  diagnostics_.error(ref.name.span, message);
  return no_expr;
}

ExprId Resolver::resolve_sensor(const ast::NameRef& ref, std::int32_t sensor_id, Place place) {
  const Sensor& sensor = model_.sensors[static_cast<std::size_t>(sensor_id)];
  if (place != Place::reward) {
    diagnostics_.error(ref.span,
                       fmt::format("sensor '{}' cannot be used in {}", sensor.name,
                                   place == Place::constant ? "a constant expression"
                                                            : "an index, which must be constant"));
    return no_expr;
  }
  if (ref.indices.size() != sensor.dimensions.size()) {
    if (ref.indices.empty()) {
      diagnostics_.error(ref.span,
                         fmt::format("'{}' is an array of {} sensors; give {} index{}, as in "
                                     "'{}[{}]'",
                                     sensor.name, sensor.slot_count, sensor.dimensions.size(),
                                     sensor.dimensions.size() == 1 ? "" : "es", sensor.name,
                                     sensor.dimensions.front().low));
    } else {
      diagnostics_.error(
          ref.span, fmt::format("'{}' has {} dimension{}, but {} index{} given", sensor.name,
                                sensor.dimensions.size(), sensor.dimensions.size() == 1 ? "" : "s",
                                ref.indices.size(), ref.indices.size() == 1 ? " is" : "es are"));
    }
    return no_expr;
  }
  Type type;
  switch (sensor.domain.kind) {
    case DomainKind::boolean:
      type = {TypeKind::boolean};
      break;
    case DomainKind::integer:
      type = {TypeKind::number};
      break;
    case DomainKind::enumeration:
      type = {TypeKind::enumeration, sensor.domain.enumeration};
      break;
  }
  std::vector<ExprId> indices;
  bool constant = true;
  bool ok = true;
  for (std::size_t d = 0; d < ref.indices.size(); ++d) {
    ExprId index = resolve(ref.indices[d], Place::index);
    if (index == no_expr || !check_depth(index)) {
      ok = false;
      continue;
    }
    if (!check_index_ranges(index, span_of(ref.indices[d]), sensor_id, d)) {
      ok = false;
    }
    constant = constant && (reads(index) & reads_binder) == 0;
    indices.push_back(index);
  }
  if (!ok) {
    return no_expr;
  }
  if (constant) {
    Evaluator evaluator(model_);
    std::vector<std::int32_t> index;
    for (ExprId e : indices) {
      index.push_back(static_cast<std::int32_t>(evaluator.evaluate(e, {}, 0)));
    }
    SlotId slot = *model_.find_slot(sensor_id, index);
    return add(Node{Op::slot, type, ref.span, 0, slot, {}});
  }
  return add(Node{Op::indexed_slot, type, ref.span, 0, sensor_id, std::move(indices)});
}

}  // namespace rewardc::analyzer::resolver_detail
