// The check that closes the analysis: the modules' rewards (plus the dropped constants) sum to
// the spec's reward, on every state when there are few, else on seeded random states.
#pragma once

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "grammar/diagnostics.hpp"

namespace rewardc::analyzer {

// Sets the decomposition's verification method and state count. A mismatch is an internal
// error, reported with the state and action where it happened; returns false then.
bool verify_decomposition(const Model& model, Decomposition& decomposition,
                          grammar::Diagnostics& diagnostics);

}  // namespace rewardc::analyzer
