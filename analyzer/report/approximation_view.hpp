// What the three reports say about an approximate decomposition (`--approximate`), worded once:
// which modules are fitted, the honest summary, and each split's parts, fit and residual.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/report/report.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::analyzer {

// The fitted term of a module that came from a part of an approximate split, or nullptr for a
// module of the exact analysis.
const Term* fitted_term(const Decomposition& decomposition, const Module& module);

// Modules from fitted parts, and the largest residual of the splits applied.
struct ApproximationCounts {
  std::size_t splits = 0;
  std::size_t applied = 0;
  std::size_t fitted_modules = 0;
  double max_abs = 0;
  // An applied split fitted on sampled states: its residual is what those states showed, not
  // a bound on the others.
  bool sampled = false;
  double constant = 0;  // the applied splits' own constants, summed
};

// "by up to 0.5" when every applied split was enumerated; otherwise what the sampled states
// showed, and that the others were not checked.
std::string residual_phrase(const ApproximationCounts& counts);
// The same for one split.
std::string residual_phrase(const ApproximateSplit& split);

ApproximationCounts approximation_counts(const Decomposition& decomposition);

// Whether some module is fitted: then the decomposition is approximate and proves nothing
// about those modules. False without `--approximate`, and with it when no split was applied.
bool approximate(const Decomposition& decomposition);

// `approximate decomposition: not proved; 3 modules are fitted by least squares from 1 group
// and differ from the reward by up to 0.5`: the sentence that heads every format.
std::string approximation_heading(const Decomposition& decomposition);

// A fitted number, to three significant digits (`0.00195`); the JSON report has them in full.
std::string fit_number(double value);

// `a, b`: slots by name, at most `limit`, then `and N more`.
std::string slot_names_text(const Model& model, const std::vector<SlotId>& slots,
                            std::size_t limit = 8);

// `a = true, b = false`: an assignment by name and value, at most `limit`, then `and N more`.
std::string assignment_text(const Model& model,
                            const std::vector<std::pair<SlotId, std::int32_t>>& assignment,
                            std::size_t limit = 8);

// The worst state of a residual as an assignment of the group's slots.
std::vector<std::pair<SlotId, std::int32_t>> worst_assignment(const ApproximateSplit& split);

// Tables of at most this many entries are written out in the text report.
inline constexpr std::size_t shown_table_entries = 8;

// `visited[3] = false: 0, true: 0.00195`, `(a, b) = (0, 0): 0, (0, 1): 0.5, ...`; the values
// in mixed radix over the part's slots, the last fastest, as FittedPart stores them.
std::string part_table_text(const Model& model, const FittedPart& part);

// `enumerated 8 of 8 states`, `sampled 100,000 of about 2^80.0 states (seed 0)`.
std::string fitted_states_text(const ApproximateSplit& split);

// The parts of an applied split that became modules (a part whose table is all 0 is none).
std::size_t applied_parts(const ApproximateSplit& split);

// What the approximate pass checked, in place of the exact analysis's verification: `each of
// the 10 fitted modules computes its table exactly, on all 20 entries; ...`.
std::string approximate_check_text(const Decomposition& decomposition);

// The entries of the fitted modules' tables, each checked by the approximate pass.
std::uint64_t fitted_entries(const Decomposition& decomposition);

// The states the split saves (exact minus split, when fewer), else 0.
std::uint64_t saved_states(const ApproximateSplit& split);

// The group's terms, quoted as a module's term lines are (a sum's members one line).
std::vector<TermLine> split_term_lines(const Model& model, const Decomposition& decomposition,
                                       const grammar::SourceFile& source,
                                       const ApproximateSplit& split);

}  // namespace rewardc::analyzer
