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
      bool in_bounds = static_cast<std::size_t>(locals_.rend() - it) <= bound_locals_;
      if (it->binder < 0) {
        return resolve_parameter(ref, *it, place, in_bounds);
      }
      if (ref.arguments) {
        diagnostics_.error(ref.span, fmt::format("'{}' is a sum binder; only a let with "
                                                 "parameters takes arguments",
                                                 name));
        return no_expr;
      }
      if (!ref.indices.empty()) {
        diagnostics_.error(ref.span, fmt::format("'{}' is a number, not an array", name));
        return no_expr;
      }
      if (in_bounds) {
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
    if (visible_before_ && global.span.begin >= *visible_before_) {
      // Declared after the parametric let whose body this is: not visible there.
      if (!report_undeclared_use(ref.name)) {
        diagnostics_.error(ref.name.span,
                           fmt::format("'{}' is declared after this let; a let sees only the "
                                       "names declared before it",
                                       name));
      }
      return no_expr;
    }
    if (ref.arguments && global.kind != NameKind::parametric_let) {
      const char* what = global.kind == NameKind::constant      ? "a const"
                         : global.kind == NameKind::const_array ? "a const array"
                         : global.kind == NameKind::sensor      ? "a sensor"
                         : global.kind == NameKind::let         ? "a let without parameters"
                                                                : "an action";
      auto& d = diagnostics_.error(
          ref.span,
          fmt::format("'{}' is {}; only a let with parameters takes arguments", name, what));
      d.notes.push_back({global.span, fmt::format("'{}' declared here", name)});
      return no_expr;
    }
    if (global.kind != NameKind::sensor && global.kind != NameKind::action &&
        global.kind != NameKind::const_array && !ref.indices.empty()) {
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
      case NameKind::const_array:
        return resolve_element(ref, global.index, place);
      case NameKind::parametric_let:
        return resolve_let_use(ref, global, place);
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
  if (ref.indices.empty() && !ref.arguments) {
    auto member = members_.find(name);
    // In a parametric let's body, only the enumerations declared before the let.
    std::vector<std::pair<std::int32_t, Span>> visible;
    if (member != members_.end()) {
      for (const auto& entry : member->second) {
        if (!visible_before_ || entry.second.begin < *visible_before_) {
          visible.push_back(entry);
        }
      }
    }
    if (member != members_.end() && visible.size() != member->second.size() &&
        (visible.empty() || (context && context->kind == TypeKind::enumeration))) {
      bool hidden_context = context && context->kind == TypeKind::enumeration &&
                            std::none_of(visible.begin(), visible.end(), [&](const auto& entry) {
                              return entry.first == context->enumeration;
                            });
      if (visible.empty() || hidden_context) {
        auto& d = diagnostics_.error(ref.span, fmt::format("member '{}' is declared after this "
                                                           "let; a let sees only the names "
                                                           "declared before it",
                                                           name));
        Span where = member->second.front().second;
        for (const auto& entry : member->second) {
          if (hidden_context && entry.first == context->enumeration) {
            where = entry.second;
          }
        }
        d.notes.push_back({where, "declared here"});
        return no_expr;
      }
    }
    if (!visible.empty()) {
      const auto& enums = visible;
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
  if (context && context->kind == TypeKind::enumeration && !ref.arguments) {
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

ExprId Resolver::resolve_parameter(const ast::NameRef& ref, const Local& local, Place place,
                                   bool in_bounds) {
  const std::string& name = ref.name.name;
  if (ref.arguments || !ref.indices.empty()) {
    diagnostics_.error(ref.span, fmt::format("'{}' is a parameter of this let: a value, not {}",
                                             name, ref.arguments ? "a let" : "an array"));
    return no_expr;
  }
  std::uint8_t flags = reads(local.value);
  const char* reason = nullptr;
  if (place != Place::reward && (flags & (reads_sensor | reads_action)) != 0) {
    reason = place == Place::constant ? "a constant may use only numbers and consts"
                                      : "an index must be constant";
  } else if (in_bounds && (flags & reads_binder) != 0) {
    reason = "the bounds of a sum must be constant (numbers and consts)";
  }
  if (reason != nullptr) {
    auto& d = diagnostics_.error(
        ref.span, fmt::format("parameter '{}' is not constant here: {}", name, reason));
    d.notes.push_back({local.span, "the argument"});
    return no_expr;
  }
  return local.value;
}

ExprId Resolver::resolve_element(const ast::NameRef& ref, std::int32_t array_id, Place place) {
  const ConstArray& array = model_.const_arrays[static_cast<std::size_t>(array_id)];
  if (ref.indices.size() != 1) {
    diagnostics_.error(ref.span, ref.indices.empty()
                                     ? fmt::format("'{}' is a const array of {} values; give one "
                                                   "index, as in '{}[0]'",
                                                   array.name, array.values.size(), array.name)
                                     : fmt::format("'{}' has one dimension, but {} indices are "
                                                   "given",
                                                   array.name, ref.indices.size()));
    return no_expr;
  }
  // The index may use binders (and parameters bound to them), but no sensor: an element is
  // a constant for each binder value.
  ExprId index = resolve(ref.indices[0], place == Place::depends_index ? place : Place::index);
  if (index == no_expr || !check_depth(index)) {
    return no_expr;
  }
  Span index_span = span_of(ref.indices[0]);
  auto size = static_cast<std::int64_t>(array.values.size());
  if (!check_index_ranges(index, index_span, array.name, 0, size - 1)) {
    return no_expr;
  }
  if ((reads(index) & reads_binder) == 0) {
    Evaluator evaluator(model_);
    auto at = static_cast<std::size_t>(evaluator.evaluate(index, {}, 0));
    return add(Node{Op::constant, {TypeKind::number}, ref.span, array.values[at], -1, {}});
  }
  return add(Node{Op::element, {TypeKind::number}, ref.span, 0, array_id, {index}});
}

ExprId Resolver::resolve_let_use(const ast::NameRef& ref, const GlobalName& global, Place place) {
  ParametricLet& let = parametric_lets_[static_cast<std::size_t>(global.index)];
  const ast::LetDecl& decl = *let.decl;
  const std::vector<ast::Identifier>& parameters = *decl.parameters;
  const std::string& name = ref.name.name;
  let.used = true;
  auto declared_here = [&](grammar::Diagnostic& d) {
    d.notes.push_back({decl.name.span, fmt::format("'{}' declared here", name)});
  };
  if (place != Place::reward) {
    declared_here(diagnostics_.error(
        ref.span, fmt::format("'{}' is a let; {} may use only numbers and consts", name,
                              place == Place::constant ? "a constant" : "an index")));
    return no_expr;
  }
  if (!ref.arguments) {
    declared_here(diagnostics_.error(
        ref.span, fmt::format("'{}' is a let with {} parameter{}; use it as '{}({})'", name,
                              parameters.size(), parameters.size() == 1 ? "" : "s", name,
                              parameters.front().name)));
    return no_expr;
  }
  if (ref.arguments->size() != parameters.size()) {
    declared_here(diagnostics_.error(
        ref.span, fmt::format("'{}' takes {} argument{}, but {} {} given", name, parameters.size(),
                              parameters.size() == 1 ? "" : "s", ref.arguments->size(),
                              ref.arguments->size() == 1 ? "is" : "are")));
    return no_expr;
  }
  if (!ref.indices.empty()) {
    diagnostics_.error(ref.span, fmt::format("'{}' is not an array", name));
    return no_expr;
  }
  if (model_.nodes.size() > max_model_nodes) {
    if (!reported_node_limit_) {
      diagnostics_.error(ref.span, fmt::format("the uses of lets with parameters expand to more "
                                               "than {} operations",
                                               max_model_nodes));
      reported_node_limit_ = true;
    }
    return no_expr;
  }
  std::vector<Local> parameter_locals;
  bool ok = true;
  for (std::size_t i = 0; i < parameters.size(); ++i) {
    const ast::Expr& argument = (*ref.arguments)[i];
    ExprId value = resolve(argument, place);
    if (value == no_expr) {
      ok = false;
      continue;
    }
    parameter_locals.push_back(Local{parameters[i].name, -1, value, span_of(argument)});
  }
  if (!ok) {
    return no_expr;
  }
  // Macro semantics: the body as if written here, seeing only its parameters and the names
  // declared before the let.
  std::vector<Local> saved_locals = std::exchange(locals_, std::move(parameter_locals));
  std::size_t saved_bound = std::exchange(bound_locals_, 0);
  std::optional<std::uint32_t> saved_visible = std::exchange(visible_before_, decl.name.span.begin);
  const ast::Identifier* saved_defining = std::exchange(defining_, &decl.name);
  std::size_t first_diagnostic = diagnostics_.all().size();
  ExprId body = resolve(decl.value, place);
  diagnostics_.add_note_since(first_diagnostic,
                              {ref.span, fmt::format("in this use of '{}'", name)});
  locals_ = std::move(saved_locals);
  bound_locals_ = saved_bound;
  visible_before_ = saved_visible;
  defining_ = saved_defining;
  return body;
}

}  // namespace rewardc::analyzer::resolver_detail
