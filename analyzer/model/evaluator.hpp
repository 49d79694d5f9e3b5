// Evaluates the Model's expression IR on a flat observation: the reference semantics of a
// spec that generated code and the analyzer's proofs are checked against.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "analyzer/model/evaluator_program.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/model/rounding.hpp"

namespace rewardc::analyzer {

class Evaluator {
 public:
  explicit Evaluator(const Model& model);

  // The value of an expression; bools come back as 0 or 1 and enumeration values as ordinals.
  // `observation` holds one value per slot, each inside its slot's domain.
  // `prev` and `became` read `previous`, the observation before the transition; empty, they
  // read `observation` itself (an episode's first observation has no predecessor).
  // Runs the expression's compiled program (evaluator_program.hpp), compiled on its first
  // evaluation: after that, nothing is allocated.
  double evaluate(ExprId expr, std::span<const std::int32_t> observation, std::int32_t action,
                  std::span<const std::int32_t> previous = {}) {
    return program_.run(program_.entry(expr), observation,
                        previous.empty() ? observation : previous, action, binder_values_);
  }

  // The same value, computed the same way (bit for bit), with a bound on its distance from the
  // expression's value in real arithmetic: what the proofs compare, so that a difference counts
  // as zero only when the computation's rounding could explain it.
  Bounded evaluate_bounded(ExprId expr, std::span<const std::int32_t> observation,
                           std::int32_t action, std::span<const std::int32_t> previous = {});
  Bounded reward_bounded(std::span<const std::int32_t> observation, std::int32_t action,
                         std::span<const std::int32_t> previous = {}) {
    return evaluate_bounded(model_->reward, observation, action, previous);
  }

  // R(previous, action, observation): the spec's reward for the transition that took `action`
  // from `previous` (empty: none) and reached `observation`.
  double reward(std::span<const std::int32_t> observation, std::int32_t action,
                std::span<const std::int32_t> previous = {}) {
    return evaluate(model_->reward, observation, action, previous);
  }

  const Model& model() const { return *model_; }
  const EvaluatorProgram& program() const { return program_; }

  // Binder values in scope, for evaluating a subexpression of a `sum` body.
  void set_binder(std::int32_t binder, std::int32_t value) {
    binder_values_[static_cast<std::size_t>(binder)] = value;
  }
  // Where evaluation left a binder: the loops of sum, any and all leave theirs at the last
  // value they bound.
  std::int32_t binder(std::int32_t binder) const {
    return binder_values_[static_cast<std::size_t>(binder)];
  }

 private:
  Bounded eval_bounded(ExprId expr);

  const Model* model_;
  std::vector<std::int32_t> binder_values_;
  EvaluatorProgram program_;
  std::span<const std::int32_t> observation_;
  std::span<const std::int32_t> previous_;
  std::int32_t action_ = 0;
};

// The observation before a transition, for evaluating a reward along an episode: a copy kept
// only when the reward reads it (Model::reads_previous), so other specs copy nothing. get()
// is empty before the first keep() and for such specs, which prev reads as "no predecessor".
class PreviousObservation {
 public:
  explicit PreviousObservation(const Model& model) : wanted_(model.reads_previous) {}
  void keep(std::span<const std::int32_t> observation) {
    if (wanted_) {
      values_.assign(observation.begin(), observation.end());
    }
  }
  std::span<const std::int32_t> get() const { return values_; }

 private:
  bool wanted_;
  std::vector<std::int32_t> values_;
};

}  // namespace rewardc::analyzer
