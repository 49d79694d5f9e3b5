#include "analyzer/resolve.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include <fmt/format.h>

#include "analyzer/evaluator.hpp"

namespace rewardc::analyzer {

namespace {

namespace x3 = boost::spirit::x3;

// Bounds that keep every later phase's work and memory proportional to the spec.
constexpr std::int64_t max_slots = std::int64_t{1} << 20;
constexpr std::int64_t max_domain_size = std::int64_t{1} << 31;
constexpr std::int64_t max_sum_range = std::int64_t{1} << 20;
constexpr std::int64_t max_index_checks = std::int64_t{1} << 24;
constexpr std::int64_t max_expanded_nodes = 1'000'000;
constexpr std::int64_t max_division_checks = std::int64_t{1} << 20;
// Node evaluations that all division checks of a spec may spend together, so that large
// divisors or many divisions cannot make the check run for minutes.
constexpr std::int64_t max_division_work = std::int64_t{1} << 25;
// Node evaluations allowed for computing one constant, or for checking one index for every
// value of its binders.
constexpr std::int64_t max_evaluation_work = std::int64_t{1} << 26;
// Work estimates saturate here, far above every bound they are compared with.
constexpr std::int64_t work_ceiling = std::int64_t{1} << 40;
// Every phase walks the IR recursively; this bounds the stack it needs.
constexpr std::int32_t max_ir_depth = 2500;
// Declared names (each action of an action list counts as one) and sensor declarations:
// each costs tables, look-ups, report rows and generated code; arrays and sums scale a spec.
constexpr std::size_t max_declarations = 10'000;
constexpr std::size_t max_sensors = 4096;

using ast::span_of;

Span join(Span a, Span b) {
  return {std::min(a.begin, b.begin), std::max(a.end, b.end)};
}

bool is_numeric(const Type& type) {
  return type.kind == TypeKind::number || type.kind == TypeKind::boolean;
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

std::string format_number(double value) {
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    return fmt::format("{}", static_cast<std::int64_t>(value));
  }
  return fmt::format("{}", value);
}

// Steps a mixed-radix counter of `n` digits, the last fastest: `digit(i)` is a reference to
// digit i and `bounds(i)` its inclusive {low, high}. Wraps every digit to its low.
template <typename Digit, typename Bounds>
void step_counter(std::size_t n, Digit digit, Bounds bounds) {
  for (std::size_t i = n; i-- > 0;) {
    auto [low, high] = bounds(i);
    std::int32_t& value = digit(i);
    if (value < high) {
      ++value;
      return;
    }
    value = low;
  }
}

// What a node reads, propagated from its operands when it is made, so that questions like
// "is this constant?" cost nothing even where `let`s are shared many times.
// `has_division`: the node or an operand divides, so the division check must look inside.
enum Reads : std::uint8_t {
  reads_sensor = 1,
  reads_action = 2,
  reads_binder = 4,
  has_division = 8
};

// Where an expression appears decides what it may read.
enum class Place { reward, constant, index, depends_index };

class Resolver {
 public:
  Resolver(const std::vector<ConstOverride>& overrides, grammar::Diagnostics& diagnostics)
      : overrides_(overrides), diagnostics_(diagnostics) {}

  std::optional<Model> run(const ast::Spec& spec);

 private:
  // `failed`: a declaration with errors; uses of it report nothing more.
  enum class NameKind { constant, sensor, let, action, failed };
  struct GlobalName {
    NameKind kind;
    std::int32_t index;
    Span span;
  };
  struct Local {
    std::string name;
    std::int32_t binder;
  };

  // ---- Declarations
  void declare_task(const ast::TaskDecl& decl);
  void declare_const(const ast::ConstDecl& decl);
  void declare_sensor(const ast::SensorDecl& decl);
  void declare_actions(const ast::ActionDecl& decl);
  void declare_let(const ast::LetDecl& decl);
  void declare_reward(const ast::RewardDecl& decl);
  void resolve_depends(std::int32_t sensor, const ast::SensorDecl& decl);
  bool declare_global(const ast::Identifier& name, NameKind kind, std::int32_t index);
  bool check_local_name(const ast::Identifier& name);
  std::optional<Domain> resolve_domain(const ast::Domain& domain);
  std::int32_t intern_enumeration(const ast::EnumDomain& domain);

  // ---- Expressions
  ExprId resolve(const ast::Expr& expr, Place place, std::optional<Type> context = {});
  ExprId resolve_name(const ast::NameRef& ref, Place place, std::optional<Type> context);
  ExprId resolve_sensor(const ast::NameRef& ref, std::int32_t sensor, Place place);
  ExprId resolve_chain(const ast::Chain& chain, Place place);
  ExprId resolve_binary(ast::BinaryOp op, Span span, ExprId left, ExprId right, Span left_span,
                        Span right_span);
  ExprId resolve_comparison(const ast::Expr& left, ast::BinaryOp op, const ast::Expr& right,
                            Span span, Place place);
  ExprId resolve_if(const ast::If& node, Place place);
  ExprId resolve_call(const ast::Call& call, Place place);
  ExprId resolve_sum(const ast::Sum& sum, Place place);
  bool is_contextual(const ast::Expr& expr) const;
  bool report_undeclared_use(const ast::Identifier& name);

  ExprId add(Node node);
  Type type_of(ExprId id) const { return model_.node(id).type; }
  std::uint8_t reads(ExprId id) const { return reads_[static_cast<std::size_t>(id)]; }
  std::int64_t expanded_size(ExprId id) const { return sizes_[static_cast<std::size_t>(id)]; }
  // Node evaluations needed to evaluate an expression once: like the expanded size, but a sum
  // counts its body once for each value of its binder.
  std::int64_t work(ExprId id) const { return works_[static_cast<std::size_t>(id)]; }

  bool check_depth(ExprId id);

  // ---- Constant evaluation
  std::optional<double> constant_value(const ast::Expr& expr, const char* what);
  std::optional<std::int32_t> constant_integer(const ast::Expr& expr, const char* what);
  std::optional<double> evaluate_constant(ExprId id);
  bool check_index_ranges(ExprId index, Span span, std::int32_t sensor, std::size_t dimension);
  void collect_binders(ExprId id, std::vector<std::int32_t>& binders) const;
  std::string describe_binders(const std::vector<std::int32_t>& binders,
                               const std::vector<std::int32_t>& values) const;

  // ---- Division checks
  bool check_divisions(ExprId root);  // false when it reported an error
  void check_divisions_in(ExprId id, std::vector<std::pair<ExprId, bool>>& conditions);
  void check_divisor(const Node& division, std::vector<std::pair<ExprId, bool>>& conditions);
  void collect_slots(ExprId id, Evaluator& evaluator, std::vector<SlotId>& slots,
                     bool& uses_action);

  std::vector<std::string> visible_names() const;

  const std::vector<ConstOverride>& overrides_;
  grammar::Diagnostics& diagnostics_;
  Model model_;
  std::vector<std::uint8_t> reads_;
  std::vector<std::int64_t> sizes_;
  std::vector<std::int64_t> works_;
  std::vector<std::int32_t> depths_;
  std::unordered_map<std::string, GlobalName> globals_;
  // Member name -> the enumerations that have it, with where it was first declared.
  std::unordered_map<std::string, std::vector<std::pair<std::int32_t, Span>>> members_;
  std::vector<Local> locals_;
  // While the bounds of a sum are resolved: how many of locals_ (from the front) they may not
  // use.
  std::size_t bound_locals_ = 0;
  std::vector<bool> override_used_;
  std::optional<Span> task_span_;
  std::optional<Span> reward_span_;
  std::vector<std::pair<std::int32_t, const ast::SensorDecl*>> pending_depends_;
  // Const, sensor, let and action names of the whole spec, where each is first declared.
  std::unordered_map<std::string, Span> declared_anywhere_;
  // The let whose value is being resolved.
  const ast::Identifier* defining_ = nullptr;
  // Divisions already checked, each with the guards it was checked under.
  std::set<std::pair<ExprId, std::vector<std::pair<ExprId, bool>>>> checked_divisions_;
  std::int64_t division_work_left_ = max_division_work;
  std::size_t sensor_declarations_ = 0;
};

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
  if (node.op == Op::sum) {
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
  }
  model_.nodes.push_back(std::move(node));
  reads_.push_back(flags);
  sizes_.push_back(size);
  works_.push_back(evaluation_work);
  depths_.push_back(depth);
  return static_cast<ExprId>(model_.nodes.size() - 1);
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
  if (ref == nullptr || !ref->get().indices.empty()) {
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

// ---- Constants ---------------------------------------------------------------------------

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

std::optional<double> Resolver::evaluate_constant(ExprId id) {
  Evaluator evaluator(model_);
  double value = evaluator.evaluate(id, {}, 0);
  return value;
}

std::optional<double> Resolver::constant_value(const ast::Expr& expr, const char* what) {
  ExprId id = resolve(expr, Place::constant);
  if (id == no_expr || !check_depth(id)) {
    return std::nullopt;
  }
  if (!is_numeric(type_of(id))) {
    diagnostics_.error(span_of(expr), fmt::format("{} must be a number, not {}", what,
                                                  model_.type_name(type_of(id))));
    return std::nullopt;
  }
  if (work(id) > max_evaluation_work) {
    diagnostics_.error(span_of(expr), fmt::format("{} would take more than {} operations to "
                                                  "compute; use smaller sums",
                                                  what, max_evaluation_work));
    return std::nullopt;
  }
  if (!check_divisions(id)) {
    return std::nullopt;
  }
  double value = *evaluate_constant(id);
  if (!std::isfinite(value)) {
    diagnostics_.error(span_of(expr), fmt::format("{} is not a finite number", what));
    return std::nullopt;
  }
  return value;
}

std::optional<std::int32_t> Resolver::constant_integer(const ast::Expr& expr, const char* what) {
  std::optional<double> value = constant_value(expr, what);
  if (!value) {
    return std::nullopt;
  }
  if (*value != std::floor(*value)) {
    diagnostics_.error(span_of(expr),
                       fmt::format("{} must be an integer, but it is {}", what, *value));
    return std::nullopt;
  }
  if (*value < std::numeric_limits<std::int32_t>::min() ||
      *value > std::numeric_limits<std::int32_t>::max()) {
    diagnostics_.error(span_of(expr),
                       fmt::format("{} is {}, outside the 32-bit range of sensor values", what,
                                   format_number(*value)));
    return std::nullopt;
  }
  return static_cast<std::int32_t>(*value);
}

// ---- Declarations ------------------------------------------------------------------------

void Resolver::declare_task(const ast::TaskDecl& decl) {
  if (task_span_) {
    auto& d = diagnostics_.error(decl.span, "a spec has one 'task' declaration");
    d.notes.push_back({*task_span_, "the task was declared here"});
    return;
  }
  task_span_ = decl.span;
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
      c.value = overrides_[i].value;
      c.overridden = true;
      override_used_[i] = true;
    }
  }
  auto index = static_cast<std::int32_t>(model_.consts.size());
  if (declare_global(decl.name, NameKind::constant, index)) {
    model_.consts.push_back(std::move(c));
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
  sensor.has_depends = !decl.depends_on.empty();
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

void Resolver::declare_let(const ast::LetDecl& decl) {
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
  if (reward_span_) {
    auto& d = diagnostics_.error(decl.span, "a spec has exactly one 'reward'");
    d.notes.push_back({*reward_span_, "the reward was declared here"});
    return;
  }
  reward_span_ = decl.span;
  ExprId value = resolve(decl.value, Place::reward);
  if (value == no_expr || !check_depth(value)) {
    return;
  }
  if (!is_numeric(type_of(value))) {
    diagnostics_.error(span_of(decl.value), fmt::format("the reward must be a number, not {}",
                                                        model_.type_name(type_of(value))));
    return;
  }
  if (expanded_size(value) > max_expanded_nodes) {
    diagnostics_.error(span_of(decl.value),
                       fmt::format("the reward expands to more than {} operations once its "
                                   "'let's are substituted",
                                   max_expanded_nodes));
    return;
  }
  if (work(value) > max_evaluation_work) {
    diagnostics_.error(span_of(decl.value),
                       fmt::format("evaluating the reward once would take more than {} "
                                   "operations; use smaller sums",
                                   max_evaluation_work));
    return;
  }
  if (check_divisions(value)) {
    model_.reward = value;
  }
}

// ---- Expressions -------------------------------------------------------------------------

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

void Resolver::collect_binders(ExprId id, std::vector<std::int32_t>& binders) const {
  if ((reads(id) & reads_binder) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  if (n.op == Op::binder) {
    if (std::find(binders.begin(), binders.end(), n.index) == binders.end()) {
      binders.push_back(n.index);
    }
    return;
  }
  if (n.op == Op::sum) {
    // The sum's own binder is bound inside it: only the others are free.
    std::vector<std::int32_t> inner;
    collect_binders(n.operands[0], inner);
    for (std::int32_t b : inner) {
      if (b != n.index && std::find(binders.begin(), binders.end(), b) == binders.end()) {
        binders.push_back(b);
      }
    }
    return;
  }
  for (ExprId operand : n.operands) {
    collect_binders(operand, binders);
  }
}

std::string Resolver::describe_binders(const std::vector<std::int32_t>& binders,
                                       const std::vector<std::int32_t>& values) const {
  std::vector<std::string> parts;
  for (std::size_t i = 0; i < binders.size(); ++i) {
    parts.push_back(fmt::format(
        "{} = {}", model_.binders[static_cast<std::size_t>(binders[i])].name, values[i]));
  }
  return fmt::format("{}", fmt::join(parts, ", "));
}

// Checks an index for every value of the binders it uses: integer and inside the dimension.
bool Resolver::check_index_ranges(ExprId index, Span span, std::int32_t sensor_id,
                                  std::size_t dimension) {
  const Sensor& sensor = model_.sensors[static_cast<std::size_t>(sensor_id)];
  const Dimension& dim = sensor.dimensions[dimension];
  if (!is_numeric(type_of(index))) {
    diagnostics_.error(
        span, fmt::format("an index must be a number, not {}", model_.type_name(type_of(index))));
    return false;
  }
  // An index that divides by zero would otherwise be reported as the index 'nan'.
  if (!check_divisions(index)) {
    return false;
  }
  std::vector<std::int32_t> binders;
  collect_binders(index, binders);
  std::int64_t combinations = 1;
  for (std::int32_t b : binders) {
    const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
    combinations *= std::max<std::int64_t>(0, std::int64_t{binder.high} - binder.low + 1);
    if (combinations > max_index_checks) {
      diagnostics_.error(span, fmt::format("this index would have to be checked for more than "
                                           "{} binder values; use smaller sum ranges",
                                           max_index_checks));
      return false;
    }
  }
  if (combinations == 0) {
    return true;
  }
  if (work(index) > max_evaluation_work / combinations) {
    diagnostics_.error(span, fmt::format("this index would take more than {} operations to check "
                                         "for every binder value; simplify it",
                                         max_evaluation_work));
    return false;
  }
  Evaluator evaluator(model_);
  std::vector<std::int32_t> values(binders.size());
  for (std::size_t i = 0; i < binders.size(); ++i) {
    values[i] = model_.binders[static_cast<std::size_t>(binders[i])].low;
  }
  for (std::int64_t k = 0; k < combinations; ++k) {
    for (std::size_t i = 0; i < binders.size(); ++i) {
      evaluator.set_binder(binders[i], values[i]);
    }
    double value = evaluator.evaluate(index, {}, 0);
    std::string when = binders.empty() ? "" : " when " + describe_binders(binders, values);
    if (value != std::floor(value)) {
      diagnostics_.error(
          span, fmt::format("index of '{}' is {}, not an integer{}", sensor.name, value, when));
      return false;
    }
    if (value < dim.low || value > dim.high) {
      diagnostics_.error(
          span, fmt::format("index {} is out of range {} .. {} of '{}'{}", format_number(value),
                            dim.low, dim.high, sensor.name, when));
      return false;
    }
    step_counter(
        binders.size(), [&](std::size_t i) -> std::int32_t& { return values[i]; },
        [&](std::size_t i) {
          const Binder& binder = model_.binders[static_cast<std::size_t>(binders[i])];
          return std::pair{binder.low, binder.high};
        });
  }
  return true;
}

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
    left = (left == no_expr || right == no_expr)
               ? no_expr
               : resolve_binary(operation.op, join(left_span, right_span), left, right, left_span,
                                right_span);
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

ExprId Resolver::resolve_call(const ast::Call& call, Place place) {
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
                           fmt::format("empty range {} .. {}: this sum is 0", *low, *high));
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

// ---- Division ---------------------------------------------------------------------------

bool Resolver::check_divisions(ExprId root) {
  std::size_t errors = diagnostics_.error_count();
  std::vector<std::pair<ExprId, bool>> conditions;
  check_divisions_in(root, conditions);
  return diagnostics_.error_count() == errors;
}

// Walks the expression with the conditions that hold on the way down (the branch of each
// `if`, the left side of `and`/`or`), so that a guarded division is accepted.
void Resolver::check_divisions_in(ExprId id, std::vector<std::pair<ExprId, bool>>& conditions) {
  if ((reads(id) & has_division) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  switch (n.op) {
    case Op::select: {
      check_divisions_in(n.operands[0], conditions);
      conditions.emplace_back(n.operands[0], true);
      check_divisions_in(n.operands[1], conditions);
      conditions.back().second = false;
      check_divisions_in(n.operands[2], conditions);
      conditions.pop_back();
      return;
    }
    case Op::logical_and:
    case Op::logical_or: {
      check_divisions_in(n.operands[0], conditions);
      conditions.emplace_back(n.operands[0], n.op == Op::logical_and);
      check_divisions_in(n.operands[1], conditions);
      conditions.pop_back();
      return;
    }
    default:
      break;
  }
  for (ExprId operand : n.operands) {
    check_divisions_in(operand, conditions);
  }
  // A let used many times is one node: check it once for each set of guards.
  if (n.op == Op::divide && checked_divisions_.emplace(id, conditions).second) {
    check_divisor(n, conditions);
  }
}

void Resolver::collect_slots(ExprId id, Evaluator& evaluator, std::vector<SlotId>& slots,
                             bool& uses_action) {
  std::uint8_t flags = reads(id);
  if ((flags & (reads_sensor | reads_action)) == 0) {
    return;
  }
  const Node& n = model_.node(id);
  if (n.op == Op::action) {
    uses_action = true;
    return;
  }
  if (n.op == Op::slot || n.op == Op::indexed_slot) {
    SlotId slot = n.index;
    if (n.op == Op::indexed_slot) {
      std::vector<std::int32_t> index;
      for (ExprId e : n.operands) {
        index.push_back(static_cast<std::int32_t>(evaluator.evaluate(e, {}, 0)));
      }
      slot = *model_.find_slot(n.index, index);
    }
    if (std::find(slots.begin(), slots.end(), slot) == slots.end()) {
      slots.push_back(slot);
    }
    return;
  }
  if (n.op == Op::sum) {
    // A sum reads its body's slots for every value of its binder.
    const Binder& binder = model_.binders[static_cast<std::size_t>(n.index)];
    for (std::int32_t v = binder.low; v <= binder.high; ++v) {
      evaluator.set_binder(n.index, v);
      collect_slots(n.operands[0], evaluator, slots, uses_action);
    }
    return;
  }
  for (ExprId operand : n.operands) {
    collect_slots(operand, evaluator, slots, uses_action);
  }
}

// A divisor that can be zero where the division is evaluated is an error. Decided by trying
// every value of what the divisor and its guards read (binders, sensors, the action).
void Resolver::check_divisor(const Node& division,
                             std::vector<std::pair<ExprId, bool>>& conditions) {
  ExprId divisor = division.operands[1];
  const Span where = model_.node(divisor).span;
  // Evaluating the divisor and its guards once, and collecting what they read, costs at most
  // their expanded size.
  std::int64_t cost = 1 + work(divisor);
  for (const auto& condition : conditions) {
    cost = std::min(cost + work(condition.first), work_ceiling);
  }
  auto out_of_work = [&](std::int64_t work) {
    if (work <= division_work_left_) {
      division_work_left_ -= work;
      return false;
    }
    diagnostics_.warning(where,
                         "could not check that this divisor is never zero: the check would "
                         "take too long; guard it with 'if'");
    return true;
  };
  if (out_of_work(static_cast<std::int64_t>(model_.slots.size()))) {
    return;
  }
  std::vector<std::int32_t> binders;
  collect_binders(divisor, binders);
  for (const auto& condition : conditions) {
    collect_binders(condition.first, binders);
  }
  std::int64_t binder_combinations = 1;
  for (std::int32_t b : binders) {
    const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
    binder_combinations *= std::max<std::int64_t>(0, std::int64_t{binder.high} - binder.low + 1);
    if (binder_combinations > max_division_checks) {
      break;
    }
  }
  std::vector<std::int32_t> binder_values(binders.size());
  for (std::size_t i = 0; i < binders.size(); ++i) {
    binder_values[i] = model_.binders[static_cast<std::size_t>(binders[i])].low;
  }
  std::vector<std::int32_t> observation(model_.slots.size());
  for (std::size_t s = 0; s < model_.slots.size(); ++s) {
    observation[s] = model_.slots[s].domain.low;
  }
  Evaluator evaluator(model_);
  std::int64_t budget = max_division_checks;
  for (std::int64_t b = 0; b < binder_combinations; ++b) {
    for (std::size_t i = 0; i < binders.size(); ++i) {
      evaluator.set_binder(binders[i], binder_values[i]);
    }
    if (out_of_work(cost)) {
      return;
    }
    std::vector<SlotId> slots;
    bool uses_action = false;
    collect_slots(divisor, evaluator, slots, uses_action);
    for (const auto& condition : conditions) {
      collect_slots(condition.first, evaluator, slots, uses_action);
    }
    std::int64_t points = uses_action ? static_cast<std::int64_t>(model_.actions.size()) : 1;
    for (SlotId s : slots) {
      points *= model_.slots[static_cast<std::size_t>(s)].domain.size();
      if (points > budget) {
        break;
      }
    }
    if (points > budget) {
      diagnostics_.warning(where,
                           "could not check that this divisor is never zero: it reads "
                           "too many sensor values; guard it with 'if'");
      return;
    }
    budget -= points;
    if (out_of_work(points > division_work_left_ / cost ? division_work_left_ + 1
                                                        : points * cost)) {
      return;
    }
    for (SlotId s : slots) {
      observation[static_cast<std::size_t>(s)] =
          model_.slots[static_cast<std::size_t>(s)].domain.low;
    }
    std::int32_t action = 0;
    for (std::int64_t p = 0; p < points; ++p) {
      bool reached = true;
      for (const auto& [condition, holds] : conditions) {
        if ((evaluator.evaluate(condition, observation, action) != 0) != holds) {
          reached = false;
          break;
        }
      }
      if (reached && evaluator.evaluate(divisor, observation, action) == 0) {
        std::vector<std::string> witness;
        for (std::size_t i = 0; i < binders.size(); ++i) {
          witness.push_back(fmt::format("{} = {}",
                                        model_.binders[static_cast<std::size_t>(binders[i])].name,
                                        binder_values[i]));
        }
        for (SlotId s : slots) {
          witness.push_back(
              fmt::format("{} = {}", model_.slots[static_cast<std::size_t>(s)].name,
                          model_.format_value(s, observation[static_cast<std::size_t>(s)])));
        }
        if (uses_action) {
          witness.push_back(
              fmt::format("action = {}", model_.actions[static_cast<std::size_t>(action)].name));
        }
        if (witness.empty()) {
          diagnostics_.error(where, "division by zero");
        } else {
          auto& d = diagnostics_.error(
              where, fmt::format("division by zero when {}", fmt::join(witness, ", ")));
          d.notes.push_back({std::nullopt,
                             "guard the division, as in 'if d != 0 then x / d "
                             "else 0'"});
        }
        return;
      }
      // Next point: the action varies fastest, then slots in order.
      if (uses_action && ++action < static_cast<std::int32_t>(model_.actions.size())) {
        continue;
      }
      action = 0;
      // The first slot is the fastest digit.
      auto slot_at = [&](std::size_t i) {
        return static_cast<std::size_t>(slots[slots.size() - 1 - i]);
      };
      step_counter(
          slots.size(), [&](std::size_t i) -> std::int32_t& { return observation[slot_at(i)]; },
          [&](std::size_t i) {
            const Domain& domain = model_.slots[slot_at(i)].domain;
            return std::pair{domain.low, domain.high};
          });
    }
    for (SlotId s : slots) {
      observation[static_cast<std::size_t>(s)] =
          model_.slots[static_cast<std::size_t>(s)].domain.low;
    }
    step_counter(
        binders.size(), [&](std::size_t i) -> std::int32_t& { return binder_values[i]; },
        [&](std::size_t i) {
          const Binder& binder = model_.binders[static_cast<std::size_t>(binders[i])];
          return std::pair{binder.low, binder.high};
        });
  }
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
          } else if constexpr (!std::is_same_v<T, ast::RewardDecl>) {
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
          } else if constexpr (std::is_same_v<T, ast::SensorDecl>) {
            declare_sensor(decl);
          } else if constexpr (std::is_same_v<T, ast::ActionDecl>) {
            declare_actions(decl);
          } else if constexpr (std::is_same_v<T, ast::LetDecl>) {
            declare_let(decl);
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
  for (std::size_t i = 0; i < overrides_.size(); ++i) {
    if (!override_used_[i]) {
      std::vector<std::string> names;
      for (const Const& c : model_.consts) {
        names.push_back(c.name);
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

}  // namespace

std::optional<Model> resolve(const ast::Spec& spec, const std::vector<ConstOverride>& overrides,
                             grammar::Diagnostics& diagnostics) {
  return Resolver(overrides, diagnostics).run(spec);
}

}  // namespace rewardc::analyzer
