// Internal to decompose/: the approximate split of one group the exact analysis keeps together
// (the paper's section 5.2): which parts, the least-squares fit of their local rewards, the
// residual, and the model in which the fitted tables are constant arrays.
#pragma once

#include <cstdint>
#include <vector>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer::decompose_internal {

// Every fitted state is enumerated up to this many assignments of the group's slots; beyond,
// this many are drawn at random.
inline constexpr std::uint64_t fit_enumeration_limit = std::uint64_t{1} << 20;
inline constexpr std::uint64_t fit_samples = std::uint64_t{1} << 17;
// Table entries one part may have, and unknowns one fit may solve for (a dense solve).
inline constexpr std::uint64_t fit_part_limit = std::uint64_t{1} << 16;
inline constexpr std::uint64_t fit_unknown_limit = 2048;
// Parts beyond which residual pairs are not listed (their number grows with the square).
inline constexpr std::size_t residual_pair_part_limit = 64;
// Operations one fit may spend on each of its two passes (states times the cost of evaluating
// the group's reward once): past it the fit samples fewer states, at least fit_min_samples; and
// all fits of one analysis together.
inline constexpr std::int64_t fit_work_limit = std::int64_t{1} << 26;
inline constexpr std::uint64_t fit_min_samples = 4096;
inline constexpr std::int64_t fits_work_limit = std::int64_t{1} << 30;
// Region assignments one residual pair may hold.
inline constexpr std::uint64_t residual_region_limit = std::uint64_t{1} << 20;

// Proposes and fits the split of exact module `m` (the exact decomposition's), or nothing when it
// has nothing to split: one reward slot, a family member, or a reward that reads the action.
// The split is not yet applied; `not_applied` says why it cannot be when the fit is refused.
// `work` is what is left of fits_work_limit, and is spent.
std::optional<ApproximateSplit> fit_split(const Model& model, const Decomposition& exact,
                                          std::int32_t m, TermEvaluator& evaluator,
                                          const DecomposeOptions& options, std::int64_t& work);

// The spec's model with, for each applied split's part, its table as a constant array and an
// expression that indexes it by the part's slots; `expressions[s][p]` is that expression.
Model fitted_model(const Model& model, std::vector<ApproximateSplit>& splits,
                   std::vector<std::vector<ExprId>>& expressions);

}  // namespace rewardc::analyzer::decompose_internal
