#include "analyzer/decompose/term_evaluator.hpp"

#include <algorithm>

namespace rewardc::analyzer {

TermEvaluator::TermEvaluator(const Model& model, const std::vector<Term>& terms,
                             const std::vector<std::int32_t>& pin_values)
    : model_(&model),
      terms_(&terms),
      pin_values_(&pin_values),
      evaluator_(model),
      scratch_(model.slots.size(), 0) {
  std::size_t most = 0;
  for (const Term& t : terms) {
    most = std::max(most, t.reads.size());
  }
  saved_.reserve(most);
}

double TermEvaluator::term(std::int32_t id, std::span<const std::int32_t> observation,
                           std::int32_t action, std::span<const std::int32_t> previous) {
  const Term& t = (*terms_)[static_cast<std::size_t>(id)];
  for (const Binding& b : t.bindings) {
    evaluator_.set_binder(b.binder, b.value);
  }
  double value = evaluator_.evaluate(t.expr, observation, action, previous);
  for (const ScaleStep& step : t.scale) {
    value = step.divide ? value / step.value : value * step.value;
  }
  return value;
}

double TermEvaluator::piece(const Piece& p, std::span<std::int32_t> observation,
                            std::int32_t action, std::span<const std::int32_t> previous) {
  saved_.clear();
  for (SlotId s : p.pinned) {
    auto i = static_cast<std::size_t>(s);
    saved_.push_back(observation[i]);
    observation[i] = (*pin_values_)[i];
  }
  double value = term(p.term, observation, action, previous);
  for (std::size_t k = 0; k < p.pinned.size(); ++k) {
    observation[static_cast<std::size_t>(p.pinned[k])] = saved_[k];
  }
  // A multiplier of 1 leaves the term's value untouched, so an unsplit module computes
  // exactly what the spec does.
  return p.multiplier == 1 ? value : p.multiplier * value;
}

Bounded TermEvaluator::term_bounded(std::int32_t id, std::span<const std::int32_t> observation,
                                    std::int32_t action, std::span<const std::int32_t> previous) {
  const Term& t = (*terms_)[static_cast<std::size_t>(id)];
  for (const Binding& b : t.bindings) {
    evaluator_.set_binder(b.binder, b.value);
  }
  Bounded value = evaluator_.evaluate_bounded(t.expr, observation, action, previous);
  for (const ScaleStep& step : t.scale) {
    value = step.divide ? rounding::divide(value, {step.value, 0})
                        : rounding::multiply(value, {step.value, 0});
  }
  return value;
}

Bounded TermEvaluator::piece_bounded(const Piece& p, std::span<std::int32_t> observation,
                                     std::int32_t action, std::span<const std::int32_t> previous) {
  saved_.clear();
  for (SlotId s : p.pinned) {
    auto i = static_cast<std::size_t>(s);
    saved_.push_back(observation[i]);
    observation[i] = (*pin_values_)[i];
  }
  Bounded value = term_bounded(p.term, observation, action, previous);
  for (std::size_t k = 0; k < p.pinned.size(); ++k) {
    observation[static_cast<std::size_t>(p.pinned[k])] = saved_[k];
  }
  return p.multiplier == 1 ? value : rounding::multiply({p.multiplier, 0}, value);
}

double TermEvaluator::module(const Module& m, std::span<std::int32_t> observation,
                             std::int32_t action, std::span<const std::int32_t> previous) {
  if (m.pieces.empty()) {
    return 0.0;
  }
  double total = piece(m.pieces[0], observation, action, previous);
  for (std::size_t k = 1; k < m.pieces.size(); ++k) {
    total += piece(m.pieces[k], observation, action, previous);
  }
  return total;
}

double TermEvaluator::module_at(const Module& m, std::span<const std::int32_t> observation,
                                std::int32_t action, std::span<const std::int32_t> previous) {
  double total = 0;
  for (std::size_t k = 0; k < m.pieces.size(); ++k) {
    const Piece& p = m.pieces[k];
    double value = 0;
    if (p.pinned.empty()) {
      value = term(p.term, observation, action, previous);
    } else {
      // The term reads only its own slots: copy those, pin some, leave the rest stale.
      for (SlotId r : (*terms_)[static_cast<std::size_t>(p.term)].reads) {
        scratch_[static_cast<std::size_t>(r)] = observation[static_cast<std::size_t>(r)];
      }
      for (SlotId s : p.pinned) {
        scratch_[static_cast<std::size_t>(s)] = (*pin_values_)[static_cast<std::size_t>(s)];
      }
      value = term(p.term, scratch_, action);
    }
    value = p.multiplier == 1 ? value : p.multiplier * value;
    total = k == 0 ? value : total + value;
  }
  return total;
}

}  // namespace rewardc::analyzer
