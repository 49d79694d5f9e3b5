#include "analyzer/decompose/normalize.hpp"

#include <algorithm>
#include <optional>

#include "analyzer/model/evaluator.hpp"

namespace rewardc::analyzer {

namespace {

// What a subtree can read at all, whatever the binders' values: decides constness without
// evaluating, and costs one pass over the (shared) nodes.
enum Touches : std::uint8_t { touches_slot = 1, touches_action = 2, touches_binder = 4 };

// Where a term is written, and how many of the factors gathered around it (the outermost)
// lie outside that text: distributed onto it, like the 2 of `2 * (a + b)` onto `a`.
struct Written {
  Span span;
  std::size_t outside = 0;
};

class Normalizer {
 public:
  explicit Normalizer(const Model& model)
      : model_(model),
        evaluator_(model),
        touches_(model.nodes.size(), 0),
        known_(model.nodes.size(), 0) {
    for (std::size_t l = 0; l < model.lets.size(); ++l) {
      let_of_.emplace_back(model.lets[l].value, static_cast<std::int32_t>(l));
    }
  }

  std::vector<Term> run() {
    walk(model_.reward, std::nullopt);
    return std::move(terms_);
  }

 private:
  std::uint8_t touches(ExprId id) {
    auto i = static_cast<std::size_t>(id);
    if (known_[i] == 0) {
      const Node& n = model_.node(id);
      std::uint8_t flags = 0;
      if (n.op == Op::slot || n.op == Op::indexed_slot) {
        flags |= touches_slot;
      } else if (n.op == Op::action) {
        flags |= touches_action;
      } else if (n.op == Op::binder) {
        flags |= touches_binder;
      }
      // Op::previous reads slots through its operand.
      for (ExprId operand : n.operands) {
        flags |= touches(operand);
      }
      touches_[i] = flags;
      known_[i] = 1;
    }
    return touches_[i];
  }

  bool is_constant(ExprId id) { return (touches(id) & (touches_slot | touches_action)) == 0; }

  // A constant factor's step under the binders in scope (set in the evaluator as they are
  // bound); it keeps the factor's expression when the value depends on a binder.
  ScaleStep constant_step(bool divide, ExprId id) {
    return {divide, evaluator_.evaluate(id, {}, 0),
            (touches(id) & touches_binder) != 0 ? id : no_expr};
  }
  double constant_value(ExprId id) { return evaluator_.evaluate(id, {}, 0); }

  // `scaled_from`: the outermost constant factor's node around `id`, so that a term is
  // reported as written (`visited[i] / N`, not `visited[i]`). Without it, `id` starts a new
  // written term, and the factors gathered so far lie outside its text.
  void walk(ExprId id, std::optional<Written> scaled_from) {
    const Node& n = model_.node(id);
    Written outer = scaled_from.value_or(Written{n.span, outer_scale_.size()});
    switch (n.op) {
      case Op::add:
        walk(n.operands[0], std::nullopt);
        walk(n.operands[1], std::nullopt);
        return;
      case Op::subtract:
        walk(n.operands[0], std::nullopt);
        scaled({false, -1.0}, n.operands[1], std::nullopt);
        return;
      case Op::negate:
        scaled({false, -1.0}, n.operands[0], outer);
        return;
      case Op::multiply:
        if (is_constant(n.operands[0]) && !is_constant(n.operands[1])) {
          scaled(constant_step(false, n.operands[0]), n.operands[1], outer);
          return;
        }
        if (is_constant(n.operands[1]) && !is_constant(n.operands[0])) {
          scaled(constant_step(false, n.operands[1]), n.operands[0], outer);
          return;
        }
        break;
      case Op::divide:
        if (is_constant(n.operands[1]) && !is_constant(n.operands[0])) {
          scaled(constant_step(true, n.operands[1]), n.operands[0], outer);
          return;
        }
        break;
      case Op::select:
        if (is_constant(n.operands[0])) {
          walk(constant_value(n.operands[0]) != 0 ? n.operands[1] : n.operands[2], std::nullopt);
          return;
        }
        break;
      case Op::sum: {
        const Binder& binder = model_.binders[static_cast<std::size_t>(n.index)];
        for (std::int32_t v = binder.low; v <= binder.high; ++v) {
          bindings_.push_back({n.index, v});
          evaluator_.set_binder(n.index, v);
          walk(n.operands[0], std::nullopt);
          bindings_.pop_back();
        }
        // A nested sum may have moved an outer binder's value in the evaluator; restore.
        for (const Binding& b : bindings_) {
          evaluator_.set_binder(b.binder, b.value);
        }
        return;
      }
      default:
        break;
    }
    emit(id, outer);
  }

  // Walks `id` with one more factor outside it.
  void scaled(ScaleStep step, ExprId id, std::optional<Written> scaled_from) {
    outer_scale_.push_back(step);
    walk(id, scaled_from);
    outer_scale_.pop_back();
  }

  void emit(ExprId id, Written written) {
    Term term;
    term.expr = id;
    term.bindings = bindings_;
    // Factors are applied innermost first, the order in which the spec computes them.
    term.scale.assign(outer_scale_.rbegin(), outer_scale_.rend());
    term.span = written.span;
    term.written_steps = outer_scale_.size() - written.outside;
    if (!is_constant(id)) {
      collect_reads(model_, id, bindings_, term.reads, term.reads_action, &term.previous_reads);
    }
    for (auto [value, let] : let_of_) {
      if (value == id) {
        term.let = let;
        break;
      }
    }
    terms_.push_back(std::move(term));
  }

  const Model& model_;
  Evaluator evaluator_;
  std::vector<std::uint8_t> touches_;
  std::vector<std::uint8_t> known_;
  std::vector<std::pair<ExprId, std::int32_t>> let_of_;
  std::vector<Binding> bindings_;
  std::vector<ScaleStep> outer_scale_;
  std::vector<Term> terms_;
};

// `previous`: where the slots read on the previous observation go, or null inside a prev.
void collect(const Model& model, ExprId id, Evaluator& evaluator, std::vector<SlotId>& slots,
             bool& reads_action, std::vector<SlotId>* previous) {
  const Node& n = model.node(id);
  switch (n.op) {
    case Op::previous: {
      const std::size_t from = slots.size();
      collect(model, n.operands[0], evaluator, slots, reads_action, nullptr);
      if (previous != nullptr) {
        previous->insert(previous->end(), slots.begin() + static_cast<std::ptrdiff_t>(from),
                         slots.end());
      }
      return;
    }
    case Op::action:
      reads_action = true;
      return;
    case Op::slot:
      slots.push_back(n.index);
      return;
    case Op::indexed_slot: {
      const Sensor& sensor = model.sensors[static_cast<std::size_t>(n.index)];
      std::int64_t offset = 0;
      for (std::size_t d = 0; d < n.operands.size(); ++d) {
        const Dimension& dim = sensor.dimensions[d];
        auto index = static_cast<std::int64_t>(evaluator.evaluate(n.operands[d], {}, 0));
        offset = offset * dim.size() + (index - dim.low);
      }
      slots.push_back(static_cast<SlotId>(sensor.first_slot + offset));
      return;
    }
    case Op::sum:
    case Op::all:
    case Op::any: {
      // Reads its body's slots for every value of its binder (all and any too: the value
      // they stop at depends on the state).
      const Binder& binder = model.binders[static_cast<std::size_t>(n.index)];
      for (std::int32_t v = binder.low; v <= binder.high; ++v) {
        evaluator.set_binder(n.index, v);
        collect(model, n.operands[0], evaluator, slots, reads_action, previous);
      }
      return;
    }
    default:
      for (ExprId operand : n.operands) {
        collect(model, operand, evaluator, slots, reads_action, previous);
      }
  }
}

}  // namespace

std::vector<Term> normalize(const Model& model) {
  return Normalizer(model).run();
}

void collect_reads(const Model& model, ExprId expr, const std::vector<Binding>& bindings,
                   std::vector<SlotId>& slots, bool& reads_action,
                   std::vector<SlotId>* previous_slots) {
  Evaluator evaluator(model);
  for (const Binding& b : bindings) {
    evaluator.set_binder(b.binder, b.value);
  }
  std::vector<SlotId> previous;
  collect(model, expr, evaluator, slots, reads_action, &previous);
  auto sort_unique = [](std::vector<SlotId>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  sort_unique(slots);
  if (previous_slots != nullptr) {
    sort_unique(previous);
    *previous_slots = std::move(previous);
  }
}

}  // namespace rewardc::analyzer
