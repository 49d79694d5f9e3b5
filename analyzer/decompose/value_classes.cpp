#include "analyzer/decompose/value_classes.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>
#include <unordered_map>

#include "analyzer/model/evaluator.hpp"

namespace rewardc::analyzer {

namespace {

// Binder values that a constant side may take at most; beyond it the slot is read "opaquely".
constexpr std::int64_t max_constant_values = 4096;

bool is_comparison(Op op) {
  return op == Op::equal || op == Op::not_equal || op == Op::less || op == Op::less_equal ||
         op == Op::greater || op == Op::greater_equal;
}

// `c op v` is `v mirrored(op) c`.
Op mirrored(Op op) {
  switch (op) {
    case Op::less:
      return Op::greater;
    case Op::less_equal:
      return Op::greater_equal;
    case Op::greater:
      return Op::less;
    case Op::greater_equal:
      return Op::less_equal;
    default:
      return op;
  }
}

class ClassFinder {
 public:
  ClassFinder(const Model& model, std::span<const SlotId> slots, std::int64_t work_limit)
      : model_(model), evaluator_(model), work_left_(work_limit) {
    for (std::size_t j = 0; j < slots.size(); ++j) {
      position_.emplace(slots[j], j);
    }
    cuts_.resize(slots.size());
    opaque_.assign(slots.size(), false);
    bound_.assign(model.binders.size(), std::nullopt);
  }

  void add_term(const Term& term) {
    std::fill(bound_.begin(), bound_.end(), std::nullopt);
    for (const Binding& b : term.bindings) {
      bound_[static_cast<std::size_t>(b.binder)] = b.value;
    }
    walk(term.expr);
  }

  ValueClasses result(std::span<const SlotId> slots) const {
    ValueClasses classes;
    classes.representatives.resize(slots.size());
    if (gave_up_) {
      return classes;
    }
    for (std::size_t j = 0; j < slots.size(); ++j) {
      const Domain& domain = model_.slots[static_cast<std::size_t>(slots[j])].domain;
      if (opaque_[j]) {
        continue;
      }
      std::vector<std::int32_t>& values = classes.representatives[j];
      values.push_back(domain.low);
      for (std::int64_t cut : cuts_[j]) {
        if (cut > domain.low && cut <= domain.high) {
          values.push_back(static_cast<std::int32_t>(cut));
        }
      }
      if (static_cast<std::int64_t>(values.size()) == domain.size()) {
        values.clear();  // nothing collapsed: the whole domain
      }
    }
    return classes;
  }

 private:
  bool spend() {
    if (work_left_-- <= 0) {
      gave_up_ = true;
    }
    return !gave_up_;
  }

  // Visits an expression whose value matters in full: every slot read here is opaque, unless
  // it is compared with a constant.
  void walk(ExprId id) {
    if (!spend()) {
      return;
    }
    const Node& n = model_.node(id);
    if (is_comparison(n.op)) {
      for (int side = 0; side < 2; ++side) {
        ExprId slot_side = n.operands[static_cast<std::size_t>(side)];
        ExprId constant_side = n.operands[static_cast<std::size_t>(1 - side)];
        if (is_slot_read(slot_side) && is_constant(constant_side)) {
          Op op = side == 0 ? n.op : mirrored(n.op);
          if (compare_with_constant(slot_side, op, constant_side)) {
            return;
          }
        }
      }
    }
    switch (n.op) {
      case Op::slot:
        mark_opaque(n.index);
        return;
      case Op::indexed_slot:
        mark_sensor(n.index, [this](std::size_t j) { opaque_[j] = true; });
        break;  // the index expressions are read in full too
      case Op::sum:
      case Op::all:
      case Op::any: {
        // Inside the body the binder takes every value of its range: unknown to a constant.
        auto& slot = bound_[static_cast<std::size_t>(n.index)];
        std::optional<std::int32_t> saved = slot;
        slot = std::nullopt;
        walk(n.operands[0]);
        slot = saved;
        return;
      }
      default:
        break;
    }
    for (ExprId operand : n.operands) {
      walk(operand);
    }
  }

  bool is_slot_read(ExprId id) const {
    Op op = model_.node(id).op;
    return op == Op::slot || op == Op::indexed_slot;
  }

  // Reads no slot and no action, so its value depends on binders at most.
  bool is_constant(ExprId id) {
    if (auto it = constant_.find(id); it != constant_.end()) {
      return it->second;
    }
    const Node& n = model_.node(id);
    bool constant = n.op != Op::slot && n.op != Op::indexed_slot && n.op != Op::action;
    for (std::size_t i = 0; constant && i < n.operands.size(); ++i) {
      constant = is_constant(n.operands[i]);
    }
    constant_.emplace(id, constant);
    return constant;
  }

  void collect_unbound(ExprId id, std::set<std::int32_t>& binders) {
    if (!spend()) {
      return;
    }
    const Node& n = model_.node(id);
    if (n.op == Op::binder && !bound_[static_cast<std::size_t>(n.index)] &&
        std::find(inner_.begin(), inner_.end(), n.index) == inner_.end()) {
      binders.insert(n.index);
    }
    // A sum inside the constant binds its own binder: the evaluator runs through it.
    if (binds_binder(n.op)) {
      inner_.push_back(n.index);
    }
    for (ExprId operand : n.operands) {
      collect_unbound(operand, binders);
    }
    if (binds_binder(n.op)) {
      inner_.pop_back();
    }
  }

  // Adds the cuts of `slot op constant` to the slot(s) read; false when the constant's values
  // cannot all be listed (then the caller reads the slot in full).
  bool compare_with_constant(ExprId slot_side, Op op, ExprId constant_side) {
    std::set<std::int32_t> unbound_set;
    collect_unbound(constant_side, unbound_set);
    if (gave_up_) {
      return false;
    }
    std::vector<std::int32_t> unbound(unbound_set.begin(), unbound_set.end());
    std::int64_t combinations = 1;
    for (std::int32_t b : unbound) {
      const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
      combinations *= std::max<std::int64_t>(std::int64_t{binder.high} - binder.low + 1, 1);
      if (combinations > max_constant_values) {
        return false;
      }
    }
    std::vector<std::int64_t> cuts;
    for (std::int64_t c = 0; c < combinations; ++c) {
      if (!spend()) {
        return false;
      }
      std::int64_t rest = c;
      for (std::int32_t b : unbound) {
        const Binder& binder = model_.binders[static_cast<std::size_t>(b)];
        std::int64_t count = std::int64_t{binder.high} - binder.low + 1;
        evaluator_.set_binder(b, binder.low + static_cast<std::int32_t>(rest % count));
        rest /= count;
      }
      for (std::size_t i = 0; i < bound_.size(); ++i) {
        if (bound_[i]) {
          evaluator_.set_binder(static_cast<std::int32_t>(i), *bound_[i]);
        }
      }
      double value = evaluator_.evaluate(constant_side, {}, 0);
      if (!std::isfinite(value)) {
        return false;
      }
      // Integers v with `v op value` true form one interval, false the rest: a class starts at
      // each boundary. Values are clamped so that the conversion cannot overflow.
      double clamped = std::clamp(value, -4e9, 4e9);
      auto ceil_value = static_cast<std::int64_t>(std::ceil(clamped));
      auto floor_value = static_cast<std::int64_t>(std::floor(clamped));
      switch (op) {
        case Op::equal:
        case Op::not_equal:
          if (clamped == std::floor(clamped)) {
            cuts.push_back(floor_value);
            cuts.push_back(floor_value + 1);
          }
          break;
        case Op::less:
        case Op::greater_equal:
          cuts.push_back(ceil_value);
          break;
        case Op::less_equal:
        case Op::greater:
          cuts.push_back(floor_value + 1);
          break;
        default:
          return false;
      }
    }
    const Node& read = model_.node(slot_side);
    if (read.op == Op::slot) {
      if (auto it = position_.find(read.index); it != position_.end()) {
        cuts_[it->second].insert(cuts.begin(), cuts.end());
      }
    } else {
      // Which element is read may depend on a binder: the cuts go to every element of the
      // sensor, which only splits classes further (sound). The index expressions are read
      // in full.
      mark_sensor(read.index, [&](std::size_t j) { cuts_[j].insert(cuts.begin(), cuts.end()); });
      for (ExprId index : read.operands) {
        walk(index);
      }
    }
    return true;
  }

  void mark_opaque(SlotId slot) {
    if (auto it = position_.find(slot); it != position_.end()) {
      opaque_[it->second] = true;
    }
  }

  template <class F>
  void mark_sensor(std::int32_t sensor, F&& mark) {
    const Sensor& s = model_.sensors[static_cast<std::size_t>(sensor)];
    for (std::int32_t k = 0; k < s.slot_count; ++k) {
      if (auto it = position_.find(s.first_slot + k); it != position_.end()) {
        mark(it->second);
      }
    }
  }

  const Model& model_;
  Evaluator evaluator_;
  std::int64_t work_left_;
  bool gave_up_ = false;
  std::unordered_map<SlotId, std::size_t> position_;
  std::vector<std::set<std::int64_t>> cuts_;
  std::vector<bool> opaque_;
  std::vector<std::optional<std::int32_t>> bound_;
  std::unordered_map<ExprId, bool> constant_;
  std::vector<std::int32_t> inner_;
};

}  // namespace

ValueClasses value_classes(const Model& model, const std::vector<Term>& terms,
                           std::span<const std::int32_t> group_terms, std::span<const SlotId> slots,
                           std::int64_t work_limit) {
  ClassFinder finder(model, slots, work_limit);
  for (std::int32_t t : group_terms) {
    finder.add_term(terms[static_cast<std::size_t>(t)]);
  }
  return finder.result(slots);
}

}  // namespace rewardc::analyzer
