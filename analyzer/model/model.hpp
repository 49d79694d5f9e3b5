// The resolved spec: sensors laid out as flat observation slots, actions, constants, and the
// reward as a typed expression IR over those slots. Every later phase reads this.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "grammar/span.hpp"

namespace rewardc::analyzer {

using ast::Span;

using ExprId = std::int32_t;
using SlotId = std::int32_t;
inline constexpr ExprId no_expr = -1;

enum class DomainKind : std::uint8_t { boolean, integer, enumeration };

// The values a slot can hold, as they appear in an observation: bools are 0 and 1,
// integers are themselves, enumeration members are their ordinals. So every domain is the
// integer interval [low, high].
struct Domain {
  DomainKind kind = DomainKind::boolean;
  std::int32_t low = 0;
  std::int32_t high = 1;
  std::int32_t enumeration = -1;  // index into Model::enumerations

  std::int64_t size() const { return std::int64_t{high} - std::int64_t{low} + 1; }
};

// Enumerations are structural: two sensors declared with the same members in the same order
// share one enumeration, so their values compare.
struct Enumeration {
  std::vector<std::string> members;
};

struct Dimension {
  std::string index_name;  // empty when the dimension's index is not named
  std::int32_t low = 0;
  std::int32_t high = 0;

  std::int32_t size() const { return high - low + 1; }
};

struct Sensor {
  std::string name;
  Span span;
  std::vector<Dimension> dimensions;  // empty for a scalar sensor
  Domain domain;
  bool latched = false;
  // `static`: constant within an episode, so its next value depends on nothing else (it has
  // an empty clause: has_depends, and its slots depend on no slot).
  bool is_static = false;
  bool has_depends = false;  // declared with a `depends on` clause, or static
  SlotId first_slot = 0;
  std::int32_t slot_count = 1;
};

// One element of a sensor: one integer of the flat observation.
struct Slot {
  std::string name;  // `road[-1][0]`, or the sensor's name for a scalar
  std::int32_t sensor = 0;
  std::vector<std::int32_t> index;  // one value per dimension
  Domain domain;
  // The slots whose values (besides this slot's own and the action) can influence its next
  // value; only meaningful when the sensor has_depends. Sorted, without duplicates.
  std::vector<SlotId> depends_on;
};

struct Const {
  std::string name;
  Span span;
  double value = 0;
  bool overridden = false;  // set from the command line (-D)
};

// `const W[4] = {1, 2, 3, 4};`: indexed from 0; `-D 'W={...}'` replaces all its values.
struct ConstArray {
  std::string name;
  Span span;
  std::vector<double> values;
  bool overridden = false;

  // The smallest and largest value, for interval arithmetic.
  double low() const;
  double high() const;
};

struct Action {
  std::string name;
  Span span;
};

enum class TypeKind : std::uint8_t { number, boolean, enumeration, action };

struct Type {
  TypeKind kind = TypeKind::number;
  std::int32_t enumeration = -1;

  friend bool operator==(const Type&, const Type&) = default;
};

// A `sum` binder: ranges are constant, so a binder is a loop variable over [low, high].
struct Binder {
  std::string name;
  Span span;
  std::int32_t low = 0;
  std::int32_t high = 0;
};

enum class Op : std::uint8_t {
  constant,      // value
  slot,          // index = slot
  indexed_slot,  // index = sensor; operands = one index expression per dimension
  binder,        // index = binder
  action,        // the action just taken (its ordinal)
  negate,
  logical_not,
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
  logical_and,  // short-circuit
  logical_or,   // short-circuit
  select,       // operands = condition, then, else
  min,
  max,
  abs,
  sum,  // index = binder; operands = body; adds the body's values for low .. high in order
  all,  // index = binder; operands = bool body; true when it is true for every value (empty: true)
  any,  // index = binder; operands = bool body; true when it is true for some value (empty: false)
  element,   // index = const array; operands = the index expression (reads no slot)
  previous,  // operands = an expression over sensors, read on the previous observation (on an
             // episode's first observation, which has none, on that observation itself)
};

// The ops that bind a binder over its range for their body (operand 0).
inline bool binds_binder(Op op) {
  return op == Op::sum || op == Op::all || op == Op::any;
}

// One node of the expression IR. Nodes live in Model::nodes and refer to their operands by
// index; a `let` is one subtree that every use refers to.
struct Node {
  Op op = Op::constant;
  Type type;
  Span span;
  double value = 0;  // constant: the value (bools 0/1, members and actions as ordinals)
  std::int32_t index = -1;
  std::vector<ExprId> operands;
};

struct Let {
  std::string name;
  Span span;
  ExprId value = no_expr;
};

struct Model {
  std::string task;
  Span task_span;
  std::vector<Const> consts;
  std::vector<ConstArray> const_arrays;
  std::vector<Enumeration> enumerations;
  std::vector<Sensor> sensors;
  std::vector<Slot> slots;
  std::vector<Action> actions;
  std::vector<Let> lets;
  std::vector<Binder> binders;
  std::vector<Node> nodes;
  ExprId reward = no_expr;
  // The reward reads the observation before the transition (prev, became): whoever evaluates
  // it along an episode must keep that observation.
  bool reads_previous = false;
  // When an episode ends: `terminates when COND` (termination, a bool over the state
  // reached), `terminates never`, or, undeclared, whenever the environment says.
  enum class Termination : std::uint8_t { undeclared, when, never };
  Termination termination_kind = Termination::undeclared;
  ExprId termination = no_expr;
  std::vector<SlotId> termination_slots;  // the slots the condition reads, sorted
  Span termination_span;

  const Node& node(ExprId id) const { return nodes[static_cast<std::size_t>(id)]; }

  std::optional<std::int32_t> find_sensor(std::string_view name) const;
  std::optional<std::int32_t> find_action(std::string_view name) const;
  // The slot of a sensor element; nothing when the index is out of range or has the wrong
  // number of dimensions.
  std::optional<SlotId> find_slot(std::int32_t sensor, std::span<const std::int32_t> index) const;
  // A slot's value from its text: `true`/`false` for bools, an integer, or a member name.
  std::optional<std::int32_t> parse_value(SlotId slot, std::string_view text) const;
  // The text of a slot's value, the inverse of parse_value.
  std::string format_value(SlotId slot, std::int32_t value) const;
  // The slots' names as a spec writes them (`visited[3]`), in the order given.
  std::vector<std::string> slot_names(std::span<const SlotId> ids) const;
  // A human-readable name of a type, for messages.
  std::string type_name(const Type& type) const;
};

}  // namespace rewardc::analyzer
