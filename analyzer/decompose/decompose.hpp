// The analyzer's main phase: Model in, Decomposition out. Normalizes the reward into terms,
// groups them by shared sensors, splits groups that are separable in fact, finds families,
// relevance, sizes, ranges and achievement subgoals, recommends an arbiter, lists the merge
// candidates, and verifies that the modules sum to the reward.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "grammar/diagnostics.hpp"

namespace rewardc::analyzer {

struct DecomposeOptions {
  std::uint64_t max_states = std::uint64_t{1} << 24;  // per module; more is an error
  std::optional<ArbiterKind> arbiter;                 // overrides the recommendation
  std::uint64_t seed = 0;  // for the randomized tests and the fit's samples
  // decompose_approximately only: the user's weights on the least-squares fit.
  std::vector<FitWeight> fit_weights;
};

// Nothing when a module is too large or the verification fails; the errors (and every
// warning) are in `diagnostics`.
std::optional<Decomposition> decompose(const Model& model, const DecomposeOptions& options,
                                       grammar::Diagnostics& diagnostics);

// An approximate decomposition and the model its agent computes: the spec's, with each fitted
// table as a constant array that a fitted term's expression indexes. Its reward is the spec's.
struct Approximated {
  Model model;
  Decomposition decomposition;
};

// The exact analysis, then every group it keeps together split approximately (the paper's
// section 5.2): the parts' local rewards fitted in least squares, and applied where the split
// saves states (docs/approximate.md). Nothing on an error.
std::optional<Approximated> decompose_approximately(const Model& model,
                                                    const DecomposeOptions& options,
                                                    grammar::Diagnostics& diagnostics);

// A spec-style name, with the family's binders, of the slot that each member m reads as
// slot_of(m): `visited[i]`, `road[i-1][0]`, `seen[r][c]`, `cell[r+c][2*c+1]`. The index of each
// dimension is affine in the binders (validate_families checks that).
std::string family_slot_name(const Model& model, const Family& family,
                             const std::function<SlotId(std::int64_t)>& slot_of);

}  // namespace rewardc::analyzer
