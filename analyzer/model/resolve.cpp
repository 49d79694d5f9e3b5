// The resolver's entry point and its shared bookkeeping: making IR nodes (with what they read,
// their size and depth), and the tables through which every part declares and looks up names.
#include "analyzer/model/resolve.hpp"

#include <algorithm>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/resolver.hpp"

namespace rewardc::analyzer {

namespace resolver_detail {

// ---- Nodes ------------------------------------------------------------------------------

ExprId Resolver::add(Node node) {
  std::uint8_t flags = 0;
  std::int64_t size = 1;
  std::int32_t depth = 1;
  std::int64_t evaluation_work = 1;
  for (ExprId operand : node.operands) {
    flags |= reads(operand);
    size = std::min(size + expanded_size(operand), max_expanded_nodes + 1);
    depth = std::max(depth, depths_[static_cast<std::size_t>(operand)] + 1);
    evaluation_work = std::min(evaluation_work + work(operand), work_ceiling);
  }
  if (binds_binder(node.op)) {
    const Binder& binder = model_.binders[static_cast<std::size_t>(node.index)];
    std::int64_t values = std::max<std::int64_t>(0, std::int64_t{binder.high} - binder.low + 1);
    evaluation_work = std::min(1 + values * work(node.operands[0]), work_ceiling);
  }
  if (node.op == Op::slot || node.op == Op::indexed_slot) {
    flags |= reads_sensor;
  } else if (node.op == Op::action) {
    flags |= reads_action;
  } else if (node.op == Op::binder) {
    flags |= reads_binder;
  } else if (node.op == Op::divide) {
    flags |= has_division;
  } else if (node.op == Op::previous) {
    flags |= reads_previous;
  }
  model_.nodes.push_back(std::move(node));
  reads_.push_back(flags);
  sizes_.push_back(size);
  works_.push_back(evaluation_work);
  depths_.push_back(depth);
  return static_cast<ExprId>(model_.nodes.size() - 1);
}

bool Resolver::check_depth(ExprId id) {
  if (depths_[static_cast<std::size_t>(id)] <= max_ir_depth) {
    return true;
  }
  diagnostics_.error(model_.node(id).span,
                     fmt::format("this expression nests more than {} operations deep (each "
                                 "operator of a chain such as a + b + c adds a level); use 'sum' "
                                 "for long sums",
                                 max_ir_depth));
  return false;
}

// ---- Names -------------------------------------------------------------------------------

std::vector<std::string> Resolver::visible_names() const {
  std::vector<std::string> names;
  for (const Local& local : locals_) {
    names.push_back(local.name);
  }
  for (const auto& [name, global] : globals_) {
    if (global.kind != NameKind::action) {
      names.push_back(name);
    }
  }
  for (const auto& [name, enums] : members_) {
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool Resolver::declare_global(const ast::Identifier& name, NameKind kind, std::int32_t index) {
  if (auto it = globals_.find(name.name); it != globals_.end()) {
    auto& d = diagnostics_.error(name.span, fmt::format("redefinition of '{}'", name.name));
    d.notes.push_back({it->second.span, fmt::format("'{}' was first declared here", name.name)});
    return false;
  }
  if (kind != NameKind::action) {
    if (auto it = members_.find(name.name); it != members_.end()) {
      auto& d = diagnostics_.error(name.span,
                                   fmt::format("'{}' is already an enumeration member", name.name));
      d.notes.push_back({it->second.front().second, "declared as a member here"});
      globals_.emplace(name.name, GlobalName{NameKind::failed, -1, name.span});
      return false;
    }
  }
  globals_.emplace(name.name, GlobalName{kind, index, name.span});
  return true;
}

bool Resolver::check_local_name(const ast::Identifier& name) {
  for (const Local& local : locals_) {
    if (local.name == name.name && local.binder < 0) {
      auto& d = diagnostics_.error(
          name.span, fmt::format("'{}' is already a parameter of this let", name.name));
      d.notes.push_back({local.span, "its argument here"});
      return false;
    }
    if (local.name == name.name) {
      auto& d = diagnostics_.error(
          name.span, fmt::format("'{}' is already a binder of an enclosing sum", name.name));
      d.notes.push_back(
          {model_.binders[static_cast<std::size_t>(local.binder)].span, "declared here"});
      return false;
    }
  }
  if (auto it = globals_.find(name.name); it != globals_.end()) {
    auto& d = diagnostics_.error(
        name.span, fmt::format("'{}' is already declared; choose another name", name.name));
    d.notes.push_back({it->second.span, fmt::format("'{}' declared here", name.name)});
    return false;
  }
  return true;
}

// A name that is not declared yet: one used in its own let, or declared further down.
bool Resolver::report_undeclared_use(const ast::Identifier& name) {
  if (defining_ != nullptr && defining_->name == name.name) {
    diagnostics_.error(name.span, fmt::format("'{}' is used in its own definition; a let names "
                                              "an expression and cannot refer to itself",
                                              name.name));
    return true;
  }
  auto later = declared_anywhere_.find(name.name);
  if (later == declared_anywhere_.end() || later->second.begin < name.span.begin) {
    return false;
  }
  auto& d = diagnostics_.error(
      name.span,
      fmt::format("'{}' is used before its declaration; names must be declared first", name.name));
  d.notes.push_back({later->second, fmt::format("'{}' is declared here", name.name)});
  return true;
}

// A bare name that is not a visible binder, const, let or sensor: its meaning (enumeration
// member or action name) comes from the other side of a comparison.
bool Resolver::is_contextual(const ast::Expr& expr) const {
  const auto* ref = boost::get<x3::forward_ast<ast::NameRef>>(&expr);
  if (ref == nullptr || !ref->get().indices.empty() || ref->get().arguments) {
    return false;
  }
  const std::string& name = ref->get().name.name;
  for (const Local& local : locals_) {
    if (local.name == name) {
      return false;
    }
  }
  auto it = globals_.find(name);
  return it == globals_.end() || it->second.kind == NameKind::action;
}

// ---- The whole spec ------------------------------------------------------------------------

std::optional<Model> Resolver::run(const ast::Spec& spec) {
  override_used_.assign(overrides_.size(), false);
  if (spec.declarations.empty()) {
    diagnostics_.error(Span{0, 0}, "empty spec: expected 'task NAME;' first");
    return std::nullopt;
  }
  // Refused before any work is done on them: the limit is there to bound that work.
  std::size_t declared = 0;
  for (const ast::Declaration& declaration : spec.declarations) {
    const ast::ActionDecl* actions = boost::get<ast::ActionDecl>(&declaration);
    std::size_t names = actions != nullptr ? actions->names.size() : 1;
    if (declared + names > max_declarations) {
      Span at = boost::apply_visitor([](const auto& decl) { return decl.span; }, declaration);
      if (actions != nullptr) {
        at = actions->names[max_declarations - declared].span;
      }
      diagnostics_.error(at, fmt::format("the spec has more than {} declarations; a spec may "
                                         "have at most {} (each action counts as one)",
                                         max_declarations, max_declarations));
      return std::nullopt;
    }
    declared += names;
  }
  // Every name the spec declares, so that a use before the declaration can say so.
  std::optional<Span> later_task;
  for (const ast::Declaration& declaration : spec.declarations) {
    boost::apply_visitor(
        [&](const auto& decl) {
          using T = std::decay_t<decltype(decl)>;
          if constexpr (std::is_same_v<T, ast::TaskDecl>) {
            later_task = later_task.value_or(decl.span);
          } else if constexpr (std::is_same_v<T, ast::ActionDecl>) {
            for (const ast::Identifier& name : decl.names) {
              declared_anywhere_.emplace(name.name, name.span);
            }
          } else if constexpr (!std::is_same_v<T, ast::RewardDecl> &&
                               !std::is_same_v<T, ast::TerminationDecl>) {
            declared_anywhere_.emplace(decl.name.name, decl.name.span);
          }
        },
        declaration);
  }
  bool first = true;
  for (const ast::Declaration& declaration : spec.declarations) {
    boost::apply_visitor(
        [&](const auto& decl) {
          using T = std::decay_t<decltype(decl)>;
          if (first && !std::is_same_v<T, ast::TaskDecl>) {
            if (later_task) {
              auto& d = diagnostics_.error(
                  decl.span, "a spec starts with its 'task NAME;' declaration; move it up here");
              d.notes.push_back({*later_task, "the task is declared here"});
            } else {
              diagnostics_.error(decl.span,
                                 "a spec starts with 'task NAME;', and this one has no task");
            }
          }
          if constexpr (std::is_same_v<T, ast::TaskDecl>) {
            declare_task(decl);
          } else if constexpr (std::is_same_v<T, ast::ConstDecl>) {
            declare_const(decl);
          } else if constexpr (std::is_same_v<T, ast::ConstArrayDecl>) {
            declare_const_array(decl);
          } else if constexpr (std::is_same_v<T, ast::SensorDecl>) {
            declare_sensor(decl);
          } else if constexpr (std::is_same_v<T, ast::ActionDecl>) {
            declare_actions(decl);
          } else if constexpr (std::is_same_v<T, ast::LetDecl>) {
            declare_let(decl);
          } else if constexpr (std::is_same_v<T, ast::TerminationDecl>) {
            declare_termination(decl);
          } else {
            declare_reward(decl);
          }
        },
        declaration);
    first = false;
  }
  for (const auto& [sensor, decl] : pending_depends_) {
    resolve_depends(sensor, *decl);
  }
  Span anchor = task_span_.value_or(Span{0, 0});
  if (model_.actions.empty()) {
    diagnostics_.error(anchor, "the spec declares no action; add one, as in 'action stay;'");
  }
  if (!reward_span_) {
    diagnostics_.error(anchor, "the spec has no reward; add one, as in 'reward = ...;'");
  }
  for (const ParametricLet& let : parametric_lets_) {
    if (!let.used) {
      diagnostics_.warning(let.decl->name.span,
                           fmt::format("'{}' is never used; a let with parameters is checked "
                                       "only where it is used",
                                       let.decl->name.name));
    }
  }
  for (std::size_t i = 0; i < overrides_.size(); ++i) {
    if (!override_used_[i]) {
      std::vector<std::string> names;
      for (const Const& c : model_.consts) {
        names.push_back(c.name);
      }
      for (const ConstArray& a : model_.const_arrays) {
        names.push_back(a.name);
      }
      std::string message =
          fmt::format("-D {}: the spec has no const '{}'", overrides_[i].name, overrides_[i].name);
      message += grammar::did_you_mean(overrides_[i].name, names);
      diagnostics_.error(message);
    }
  }
  if (diagnostics_.has_errors()) {
    return std::nullopt;
  }
  return std::move(model_);
}

}  // namespace resolver_detail

std::optional<Model> resolve(const ast::Spec& spec, const std::vector<ConstOverride>& overrides,
                             grammar::Diagnostics& diagnostics) {
  return resolver_detail::Resolver(overrides, diagnostics).run(spec);
}

}  // namespace rewardc::analyzer
