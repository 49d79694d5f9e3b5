// How the agent pays what the spec's objective holds beyond the modules' own rewards (runtime
// modular/objective_payments.hpp): the constant terms and an achievement's value. Said once, for
// the report's text, JSON and DOT and the generated header.
#pragma once

#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

struct PaymentRule {
  // Whether the modules' values are the spec's return for what is paid.
  bool exact = true;
  std::string rule;  // the rule in words, with "exact" or "approximate" first
};

// The constant terms: exact with one module that is no achievement, which then pays k on every
// transition of an episode, as the spec does (an achievement module stops at its goal), and
// where a module sees the episode's end (Decomposition::constant_payer), which then pays k
// alone; approximate otherwise, every module paying k up to its goal or the end. Meaningful
// when the decomposition has a constant offset.
PaymentRule constant_payment(const Decomposition& d);

// An achievement's value, c / (1 - gamma) on the transition that achieves it: what the latched
// reward pays from there on if the episode goes on for ever. Exact where the spec says it does
// (`terminates never`: only a step cap, a truncation, cuts an episode); otherwise the spec's
// episode ends some steps later and pays less, and the rule is approximate. An achievement
// paid once (`c * became(s)`, Module::achievement_pays_once) is paid c there and nothing after,
// as the spec pays it: exact whenever the episode ends.
PaymentRule achievement_payment(const Model& model, bool pays_once = false);

// The rule for the decomposition's achievements together: one of the two above, or both
// (exact only when both are) when it has achievements of both kinds. Meaningful when it has
// an achievement.
PaymentRule achievement_payment(const Model& model, const Decomposition& d);

}  // namespace rewardc::analyzer
