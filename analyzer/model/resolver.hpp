// Internal to the resolver, which is split by concept over the .cpp files of this directory:
// the class they all implement and the limits and helpers they share. Include only from those.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "grammar/ast.hpp"
#include "grammar/diagnostics.hpp"

// Not a public interface: `resolve()` in resolve.hpp is the resolver's only entry.
namespace rewardc::analyzer::resolver_detail {

namespace x3 = boost::spirit::x3;

// Bounds that keep every later phase's work and memory proportional to the spec.
inline constexpr std::int64_t max_slots = std::int64_t{1} << 20;
inline constexpr std::int64_t max_domain_size = std::int64_t{1} << 31;
inline constexpr std::int64_t max_sum_range = std::int64_t{1} << 20;
inline constexpr std::int64_t max_index_checks = std::int64_t{1} << 24;
inline constexpr std::int64_t max_expanded_nodes = 1'000'000;
// IR nodes the resolver may make in all: each use of a parametric let makes its body anew, so
// lets that use each other twice over would otherwise grow the IR exponentially.
inline constexpr std::size_t max_model_nodes = 2'000'000;
// Boxes (ranges of the values a divisor and its guards read) one division check may try.
inline constexpr std::int64_t max_division_checks = std::int64_t{1} << 20;
// Node evaluations that all division checks of a spec may spend together, so that large
// divisors or many divisions cannot make the check run for minutes.
inline constexpr std::int64_t max_division_work = std::int64_t{1} << 25;
// Node evaluations allowed for computing one constant, or for checking one index for every
// value of its binders.
inline constexpr std::int64_t max_evaluation_work = std::int64_t{1} << 26;
// Work estimates saturate here, far above every bound they are compared with.
inline constexpr std::int64_t work_ceiling = std::int64_t{1} << 40;
// Every phase walks the IR recursively; this bounds the stack it needs.
inline constexpr std::int32_t max_ir_depth = 2500;
// Declared names (each action of an action list counts as one) and sensor declarations:
// each costs tables, look-ups, report rows and generated code; arrays and sums scale a spec.
inline constexpr std::size_t max_declarations = 10'000;
inline constexpr std::size_t max_sensors = 4096;

using ast::span_of;

inline bool is_numeric(const Type& type) {
  return type.kind == TypeKind::number || type.kind == TypeKind::boolean;
}

inline std::string format_number(double value) {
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
  has_division = 8,
  reads_previous = 16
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
  enum class NameKind { constant, const_array, sensor, let, parametric_let, action, failed };
  struct GlobalName {
    NameKind kind;
    std::int32_t index;
    Span span;
  };
  // A sum binder, or a parametric let's parameter (binder -1) bound to its argument.
  struct Local {
    std::string name;
    std::int32_t binder;
    ExprId value = no_expr;
    Span span = {};
  };
  // A `let NAME(params) = ...`: its body is resolved anew at each use.
  struct ParametricLet {
    const ast::LetDecl* decl = nullptr;
    bool used = false;
  };

  // ---- Declarations (declarations.cpp; declare_global and check_local_name: resolve.cpp)
  void declare_task(const ast::TaskDecl& decl);
  void declare_const(const ast::ConstDecl& decl);
  void declare_const_array(const ast::ConstArrayDecl& decl);
  void declare_parametric_let(const ast::LetDecl& decl);
  void declare_sensor(const ast::SensorDecl& decl);
  void declare_actions(const ast::ActionDecl& decl);
  void declare_let(const ast::LetDecl& decl);
  void declare_reward(const ast::RewardDecl& decl);
  void declare_termination(const ast::TerminationDecl& decl);
  // A declaration a spec has at most once: records the first, refuses the next with a note at
  // the first.
  bool first_of_its_kind(std::optional<Span>& first, Span at, const char* message,
                         const char* note);
  // The reward's and the termination condition's bounds on size and evaluation work.
  bool within_limits(ExprId value, Span at, std::string_view what);
  void resolve_depends(std::int32_t sensor, const ast::SensorDecl& decl);
  bool declare_global(const ast::Identifier& name, NameKind kind, std::int32_t index);
  bool check_local_name(const ast::Identifier& name);
  std::optional<Domain> resolve_domain(const ast::Domain& domain);
  std::int32_t intern_enumeration(const ast::EnumDomain& domain);

  // ---- Expressions (resolve, resolve_name, resolve_sensor: expressions.cpp; is_contextual,
  // report_undeclared_use: resolve.cpp; the others: operators.cpp)
  ExprId resolve(const ast::Expr& expr, Place place, std::optional<Type> context = {});
  ExprId resolve_name(const ast::NameRef& ref, Place place, std::optional<Type> context);
  ExprId resolve_sensor(const ast::NameRef& ref, std::int32_t sensor, Place place);
  ExprId resolve_element(const ast::NameRef& ref, std::int32_t array, Place place);
  ExprId resolve_let_use(const ast::NameRef& ref, const GlobalName& global, Place place);
  ExprId resolve_parameter(const ast::NameRef& ref, const Local& local, Place place,
                           bool in_bounds);
  ExprId compare_enumerations(ast::BinaryOp op, Span span, ExprId left, ExprId right);
  ExprId resolve_chain(const ast::Chain& chain, Place place);
  ExprId resolve_binary(ast::BinaryOp op, Span span, ExprId left, ExprId right, Span left_span,
                        Span right_span);
  ExprId resolve_comparison(const ast::Expr& left, ast::BinaryOp op, const ast::Expr& right,
                            Span span, Place place);
  ExprId resolve_if(const ast::If& node, Place place);
  ExprId resolve_call(const ast::Call& call, Place place);
  ExprId resolve_previous(const ast::Call& call, Place place);
  ExprId resolve_sum(const ast::Sum& sum, Place place);
  bool is_contextual(const ast::Expr& expr) const;
  bool report_undeclared_use(const ast::Identifier& name);

  // ---- Nodes (resolve.cpp)
  ExprId add(Node node);
  Type type_of(ExprId id) const { return model_.node(id).type; }
  std::uint8_t reads(ExprId id) const { return reads_[static_cast<std::size_t>(id)]; }
  std::int64_t expanded_size(ExprId id) const { return sizes_[static_cast<std::size_t>(id)]; }
  // Node evaluations needed to evaluate an expression once: like the expanded size, but a sum
  // counts its body once for each value of its binder.
  std::int64_t work(ExprId id) const { return works_[static_cast<std::size_t>(id)]; }

  bool check_depth(ExprId id);

  // ---- Constant evaluation (constant_evaluation.cpp)
  std::optional<double> constant_value(const ast::Expr& expr, const char* what);
  std::optional<std::int32_t> constant_integer(const ast::Expr& expr, const char* what);
  std::optional<double> evaluate_constant(ExprId id);

  // ---- Index checks (index_check.cpp)
  bool check_index_ranges(ExprId index, Span span, std::int32_t sensor, std::size_t dimension);
  // The same for any array: `name`'s indices run from low to high.
  bool check_index_ranges(ExprId index, Span span, const std::string& name, std::int64_t low,
                          std::int64_t high);
  void collect_binders(ExprId id, std::vector<std::int32_t>& binders) const;
  std::string describe_binders(const std::vector<std::int32_t>& binders,
                               const std::vector<std::int32_t>& values) const;

  // ---- Division checks (division_check.cpp)
  bool check_divisions(ExprId root);  // false when it reported an error
  void check_divisions_in(ExprId id, std::vector<std::pair<ExprId, bool>>& conditions);
  void check_divisor(ExprId division, std::vector<std::pair<ExprId, bool>> conditions);
  void collect_slots(ExprId id, Evaluator& evaluator, std::vector<SlotId>& slots,
                     bool& uses_action);
  // Where a division's diagnostics point: from its `/` through its divisor.
  Span division_span(ExprId division) const;
  std::string describe_reads(const std::vector<SlotId>& slots, bool uses_action) const;

  // resolve.cpp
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
  std::optional<Span> termination_span_;
  std::vector<std::pair<std::int32_t, const ast::SensorDecl*>> pending_depends_;
  // Const, sensor, let and action names of the whole spec, where each is first declared.
  std::unordered_map<std::string, Span> declared_anywhere_;
  // The let whose value is being resolved.
  const ast::Identifier* defining_ = nullptr;
  // While a parametric let's body is resolved at a use: globals declared at or after this
  // offset are not visible to it (a let sees only earlier declarations).
  std::optional<std::uint32_t> visible_before_;
  std::vector<ParametricLet> parametric_lets_;
  bool reported_node_limit_ = false;
  // Each division node's `/` through its divisor, as written (resolve_chain).
  std::unordered_map<ExprId, Span> division_spans_;
  // Divisions already checked, each with the guards it was checked under.
  std::set<std::pair<ExprId, std::vector<std::pair<ExprId, bool>>>> checked_divisions_;
  std::int64_t division_work_left_ = max_division_work;
  std::size_t sensor_declarations_ = 0;
};

}  // namespace rewardc::analyzer::resolver_detail
