// Evaluates the terms, pieces and modules of a Decomposition on an observation: what the
// separability proofs, the verification and the dynamic agent compute module rewards with.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/evaluator.hpp"

namespace rewardc::analyzer {

class TermEvaluator {
 public:
  // `pin_values`: one per slot, where pieces pin it (Decomposition::pin_values); kept by
  // reference, like `terms`.
  TermEvaluator(const Model& model, const std::vector<Term>& terms,
                const std::vector<std::int32_t>& pin_values);

  // `previous`, in each of these, is the observation before the transition, which prev and
  // became read; empty, they read `observation` (an episode's first observation). A term that
  // reads it is never split, so no piece of one is pinned.

  // The term's value: its expression under its bindings, then its scale steps.
  double term(std::int32_t term, std::span<const std::int32_t> observation, std::int32_t action,
              std::span<const std::int32_t> previous = {});

  // multiplier * term with the piece's slots at their pin values. The observation is
  // modified while the piece is evaluated and restored before it returns.
  double piece(const Piece& piece, std::span<std::int32_t> observation, std::int32_t action,
               std::span<const std::int32_t> previous = {});

  // The sum of a module's pieces, in order (the first piece starts the sum).
  double module(const Module& module, std::span<std::int32_t> observation, std::int32_t action,
                std::span<const std::int32_t> previous = {});

  // The same as module(), on an observation it does not modify: a pinned piece is evaluated
  // on a scratch copy of the slots its term reads. Allocates nothing; the dynamic agent's
  // hot path.
  double module_at(const Module& module, std::span<const std::int32_t> observation,
                   std::int32_t action, std::span<const std::int32_t> previous = {});

  // term() and piece() with a bound on the rounding error (Evaluator::evaluate_bounded): the
  // same values, bit for bit.
  Bounded term_bounded(std::int32_t term, std::span<const std::int32_t> observation,
                       std::int32_t action, std::span<const std::int32_t> previous = {});
  Bounded piece_bounded(const Piece& piece, std::span<std::int32_t> observation,
                        std::int32_t action, std::span<const std::int32_t> previous = {});
  Bounded reward_bounded(std::span<const std::int32_t> observation, std::int32_t action,
                         std::span<const std::int32_t> previous = {}) {
    return evaluator_.reward_bounded(observation, action, previous);
  }

  // The expression a term evaluates (under its bindings).
  ExprId term_expression(std::int32_t term) const {
    return (*terms_)[static_cast<std::size_t>(term)].expr;
  }

  const std::vector<Term>& terms() const { return *terms_; }

  // The spec's global reward.
  double reward(std::span<const std::int32_t> observation, std::int32_t action,
                std::span<const std::int32_t> previous = {}) {
    return evaluator_.reward(observation, action, previous);
  }

 private:
  const Model* model_;
  const std::vector<Term>* terms_;
  const std::vector<std::int32_t>* pin_values_;
  Evaluator evaluator_;
  std::vector<std::int32_t> saved_;
  std::vector<std::int32_t> scratch_;  // one value per slot
};

}  // namespace rewardc::analyzer
