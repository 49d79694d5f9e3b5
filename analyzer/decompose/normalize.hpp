// Additive normalization: the reward as a flat list of terms whose sum it is, with `let`s and
// `sum`s expanded, constant factors distributed and constant conditions resolved.
#pragma once

#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

// The terms in source order; a constant term (reads no slot and no action) is kept, and the
// decomposition drops it with a warning. The reward equals the terms' sum on every state.
std::vector<Term> normalize(const Model& model);

// The slots an expression reads when the binders have the given values, sorted, and whether
// it reads the action; `slots` counts a slot read on the previous observation (through prev)
// too, and `previous_slots`, when given, gets those alone.
void collect_reads(const Model& model, ExprId expr, const std::vector<Binding>& bindings,
                   std::vector<SlotId>& slots, bool& reads_action,
                   std::vector<SlotId>* previous_slots = nullptr);

}  // namespace rewardc::analyzer
