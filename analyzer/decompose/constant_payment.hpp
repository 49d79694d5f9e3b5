// How the agent pays the spec's constant terms (runtime modular/objective_payments.hpp), said
// once for the report's text, JSON and DOT and the generated header.
#pragma once

#include <string>

#include "analyzer/decompose/decomposition.hpp"

namespace rewardc::analyzer {

struct ConstantPayment {
  // Whether the modules' values are the spec's return for the constant terms: only with one
  // module, which then pays k on every transition of an episode, as the spec does.
  bool exact = true;
  std::string rule;  // the rule in words, with "exact" or "approximate" first
};

// Meaningful when the decomposition has a constant offset.
ConstantPayment constant_payment(const Decomposition& d);

}  // namespace rewardc::analyzer
