// Each kind of declaration turned into the Model: sensors laid out as slots over their
// domains and enumerations, their `depends on` edges, consts, actions, lets and the reward.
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

bool Resolver::first_of_its_kind(std::optional<Span>& first, Span at, const char* message,
                                 const char* note) {
  if (first) {
    auto& d = diagnostics_.error(at, message);
    d.notes.push_back({*first, note});
    return false;
  }
  first = at;
  return true;
}

bool Resolver::within_limits(ExprId value, Span at, std::string_view what) {
  if (expanded_size(value) > max_expanded_nodes) {
    diagnostics_.error(at, fmt::format("{} expands to more than {} operations once its 'let's "
                                       "are substituted",
                                       what, max_expanded_nodes));
    return false;
  }
  if (work(value) > max_evaluation_work) {
    diagnostics_.error(at, fmt::format("evaluating {} once would take more than {} "
                                       "operations; use smaller sums",
                                       what, max_evaluation_work));
    return false;
  }
  return true;
}

void Resolver::declare_task(const ast::TaskDecl& decl) {
  if (!first_of_its_kind(task_span_, decl.span, "a spec has one 'task' declaration",
                         "the task was declared here")) {
    return;
  }
  model_.task = decl.name.name;
  model_.task_span = decl.name.span;
}

void Resolver::declare_const(const ast::ConstDecl& decl) {
  std::optional<double> value = constant_value(decl.value, "a const's value");
  if (!value) {
    declare_global(decl.name, NameKind::failed, -1);
    return;
  }
  Const c{decl.name.name, decl.name.span, *value, false};
  for (std::size_t i = 0; i < overrides_.size(); ++i) {
    if (overrides_[i].name == c.name) {
      override_used_[i] = true;
      if (overrides_[i].is_array) {
        diagnostics_.error(
            fmt::format("-D {}: '{}' is a const, not a const array; give one "
                        "number, as in -D {}=3",
                        c.name, c.name, c.name));
        continue;
      }
      c.value = overrides_[i].value;
      c.overridden = true;
    }
  }
  auto index = static_cast<std::int32_t>(model_.consts.size());
  if (declare_global(decl.name, NameKind::constant, index)) {
    model_.consts.push_back(std::move(c));
  }
}

void Resolver::declare_const_array(const ast::ConstArrayDecl& decl) {
  std::optional<std::int32_t> size = constant_integer(decl.size, "an array size");
  bool ok = size.has_value();
  if (size && *size < 1) {
    diagnostics_.error(span_of(decl.size),
                       fmt::format("an array size must be at least 1, but it is {}", *size));
    ok = false;
  }
  ConstArray array{decl.name.name, decl.name.span, {}, false};
  for (const ast::Expr& element : decl.elements) {
    std::optional<double> value = constant_value(element, "an array element");
    ok = ok && value.has_value();
    array.values.push_back(value.value_or(0));
  }
  if (ok && array.values.size() != static_cast<std::size_t>(*size)) {
    Span elements{span_of(decl.elements.front()).begin, span_of(decl.elements.back()).end};
    diagnostics_.error(elements,
                       fmt::format("'{}' has {} element{}, but {} value{} given", array.name, *size,
                                   *size == 1 ? "" : "s", array.values.size(),
                                   array.values.size() == 1 ? " is" : "s are"));
    ok = false;
  }
  for (std::size_t i = 0; ok && i < overrides_.size(); ++i) {
    const ConstOverride& given = overrides_[i];
    if (given.name != array.name) {
      continue;
    }
    override_used_[i] = true;
    if (!given.is_array) {
      diagnostics_.error(
          fmt::format("-D {}: '{}' is a const array of {} values; give them all, "
                      "as in -D '{}={{...}}'",
                      array.name, array.name, array.values.size(), array.name));
    } else if (given.values.size() != array.values.size()) {
      diagnostics_.error(fmt::format("-D {}: '{}' has {} element{}, but {} value{} given",
                                     array.name, array.name, array.values.size(),
                                     array.values.size() == 1 ? "" : "s", given.values.size(),
                                     given.values.size() == 1 ? " is" : "s are"));
    } else {
      array.values = given.values;
      array.overridden = true;
    }
  }
  if (!ok) {
    declare_global(decl.name, NameKind::failed, -1);
    return;
  }
  auto index = static_cast<std::int32_t>(model_.const_arrays.size());
  if (declare_global(decl.name, NameKind::const_array, index)) {
    model_.const_arrays.push_back(std::move(array));
  }
}

std::int32_t Resolver::intern_enumeration(const ast::EnumDomain& domain) {
  Enumeration enumeration;
  bool ok = true;
  for (const ast::Identifier& member : domain.members) {
    auto duplicate = std::find_if(domain.members.begin(), domain.members.end(),
                                  [&](const ast::Identifier& m) { return m.name == member.name; });
    if (&*duplicate != &member) {
      auto& d = diagnostics_.error(
          member.span, fmt::format("'{}' appears twice in this enumeration", member.name));
      d.notes.push_back(
          {duplicate->span, fmt::format("'{}' was first declared here", member.name)});
      ok = false;
      continue;
    }
    if (auto it = globals_.find(member.name);
        it != globals_.end() && it->second.kind != NameKind::action) {
      auto& d = diagnostics_.error(
          member.span,
          fmt::format("enumeration member '{}' has the name of a declared const, sensor or let",
                      member.name));
      d.notes.push_back({it->second.span, fmt::format("'{}' declared here", member.name)});
      ok = false;
      continue;
    }
    enumeration.members.push_back(member.name);
  }
  if (!ok) {
    return -1;
  }
  std::int32_t id = -1;
  for (std::size_t i = 0; i < model_.enumerations.size(); ++i) {
    if (model_.enumerations[i].members == enumeration.members) {
      id = static_cast<std::int32_t>(i);
    }
  }
  if (id < 0) {
    id = static_cast<std::int32_t>(model_.enumerations.size());
    model_.enumerations.push_back(enumeration);
  }
  for (const ast::Identifier& member : domain.members) {
    auto& entries = members_[member.name];
    bool known = std::any_of(entries.begin(), entries.end(),
                             [&](const auto& entry) { return entry.first == id; });
    if (!known) {
      entries.emplace_back(id, member.span);
    }
  }
  return id;
}

std::optional<Domain> Resolver::resolve_domain(const ast::Domain& domain) {
  if (boost::get<ast::BoolDomain>(&domain) != nullptr) {
    return Domain{DomainKind::boolean, 0, 1, -1};
  }
  if (const auto* range = boost::get<ast::Range>(&domain)) {
    std::optional<std::int32_t> low = constant_integer(range->low, "the domain's lower bound");
    std::optional<std::int32_t> high = constant_integer(range->high, "the domain's upper bound");
    if (!low || !high) {
      return std::nullopt;
    }
    if (*high < *low) {
      diagnostics_.error(
          range->span,
          fmt::format("empty domain {} .. {}: the upper bound is below the lower", *low, *high));
      return std::nullopt;
    }
    Domain result{DomainKind::integer, *low, *high, -1};
    if (result.size() > max_domain_size) {
      diagnostics_.error(range->span, fmt::format("domain {} .. {} has {} values; a sensor may "
                                                  "have at most 2^31 values",
                                                  *low, *high, result.size()));
      return std::nullopt;
    }
    return result;
  }
  const auto& enumeration = boost::get<ast::EnumDomain>(domain);
  std::int32_t id = intern_enumeration(enumeration);
  if (id < 0) {
    return std::nullopt;
  }
  auto count =
      static_cast<std::int32_t>(model_.enumerations[static_cast<std::size_t>(id)].members.size());
  return Domain{DomainKind::enumeration, 0, count - 1, id};
}

void Resolver::declare_sensor(const ast::SensorDecl& decl) {
  Sensor sensor;
  sensor.name = decl.name.name;
  sensor.span = decl.name.span;
  bool ok = true;
  std::int64_t count = 1;
  for (const ast::Dimension& dimension : decl.dimensions) {
    Dimension dim;
    if (dimension.index_name) {
      const ast::Identifier& index_name = *dimension.index_name;
      bool unique =
          std::none_of(sensor.dimensions.begin(), sensor.dimensions.end(),
                       [&](const Dimension& d) { return d.index_name == index_name.name; });
      if (!unique) {
        diagnostics_.error(index_name.span, fmt::format("index name '{}' is used twice in this "
                                                        "declaration",
                                                        index_name.name));
        ok = false;
      } else if (!check_local_name(index_name)) {
        ok = false;
      }
      dim.index_name = index_name.name;
    }
    if (dimension.last) {
      std::optional<std::int32_t> low = constant_integer(dimension.first, "the first index");
      std::optional<std::int32_t> high = constant_integer(*dimension.last, "the last index");
      if (!low || !high) {
        ok = false;
        continue;
      }
      if (*high < *low) {
        diagnostics_.error(dimension.span, fmt::format("empty index range {} .. {}", *low, *high));
        ok = false;
        continue;
      }
      dim.low = *low;
      dim.high = *high;
    } else {
      std::optional<std::int32_t> size = constant_integer(dimension.first, "an array size");
      if (!size) {
        ok = false;
        continue;
      }
      if (*size < 1) {
        diagnostics_.error(span_of(dimension.first),
                           fmt::format("an array size must be at least 1, but it is {}", *size));
        ok = false;
        continue;
      }
      dim.low = 0;
      dim.high = *size - 1;
    }
    count *= std::int64_t{dim.high} - dim.low + 1;
    if (count > max_slots) {
      diagnostics_.error(decl.name.span, fmt::format("sensor '{}' has more than {} elements",
                                                     sensor.name, max_slots));
      ok = false;
      break;
    }
    sensor.dimensions.push_back(dim);
  }
  std::optional<Domain> domain = resolve_domain(decl.domain);
  if (!domain) {
    ok = false;
  } else {
    sensor.domain = *domain;
  }
  if (decl.latched) {
    sensor.latched = true;
    if (domain && domain->kind != DomainKind::boolean) {
      diagnostics_.error(
          decl.latched->span,
          fmt::format("'latched' applies only to bool sensors, and '{}' is {}", sensor.name,
                      domain->kind == DomainKind::integer ? "an integer range" : "an enumeration"));
      ok = false;
    }
  }
  if (decl.is_static) {
    sensor.is_static = true;
    if (decl.latched) {
      diagnostics_.error(decl.latched->span,
                         fmt::format("'{}' is static, constant within an episode; 'latched' (a "
                                     "bool that turns true once) does not apply to it",
                                     sensor.name));
      ok = false;
    }
    if (!decl.depends_on.empty()) {
      diagnostics_.error(decl.depends_on.front().span,
                         fmt::format("'{}' is static, constant within an episode, so it depends "
                                     "on no sensor; drop the 'depends on' clause",
                                     sensor.name));
      ok = false;
    }
  }
  sensor.has_depends = !decl.depends_on.empty() || sensor.is_static;
  if (++sensor_declarations_ > max_sensors) {
    // Once, at the first sensor too many; the ones after it fail quietly.
    if (sensor_declarations_ == max_sensors + 1) {
      diagnostics_.error(decl.name.span,
                         fmt::format("the spec declares more than {} sensors; declare an array, "
                                     "as in 'sensor {}[N] : ...'",
                                     max_sensors, sensor.name));
    }
    ok = false;
  }
  if (ok && static_cast<std::int64_t>(model_.slots.size()) + count > max_slots) {
    diagnostics_.error(decl.name.span,
                       fmt::format("the spec has more than {} sensor elements", max_slots));
    ok = false;
  }
  auto id = static_cast<std::int32_t>(model_.sensors.size());
  // A failed sensor is never added to the model, so its name must not keep `id`: that is
  // the next sensor's index, or none (found by fuzzing: the limit on the spec's elements
  // returned after declaring the name, and a use of it read past the sensors).
  if (!declare_global(decl.name, NameKind::sensor, id) || !ok) {
    // Keep the name known (so uses do not cascade into "unknown name"), but no slots.
    auto it = globals_.find(decl.name.name);
    if (it != globals_.end() && it->second.kind == NameKind::sensor && it->second.index == id) {
      it->second.kind = NameKind::failed;
    }
    return;
  }
  sensor.first_slot = static_cast<SlotId>(model_.slots.size());
  sensor.slot_count = static_cast<std::int32_t>(count);
  std::vector<std::int32_t> index(sensor.dimensions.size());
  for (std::size_t d = 0; d < index.size(); ++d) {
    index[d] = sensor.dimensions[d].low;
  }
  for (std::int64_t k = 0; k < count; ++k) {
    Slot slot;
    slot.name = sensor.name;
    for (std::int32_t i : index) {
      slot.name += fmt::format("[{}]", i);
    }
    slot.sensor = id;
    slot.index = index;
    slot.domain = sensor.domain;
    model_.slots.push_back(std::move(slot));
    // Row-major: the last index varies fastest.
    step_counter(
        index.size(), [&](std::size_t d) -> std::int32_t& { return index[d]; },
        [&](std::size_t d) {
          return std::pair{sensor.dimensions[d].low, sensor.dimensions[d].high};
        });
  }
  model_.sensors.push_back(std::move(sensor));
  if (!decl.depends_on.empty()) {
    pending_depends_.emplace_back(id, &decl);
  }
}

void Resolver::resolve_depends(std::int32_t sensor_id, const ast::SensorDecl& decl) {
  // The declaring sensor's named indices act as binders over its own dimensions.
  const Sensor sensor = model_.sensors[static_cast<std::size_t>(sensor_id)];
  std::vector<std::int32_t> dimension_binders;
  for (const Dimension& dim : sensor.dimensions) {
    auto binder = static_cast<std::int32_t>(model_.binders.size());
    model_.binders.push_back(Binder{dim.index_name, sensor.span, dim.low, dim.high});
    dimension_binders.push_back(binder);
    if (!dim.index_name.empty()) {
      locals_.push_back(Local{dim.index_name, binder});
    }
  }
  struct Target {
    std::int32_t sensor;
    std::vector<ExprId> indices;
    std::vector<Span> spans;
  };
  std::vector<Target> targets;
  for (const ast::NameRef& ref : decl.depends_on) {
    std::optional<std::int32_t> target = model_.find_sensor(ref.name.name);
    if (auto it = globals_.find(ref.name.name);
        !target && it != globals_.end() && it->second.kind == NameKind::failed) {
      continue;  // a sensor whose declaration has errors, already reported
    }
    if (!target) {
      std::vector<std::string> names;
      for (const Sensor& s : model_.sensors) {
        names.push_back(s.name);
      }
      std::string message = fmt::format("unknown sensor '{}' in 'depends on'", ref.name.name);
      message += grammar::did_you_mean(ref.name.name, names);
      diagnostics_.error(ref.name.span, message);
      continue;
    }
    const Sensor& t = model_.sensors[static_cast<std::size_t>(*target)];
    if (!ref.indices.empty() && ref.indices.size() != t.dimensions.size()) {
      diagnostics_.error(
          ref.span,
          fmt::format("'{}' has {} dimension{} but {} index{} given; name all "
                      "of its elements with '{}' alone",
                      t.name, t.dimensions.size(), t.dimensions.size() == 1 ? "" : "s",
                      ref.indices.size(), ref.indices.size() == 1 ? " is" : "es are", t.name));
      continue;
    }
    Target entry{*target, {}, {}};
    bool ok = true;
    for (std::size_t d = 0; d < ref.indices.size(); ++d) {
      ExprId index = resolve(ref.indices[d], Place::depends_index);
      if (index == no_expr || !check_depth(index)) {
        ok = false;
        continue;
      }
      if (!check_index_ranges(index, span_of(ref.indices[d]), *target, d)) {
        ok = false;
      }
      entry.indices.push_back(index);
      entry.spans.push_back(span_of(ref.indices[d]));
    }
    if (ok) {
      targets.push_back(std::move(entry));
    }
  }
  locals_.clear();

  Evaluator evaluator(model_);
  std::vector<std::int32_t> element(sensor.dimensions.size());
  for (std::int32_t k = 0; k < sensor.slot_count; ++k) {
    Slot& slot = model_.slots[static_cast<std::size_t>(sensor.first_slot + k)];
    for (std::size_t d = 0; d < dimension_binders.size(); ++d) {
      evaluator.set_binder(dimension_binders[d], slot.index[d]);
    }
    for (const Target& target : targets) {
      const Sensor& t = model_.sensors[static_cast<std::size_t>(target.sensor)];
      if (target.indices.empty()) {
        for (std::int32_t j = 0; j < t.slot_count; ++j) {
          slot.depends_on.push_back(t.first_slot + j);
        }
        continue;
      }
      std::vector<std::int32_t> index;
      for (ExprId e : target.indices) {
        index.push_back(static_cast<std::int32_t>(evaluator.evaluate(e, {}, 0)));
      }
      if (auto found = model_.find_slot(target.sensor, index)) {
        slot.depends_on.push_back(*found);
      }
    }
    std::sort(slot.depends_on.begin(), slot.depends_on.end());
    slot.depends_on.erase(std::unique(slot.depends_on.begin(), slot.depends_on.end()),
                          slot.depends_on.end());
  }
}

void Resolver::declare_actions(const ast::ActionDecl& decl) {
  for (const ast::Identifier& name : decl.names) {
    auto index = static_cast<std::int32_t>(model_.actions.size());
    if (declare_global(name, NameKind::action, index)) {
      model_.actions.push_back(Action{name.name, name.span});
    }
  }
}

// Its body is resolved at each use (parameters have the types of the arguments), so here
// only its parameter names are checked.
void Resolver::declare_parametric_let(const ast::LetDecl& decl) {
  bool ok = true;
  const std::vector<ast::Identifier>& parameters = *decl.parameters;
  for (const ast::Identifier& parameter : parameters) {
    auto first = std::find_if(parameters.begin(), parameters.end(),
                              [&](const ast::Identifier& p) { return p.name == parameter.name; });
    if (&*first != &parameter) {
      auto& d = diagnostics_.error(
          parameter.span, fmt::format("parameter '{}' appears twice in this let", parameter.name));
      d.notes.push_back({first->span, "first here"});
      ok = false;
    } else if (parameter.name == decl.name.name) {
      diagnostics_.error(parameter.span,
                         fmt::format("parameter '{}' has the name of its let", parameter.name));
      ok = false;
    } else if (!check_local_name(parameter)) {
      ok = false;
    }
  }
  if (!ok) {
    declare_global(decl.name, NameKind::failed, -1);
    return;
  }
  auto index = static_cast<std::int32_t>(parametric_lets_.size());
  if (declare_global(decl.name, NameKind::parametric_let, index)) {
    parametric_lets_.push_back(ParametricLet{&decl, false});
  }
}

void Resolver::declare_let(const ast::LetDecl& decl) {
  if (decl.parameters) {
    declare_parametric_let(decl);
    return;
  }
  defining_ = &decl.name;
  ExprId value = resolve(decl.value, Place::reward);
  defining_ = nullptr;
  if (value == no_expr || !check_depth(value)) {
    declare_global(decl.name, NameKind::failed, -1);
    return;
  }
  auto index = static_cast<std::int32_t>(model_.lets.size());
  if (declare_global(decl.name, NameKind::let, index)) {
    model_.lets.push_back(Let{decl.name.name, decl.name.span, value});
  }
}

void Resolver::declare_reward(const ast::RewardDecl& decl) {
  if (!first_of_its_kind(reward_span_, decl.span, "a spec has exactly one 'reward'",
                         "the reward was declared here")) {
    return;
  }
  ExprId value = resolve(decl.value, Place::reward);
  if (value == no_expr || !check_depth(value)) {
    return;
  }
  if (!is_numeric(type_of(value))) {
    diagnostics_.error(span_of(decl.value), fmt::format("the reward must be a number, not {}",
                                                        model_.type_name(type_of(value))));
    return;
  }
  if (within_limits(value, span_of(decl.value), "the reward") && check_divisions(value)) {
    model_.reward = value;
    model_.reads_previous = (reads(value) & reads_previous) != 0;
  }
}

void Resolver::declare_termination(const ast::TerminationDecl& decl) {
  if (!first_of_its_kind(termination_span_, decl.span,
                         "a spec has at most one 'terminates' declaration",
                         "the episode's end was declared here")) {
    return;
  }
  if (decl.never.has_value() == decl.condition.has_value()) {
    diagnostics_.error(decl.span, decl.never ? "'terminates never' takes no condition"
                                             : "expected 'terminates when CONDITION;' or "
                                               "'terminates never;'");
    return;
  }
  model_.termination_span = decl.span;
  if (decl.never) {
    model_.termination_kind = Model::Termination::never;
    return;
  }
  ExprId value = resolve(*decl.condition, Place::reward);
  if (value == no_expr || !check_depth(value)) {
    return;
  }
  if (type_of(value).kind != TypeKind::boolean) {
    diagnostics_.error(span_of(*decl.condition),
                       fmt::format("the termination condition must be a bool, not {}",
                                   model_.type_name(type_of(value))));
    return;
  }
  if ((reads(value) & reads_action) != 0) {
    diagnostics_.error(span_of(*decl.condition),
                       "the termination condition reads 'action'; it is a condition on the "
                       "state a transition reaches, so it may read sensors only");
    return;
  }
  if ((reads(value) & reads_previous) != 0) {
    diagnostics_.error(span_of(*decl.condition),
                       "the termination condition reads 'prev' or 'became'; it is a condition on "
                       "the state a transition reaches alone, so that an environment's end can be "
                       "checked against it on any observation");
    return;
  }
  if (within_limits(value, span_of(*decl.condition), "the termination condition") &&
      check_divisions(value)) {
    model_.termination_kind = Model::Termination::when;
    model_.termination = value;
    Evaluator evaluator(model_);
    bool uses_action = false;
    collect_slots(value, evaluator, model_.termination_slots, uses_action);
    std::sort(model_.termination_slots.begin(), model_.termination_slots.end());
  }
}

}  // namespace rewardc::analyzer::resolver_detail
