#include "codegen/expression_emitter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "codegen/names.hpp"

namespace rewardc::codegen {

using analyzer::ExprId;
using analyzer::Node;
using analyzer::Op;
using analyzer::SlotId;

namespace {

// Sums in a split piece are unrolled so that every read's slot is known; beyond this many
// terms the piece is refused rather than written out.
constexpr std::int64_t unroll_limit = 4096;

const char* binary_operator(Op op) {
  switch (op) {
    case Op::add:
      return "+";
    case Op::subtract:
      return "-";
    case Op::multiply:
      return "*";
    case Op::divide:
      return "/";
    case Op::equal:
      return "==";
    case Op::not_equal:
      return "!=";
    case Op::less:
      return "<";
    case Op::less_equal:
      return "<=";
    case Op::greater:
      return ">";
    case Op::greater_equal:
      return ">=";
    default:
      return "?";
  }
}

}  // namespace

std::string double_literal(double value) {
  if (std::isnan(value)) {
    return "std::numeric_limits<double>::quiet_NaN()";
  }
  if (std::isinf(value)) {
    return value > 0 ? "std::numeric_limits<double>::infinity()"
                     : "(-std::numeric_limits<double>::infinity())";
  }
  if (value == 0) {
    return std::signbit(value) ? "(-0.0)" : "0.0";
  }
  std::string text;
  if (value == std::floor(value) && std::fabs(value) < 1e15) {
    text = fmt::format("{}.0", static_cast<std::int64_t>(std::fabs(value)));
  } else {
    text = fmt::format("{:a}", std::fabs(value));  // exact: every bit of the mantissa
  }
  return value < 0 ? "(-" + text + ")" : text;
}

ExpressionEmitter::ExpressionEmitter(const analyzer::Model& model,
                                     const std::vector<std::int32_t>& pin_values)
    : model_(model), evaluator_(model), pins_(pin_values), let_of_node_(model.nodes.size(), -1) {
  for (std::size_t l = 0; l < model.lets.size(); ++l) {
    // An alias (`let bonus = base;`) shares its value's node with the let it names: the node
    // stays the first let's, which is declared, and emitted, before every alias of it.
    std::int32_t& owner = let_of_node_[static_cast<std::size_t>(model.lets[l].value)];
    if (owner < 0) {
      owner = static_cast<std::int32_t>(l);
    }
  }
  // One pass in node order: the resolver adds a node after its operands, and a node shared by
  // several parents (became(b) reads b twice) is visited once.
  std::vector<bool> reads_previous(model.nodes.size(), false);
  for (std::size_t id = 0; id < model.nodes.size(); ++id) {
    const Node& n = model.nodes[id];
    bool reads = n.op == Op::previous;
    for (ExprId operand : n.operands) {
      if (static_cast<std::size_t>(operand) >= id) {
        throw std::logic_error("an IR node's operand comes after it");
      }
      reads = reads || reads_previous[static_cast<std::size_t>(operand)];
    }
    reads_previous[id] = reads;
  }
  for (const analyzer::Let& let : model.lets) {
    let_reads_previous_.push_back(reads_previous[static_cast<std::size_t>(let.value)]);
  }
  reset_scope();
}

void ExpressionEmitter::reset_scope() {
  known_.assign(model_.binders.size(), std::nullopt);
  runtime_.assign(model_.binders.size(), false);
  pin_mode_ = false;
  family_ = nullptr;
  member_pins_.clear();
  emitting_let_ = -1;
  in_previous_ = false;
}

std::string ExpressionEmitter::binder_variable(std::int32_t binder) {
  return fmt::format("b{}", binder);
}

std::string ExpressionEmitter::reward() {
  reset_scope();
  return emit(model_.reward);
}

std::string ExpressionEmitter::expression(analyzer::ExprId id) {
  reset_scope();
  return emit(id);
}

std::string ExpressionEmitter::let_value(std::int32_t let) {
  reset_scope();
  emitting_let_ = let;
  std::string text = emit(model_.lets[static_cast<std::size_t>(let)].value);
  emitting_let_ = -1;
  return text;
}

std::string ExpressionEmitter::piece(const analyzer::Term& term, const analyzer::Piece& piece,
                                     const analyzer::Family* family,
                                     const std::vector<const std::vector<SlotId>*>& member_pins) {
  enter_term(term, family);
  member_pins_ = member_pins;
  pin_mode_ = !piece.pinned.empty() ||
              std::any_of(member_pins.begin(), member_pins.end(),
                          [](const std::vector<SlotId>* pins) { return !pins->empty(); });
  std::string text = apply_scale(term, piece, emit(term.expr));
  reset_scope();
  return text;
}

std::string ExpressionEmitter::scaled(const analyzer::Term& term, const analyzer::Piece& piece,
                                      const analyzer::Family* family, const std::string& value) {
  enter_term(term, family);
  std::string text = apply_scale(term, piece, value);
  reset_scope();
  return text;
}

void ExpressionEmitter::enter_term(const analyzer::Term& term, const analyzer::Family* family) {
  reset_scope();
  auto is_axis = [&](std::int32_t binder) {
    return family != nullptr &&
           std::any_of(family->axes.begin(), family->axes.end(),
                       [&](const analyzer::FamilyAxis& axis) { return axis.binder == binder; });
  };
  for (const analyzer::Binding& b : term.bindings) {
    if (is_axis(b.binder)) {
      runtime_[static_cast<std::size_t>(b.binder)] = true;
    } else {
      known_[static_cast<std::size_t>(b.binder)] = b.value;
    }
  }
  family_ = family;
}

std::string ExpressionEmitter::apply_scale(const analyzer::Term& term, const analyzer::Piece& piece,
                                           std::string text) {
  for (const analyzer::ScaleStep& step : term.scale) {
    // A factor that depends on the family's binder is computed per member, as the evaluator
    // computed `value`; with every binder known it folds to that value.
    text =
        fmt::format("({} {} {})", text, step.divide ? "/" : "*",
                    step.expr != analyzer::no_expr ? emit(step.expr) : double_literal(step.value));
  }
  if (piece.multiplier != 1) {
    text = fmt::format("({} * {})", double_literal(piece.multiplier), text);
  }
  return text;
}

bool ExpressionEmitter::pinned_known(SlotId slot) const {
  if (!pin_mode_) {
    return false;
  }
  for (const auto* pins : member_pins_) {
    if (!std::binary_search(pins->begin(), pins->end(), slot)) {
      return false;
    }
  }
  return true;
}

template <typename SlotOf>
bool ExpressionEmitter::pinned_in_all(SlotOf slot_of) {
  std::size_t pinned = 0;
  for (std::size_t m = 0; m < member_pins_.size(); ++m) {
    SlotId s = slot_of(static_cast<std::int32_t>(m));
    const auto& pins = *member_pins_[m];
    pinned += std::binary_search(pins.begin(), pins.end(), s) ? 1 : 0;
  }
  if (pinned != 0 && pinned != member_pins_.size()) {
    throw NonUniformFamily{};
  }
  return pinned != 0;
}

template <typename SlotOf>
double ExpressionEmitter::member_pin_value(SlotOf slot_of) {
  std::int32_t value = pins_[static_cast<std::size_t>(slot_of(0))];
  for (std::size_t m = 1; m < member_pins_.size(); ++m) {
    if (pins_[static_cast<std::size_t>(slot_of(static_cast<std::int32_t>(m)))] != value) {
      throw NonUniformFamily{};
    }
  }
  return value;
}

bool ExpressionEmitter::foldable(ExprId id) {
  const Node& n = model_.node(id);
  switch (n.op) {
    case Op::constant:
      return true;
    case Op::action:
      return false;
    case Op::binder:
      return known_[static_cast<std::size_t>(n.index)].has_value();
    case Op::slot:
      return pin_mode_ && family_ == nullptr && pinned_known(n.index);
    case Op::indexed_slot: {
      if (!pin_mode_ || family_ != nullptr) {
        return false;
      }
      for (ExprId operand : n.operands) {
        if (!foldable(operand)) {
          return false;
        }
      }
      const analyzer::Sensor& sensor = model_.sensors[static_cast<std::size_t>(n.index)];
      std::int64_t offset = 0;
      for (std::size_t d = 0; d < n.operands.size(); ++d) {
        const analyzer::Dimension& dim = sensor.dimensions[d];
        offset = offset * dim.size() + (static_cast<std::int64_t>(fold(n.operands[d])) - dim.low);
      }
      return pinned_known(static_cast<SlotId>(sensor.first_slot + offset));
    }
    case Op::sum:
    case Op::all:
    case Op::any: {
      auto b = static_cast<std::size_t>(n.index);
      const analyzer::Binder& binder = model_.binders[b];
      std::optional<std::int32_t> saved = known_[b];
      bool result = true;
      if (pin_mode_) {
        // Pinned reads may depend on the binder's value: every value must fold.
        for (std::int32_t v = binder.low; v <= binder.high && result; ++v) {
          known_[b] = v;
          result = foldable(n.operands[0]);
        }
      } else {
        // Without pins no slot read folds, so the binder's value cannot matter.
        known_[b] = binder.low;
        result = foldable(n.operands[0]);
      }
      known_[b] = saved;
      return result;
    }
    default:
      for (ExprId operand : n.operands) {
        if (!foldable(operand)) {
          return false;
        }
      }
      return true;
  }
}

double ExpressionEmitter::fold(ExprId id) {
  for (std::size_t b = 0; b < known_.size(); ++b) {
    if (known_[b]) {
      evaluator_.set_binder(static_cast<std::int32_t>(b), *known_[b]);
    }
  }
  // Every slot a foldable expression reads is pinned, that is at its pin value.
  return evaluator_.evaluate(id, pins_, 0);
}

std::string ExpressionEmitter::read_slot(SlotId slot) {
  wrote_previous_ = wrote_previous_ || in_previous_;
  return fmt::format("static_cast<double>({}[{}])", observation(), slot);
}

std::string ExpressionEmitter::emit(ExprId id) {
  if (foldable(id)) {
    return double_literal(fold(id));
  }
  const Node& n = model_.node(id);
  std::int32_t let = let_of_node_[static_cast<std::size_t>(id)];
  if (let >= 0 && let != emitting_let_ && !pin_mode_) {
    const std::string name = cpp_name(model_.lets[static_cast<std::size_t>(let)].name);
    if (in_previous_) {
      // Inside prev the let's observation is the previous one (the resolver refuses prev
      // inside prev, so the let itself reads no prev).
      wrote_previous_ = true;
      return fmt::format("detail::let_{}(previous, action)", name);
    }
    if (let_reads_previous(let)) {
      wrote_previous_ = true;
      return fmt::format("detail::let_{}(obs, action, previous)", name);
    }
    return fmt::format("detail::let_{}(obs, action)", name);
  }
  auto operand = [&](std::size_t i) { return emit(n.operands[i]); };
  switch (n.op) {
    case Op::previous: {
      // The evaluator reads the operand's slots on the previous observation; nothing else
      // changes (the action is refused inside prev, binders keep their values).
      const bool saved = in_previous_;
      in_previous_ = true;
      std::string text = operand(0);
      in_previous_ = saved;
      return text;
    }
    case Op::constant:
      return double_literal(n.value);
    case Op::slot:
      if (pin_mode_ && family_ != nullptr && pinned_in_all([&](std::int32_t) { return n.index; })) {
        return double_literal(pins_[static_cast<std::size_t>(n.index)]);
      }
      return read_slot(n.index);
    case Op::indexed_slot:
      return emit_indexed(n);
    case Op::binder:
      return fmt::format("static_cast<double>({})", binder_variable(n.index));
    case Op::action:
      return "static_cast<double>(action)";
    case Op::negate:
      return fmt::format("(-{})", operand(0));
    case Op::logical_not:
      return fmt::format("({} != 0 ? 0.0 : 1.0)", operand(0));
    case Op::subtract: {
      std::string left = operand(0);
      if (left == "0.0" || left == "(-0.0)") {
        // g++ 12 folds `0.0 - (double)i` into `-(double)i`, which is -0.0 where the
        // evaluator computes +0.0; an out-of-line subtraction keeps IEEE's answer.
        return fmt::format("detail::subtract({}, {})", left, operand(1));
      }
      return fmt::format("({} - {})", left, operand(1));
    }
    case Op::add:
    case Op::multiply:
    case Op::divide:
      return fmt::format("({} {} {})", operand(0), binary_operator(n.op), operand(1));
    case Op::equal:
    case Op::not_equal:
    case Op::less:
    case Op::less_equal:
    case Op::greater:
    case Op::greater_equal:
      return fmt::format("({} {} {} ? 1.0 : 0.0)", operand(0), binary_operator(n.op), operand(1));
    case Op::logical_and:
      return fmt::format("({} != 0 && {} != 0 ? 1.0 : 0.0)", operand(0), operand(1));
    case Op::logical_or:
      return fmt::format("({} != 0 || {} != 0 ? 1.0 : 0.0)", operand(0), operand(1));
    case Op::select:
      return fmt::format("({} != 0 ? {} : {})", operand(0), operand(1), operand(2));
    case Op::min:
      return emit_list(n, "detail::min2");
    case Op::max:
      return emit_list(n, "detail::max2");
    case Op::abs:
      return fmt::format("std::fabs({})", operand(0));
    case Op::sum:
    case Op::all:
    case Op::any:
      return emit_loop(n);
    case Op::element:
      // A foldable index made the whole element a literal above.
      return fmt::format("detail::const_array_{}[static_cast<std::size_t>({})]", n.index,
                         operand(0));
  }
  return "0.0";
}

std::string ExpressionEmitter::emit_list(const Node& n, const char* helper) {
  // The evaluator folds left: result = op0, then result = helper(result, op_k).
  std::string text = emit(n.operands[0]);
  for (std::size_t i = 1; i < n.operands.size(); ++i) {
    text = fmt::format("{}({}, {})", helper, text, emit(n.operands[i]));
  }
  return text;
}

std::string ExpressionEmitter::emit_indexed(const Node& n) {
  const analyzer::Sensor& sensor = model_.sensors[static_cast<std::size_t>(n.index)];
  bool all_known = true;
  for (ExprId operand : n.operands) {
    all_known = all_known && foldable(operand);
  }
  if (all_known) {
    std::int64_t offset = 0;
    for (std::size_t d = 0; d < n.operands.size(); ++d) {
      const analyzer::Dimension& dim = sensor.dimensions[d];
      offset = offset * dim.size() + (static_cast<std::int64_t>(fold(n.operands[d])) - dim.low);
    }
    auto slot = static_cast<SlotId>(sensor.first_slot + offset);
    if (pin_mode_ && (family_ != nullptr ? pinned_in_all([&](std::int32_t) { return slot; })
                                         : pinned_known(slot))) {
      return double_literal(pins_[static_cast<std::size_t>(slot)]);
    }
    return read_slot(slot);
  }
  if (pin_mode_ && family_ != nullptr) {
    // The index moves with the member: ask each member whether its slot is pinned.
    auto slot_of = [&](std::int32_t m) {
      for (std::size_t b = 0; b < known_.size(); ++b) {
        if (known_[b]) {
          evaluator_.set_binder(static_cast<std::int32_t>(b), *known_[b]);
        }
      }
      for (std::size_t a = 0; a < family_->axes.size(); ++a) {
        evaluator_.set_binder(family_->axes[a].binder, family_->value(m, a));
      }
      std::int64_t offset = 0;
      for (std::size_t d = 0; d < n.operands.size(); ++d) {
        const analyzer::Dimension& dim = sensor.dimensions[d];
        auto index = static_cast<std::int64_t>(evaluator_.evaluate(n.operands[d], pins_, 0));
        offset = offset * dim.size() + (index - dim.low);
      }
      return static_cast<SlotId>(sensor.first_slot + offset);
    };
    if (pinned_in_all(slot_of)) {
      return double_literal(member_pin_value(slot_of));
    }
  }
  std::string offset;
  for (std::size_t d = 0; d < n.operands.size(); ++d) {
    const analyzer::Dimension& dim = sensor.dimensions[d];
    std::string index = foldable(n.operands[d])
                            ? fmt::format("{}", static_cast<std::int64_t>(fold(n.operands[d])))
                            : fmt::format("static_cast<std::int64_t>({})", emit(n.operands[d]));
    std::string term = fmt::format("({} - {})", index, std::int64_t{dim.low});
    offset = d == 0 ? term : fmt::format("({} * {} + {})", offset, dim.size(), term);
  }
  wrote_previous_ = wrote_previous_ || in_previous_;
  return fmt::format("static_cast<double>({}[static_cast<std::size_t>({} + {})])", observation(),
                     sensor.first_slot, offset);
}

// A sum, all or any: unrolled in a split piece (every read's slot is then known), else a loop
// over the binder in a C++ variable.
std::string ExpressionEmitter::emit_loop(const Node& n) {
  auto b = static_cast<std::size_t>(n.index);
  const analyzer::Binder& binder = model_.binders[b];
  const bool is_sum = n.op == Op::sum;
  const bool is_any = n.op == Op::any;
  if (binder.low > binder.high) {
    return is_sum || is_any ? "0.0" : "1.0";
  }
  std::optional<std::int32_t> saved_known = known_[b];
  bool saved_runtime = runtime_[b];
  std::string text;
  if (pin_mode_) {
    if (std::int64_t{binder.high} - binder.low + 1 > unroll_limit) {
      throw std::length_error("a split term's sum, all or any is too long to unroll");
    }
    std::vector<std::string> bodies;
    for (std::int32_t v = binder.low; v <= binder.high; ++v) {
      known_[b] = v;
      bodies.push_back(emit(n.operands[0]));
    }
    if (is_sum) {
      // The evaluator's order: the first term starts the sum, the others are added in turn.
      text = bodies.front();
      for (std::size_t k = 1; k < bodies.size(); ++k) {
        text = fmt::format("({} + {})", text, bodies[k]);
      }
    } else {
      // && and || stop where the evaluator stops; either way the result is 0 or 1.
      for (std::string& body : bodies) {
        body += " != 0";
      }
      text = fmt::format("({} ? 1.0 : 0.0)", fmt::join(bodies, is_any ? " || " : " && "));
    }
  } else {
    known_[b] = std::nullopt;
    runtime_[b] = true;
    std::string var = binder_variable(n.index);
    std::string body = emit(n.operands[0]);
    text = is_sum ? fmt::format(
                        "[&]() -> double {{ double t = 0.0; for (std::int32_t {0} = {1}; "
                        "{0} <= {2}; ++{0}) {{ const double v = {3}; t = {0} == {1} ? v "
                        ": t + v; }} return t; }}()",
                        var, binder.low, binder.high, body)
                  : fmt::format(
                        "[&]() -> double {{ for (std::int32_t {0} = {1}; {0} <= {2}; "
                        "++{0}) {{ if (({3} != 0) == {4}) {{ return {5}; }} }} return "
                        "{6}; }}()",
                        var, binder.low, binder.high, body, is_any ? "true" : "false",
                        is_any ? "1.0" : "0.0", is_any ? "0.0" : "1.0");
  }
  known_[b] = saved_known;
  runtime_[b] = saved_runtime;
  return text;
}

std::string const_array_definitions(const analyzer::Model& model) {
  std::vector<bool> used(model.const_arrays.size(), false);
  for (const Node& n : model.nodes) {
    if (n.op == Op::element) {
      used[static_cast<std::size_t>(n.index)] = true;
    }
  }
  std::string out;
  for (std::size_t a = 0; a < used.size(); ++a) {
    if (!used[a]) {
      continue;
    }
    const analyzer::ConstArray& array = model.const_arrays[a];
    std::vector<std::string> values;
    for (double v : array.values) {
      values.push_back(double_literal(v));
    }
    out += fmt::format(
        "// const {}\ninline constexpr std::array<double, {}> const_array_{} = {{{}}};\n\n",
        array.name, array.values.size(), a, fmt::join(values, ", "));
  }
  return out;
}

}  // namespace rewardc::codegen
