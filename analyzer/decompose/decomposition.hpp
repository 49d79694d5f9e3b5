// The analyzer's result: the reward as a sum of modules, each with the sensors it sees and why,
// its state count, value range and kind. The report, the code generator and the dynamic agent
// all read this plain structure; none of them re-derives anything from the Model.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analyzer/decompose/state_count.hpp"
#include "analyzer/model/model.hpp"
#include "rewardc/arbiter.hpp"

namespace rewardc::analyzer {

// A `sum` binder's value, fixed while a term taken from the sum's body is evaluated.
struct Binding {
  std::int32_t binder = 0;
  std::int32_t value = 0;

  friend bool operator==(const Binding&, const Binding&) = default;
};

// One constant factor distributed onto a term, applied to its value in order: `x / N` is the
// term `x` with the step {divide, N}, so the term computes exactly what the spec computes.
struct ScaleStep {
  bool divide = false;
  double value = 1;
  // The factor's expression when its value depends on a `sum` binder (`(i + 1) * visited[i]`),
  // else no_expr: members of a family may then differ in `value` and share `expr`, which the
  // code generator writes with the member's binder value (`value` is the expression's value
  // under the term's bindings, so both compute the same double).
  ExprId expr = no_expr;

  friend bool operator==(const ScaleStep&, const ScaleStep&) = default;
};

// One additive term of the reward after normalization: value = expr under `bindings`, then
// each scale step.
struct Term {
  ExprId expr = no_expr;
  std::vector<Binding> bindings;  // the enclosing sums' binders, outermost first
  std::vector<ScaleStep> scale;
  Span span;  // where the term is written, its constant factors and parentheses included
  // How many of `scale`'s steps, the first (innermost), are written inside `span`; the others
  // were distributed onto the term from around it (the minus of `a - 5 * b`, the 2 of
  // `2 * (a + b)`), and the report shows them beside its text.
  std::size_t written_steps = 0;
  std::vector<SlotId> reads;  // the slots it reads under its bindings, sorted
  // Of those, the ones it reads on the previous observation (prev, became), sorted: the
  // term is then a function of the transition, not of the state reached.
  std::vector<SlotId> previous_reads;
  bool reads_action = false;
  std::int32_t let = -1;  // the `let` whose whole value this term is, if any
  // A fitted local reward of an approximate decomposition (Approximation): part `fitted_part`
  // of split `fitted_split`, whose expression reads the part's table; -1 for a spec's term.
  std::int32_t fitted_split = -1;
  std::int32_t fitted_part = -1;
};

// A term as one module sees it: value = multiplier * term(observation with every slot of
// `pinned` set to its pin value, Decomposition::pin_values). A term split over several modules
// appears in each with the slots of the others pinned; see docs/report.md for the identity
// behind it.
struct Piece {
  std::int32_t term = 0;
  double multiplier = 1;
  std::vector<SlotId> pinned;  // sorted
};

// How a group of terms sharing slots was split, or why it was not. Every split made is
// proved (syntactic, exact, classes); random tests only ever keep slots together.
enum class SplitMethod : std::uint8_t {
  syntactic,    // the module's terms read only its own sensors: nothing to prove
  exact,        // decided by enumerating every point of the terms' domain
  classes,      // decided by enumerating one value per value class (value_classes.hpp)
  randomized,   // not separable: random tests found an interaction between every part
  unproved,     // too large to decide and no interaction found: kept together, unproved
  too_large,    // the domain was too large to test; the terms stay one module
  not_finite,   // separable, but no pin values make every part finite; the terms stay one module
  transition,   // its terms read the previous observation (prev, became): kept whole, as the
                // proofs of a split cover the state reached alone
  approximate,  // a part of an approximate split (Approximation): fitted, never proved
};

// Whether the method decided if the group could split: false where it was kept together
// without that (too large to decide, or no finite pin values).
inline bool split_decided(SplitMethod method) {
  return method != SplitMethod::unproved && method != SplitMethod::too_large &&
         method != SplitMethod::not_finite && method != SplitMethod::approximate &&
         method != SplitMethod::transition;
}

// Why a module sees a slot; for the last two, by the rule of the last link of its chain.
enum class Why : std::uint8_t {
  reward,      // the module's reward depends on it
  depends,     // listed in the `depends on` clause of the slot before it in the chain
  by_default,  // the slot before it has no clause, so it depends by default on every slot
               // that no other module rewards (the paper's heuristic, per sensor)
};

struct SensorUse {
  SlotId slot = 0;
  Why why = Why::reward;
  // For `depends` and `by_default`: the slots from a reward slot to this one, each
  // depending on the next (by its clause, or by default when its sensor has none).
  std::vector<SlotId> chain;
};

// How a module's range was found: exact by enumerating its reward slots (whole, or one value
// per value class), or an enclosure by interval arithmetic (which can only widen it).
enum class RangeMethod : std::uint8_t { enumeration, classes, interval };

// The sign of a module's rewards, as far as it is proved: `undecided` is an interval enclosure
// that reaches both sides of 0, which the true range may not (sign_of, below).
enum class SignClass : std::uint8_t { non_negative, non_positive, mixed, undecided };

struct Module {
  std::string name;
  std::vector<Piece> pieces;         // reward = sum of the pieces' values, in order
  std::vector<std::int32_t> terms;   // the terms it comes from, in order (for the report)
  std::vector<SlotId> reward_slots;  // what its reward depends on, sorted
  // The reward slots it also reads on the previous observation (prev, became), sorted. They
  // are in its state, so the state a transition leaves holds them: its reward is a function of
  // the module's own transition.
  std::vector<SlotId> previous_slots;
  bool reads_action = false;
  std::vector<SensorUse> sensors;  // its state, sorted by slot: the mixed-radix digits
  std::uint64_t states = 1;        // the product of the sensors' domain sizes (checked)
  double reward_low = 0;
  double reward_high = 0;
  RangeMethod range_method = RangeMethod::enumeration;
  // With an interval enclosure: the lowest and highest rewards seen at the points evaluated
  // (the corners of its reward slots' box and seeded random points, reachable or not, as
  // every range here is), which its reward does take: what proves a sign the enclosure cannot (sign_of).
  double seen_low = 0;
  double seen_high = 0;
  SignClass sign = SignClass::non_negative;
  // An achievement subgoal: reward c * [s], c > 0, over a latched bool s; its episode ends
  // when s becomes true.
  bool achievement = false;
  SlotId achievement_slot = -1;
  // Paid once: c * became(s) (or c * (s and not prev(s))), zero except on the transition
  // that sets s, so the module's value at its goal is c, not the latched c / (1 - gamma).
  bool achievement_pays_once = false;
  // A family member that has the shape on its own but is kept learning because other members
  // of its family do not: why (a family's members share one kind).
  std::string achievement_refusal;
  // Relabelled learning (Hybrid Reward Architecture's heads learn from every transition): the
  // one static slot among its sensors that the module may learn as if it had each of its
  // other values, sound because no other sensor it sees evolves with it; or -1. For a module
  // that sees static slots and has none, relabel_refusal says why.
  SlotId relabel_slot = -1;
  std::string relabel_refusal;
  SplitMethod split = SplitMethod::syntactic;
  std::int64_t split_samples = 0;  // points enumerated or sampled to prove the split
  std::int32_t split_parts = 1;    // modules that its group of terms was split into
  // The largest rounding bound of a difference the split's tests took as none (0: every one
  // was exactly zero): the proof holds up to it (analyzer/model/rounding.hpp).
  double split_rounding_bound = 0;
  std::int32_t family = -1;        // index into Decomposition::families, or -1
  std::int32_t member = 0;         // position in its family
};

// Whether the module's range is its true range (enumerated), or an interval enclosure that
// may be wider: only a true range shows that a reward is reached.
inline bool range_exact(const Module& m) {
  return m.range_method != RangeMethod::interval;
}
// Proved: some reward of the module is below 0 (above 0): its true range's bound, or, beside
// an enclosure, a reward seen at a point.
inline bool proved_negative(const Module& m) {
  return range_exact(m) ? m.reward_low < 0 : m.seen_low < 0;
}
inline bool proved_positive(const Module& m) {
  return range_exact(m) ? m.reward_high > 0 : m.seen_high > 0;
}
// The sign a range shows, `seen` rewards deciding what an enclosure reaching both sides of 0
// cannot: mixed when both a negative and a positive one were seen, else undecided.
inline SignClass sign_of(double low, double high, bool exact, bool seen_negative = false,
                         bool seen_positive = false) {
  return low >= 0                                    ? SignClass::non_negative
         : high <= 0                                 ? SignClass::non_positive
         : exact || (seen_negative && seen_positive) ? SignClass::mixed
                                                     : SignClass::undecided;
}

// One binder of a family, whose members take its values low .. high.
struct FamilyAxis {
  std::int32_t binder = 0;
  std::int32_t low = 0;
  std::int32_t high = 0;

  std::int32_t size() const { return high - low + 1; }
  friend bool operator==(const FamilyAxis&, const FamilyAxis&) = default;
};

// Modules that come from `sum` binders and differ only in their values: members are the
// consecutive modules first_module .. first_module + size - 1, numbered in mixed radix over the
// axes, the last fastest (`sum(r : ..., c : ...)` gives member m for r = r.low + m / C,
// c = c.low + m % C). The k-th sensor of member m is slot sensors[k].slot of member 0 plus
// offset(k, m): each axis moves it by its own stride.
struct Family {
  std::string name;              // with the binders, as a spec writes it: `visited[i]`
  std::vector<FamilyAxis> axes;  // outermost first; one for a 1-D family
  std::int32_t first_module = 0;
  std::int32_t size = 0;                          // the product of the axes' sizes
  std::vector<std::vector<std::int64_t>> stride;  // [sensor k][axis a]: slots per step of a

  // Members from one value of axis a to the next: the product of the later axes' sizes.
  std::int64_t weight(std::size_t a) const {
    std::int64_t w = 1;
    for (std::size_t b = a + 1; b < axes.size(); ++b) {
      w *= axes[b].size();
    }
    return w;
  }
  // Member m's value of axis a.
  std::int32_t value(std::int64_t m, std::size_t a) const {
    return axes[a].low + static_cast<std::int32_t>((m / weight(a)) % axes[a].size());
  }
  // How far member m's k-th sensor is from member 0's, in slots.
  std::int64_t offset(std::size_t k, std::int64_t m) const {
    std::int64_t total = 0;
    for (std::size_t a = 0; a < axes.size(); ++a) {
      total += stride[k][a] * (value(m, a) - axes[a].low);
    }
    return total;
  }
  // Whether sensor k moves linearly with m (offset(k, m) == linear_stride(k) * m), as in a
  // 1-D family or a box spanning whole rows: then generated code needs no division.
  bool linear(std::size_t k) const {
    for (std::size_t a = 0; a + 1 < axes.size(); ++a) {
      if (stride[k][a] != stride[k].back() * weight(a)) {
        return false;
      }
    }
    return true;
  }
  std::int64_t linear_stride(std::size_t k) const { return stride[k].back(); }
};

// The analysis recommends one of the runtime's arbiters (rewardc::ArbiterKind, with its one
// name table); the compiler may use the runtime, so there is no enumeration of its own. The
// alias is the old name, which code generation still spells.
using Arbiter = ArbiterKind;

// Why two modules may need a merged module (docs/report.md, "Merge candidates"): read off the
// modules' ranges and states, each says the arbiter's combination can fail, never that it does.
enum class MergeReason : std::uint8_t {
  opposite_signs,  // one's reward can be positive and the other's negative
  shared_sensors,  // both see a sensor element, so one change of it moves both states
  discarded,       // under nearest neighbor, one's highest reward is at most the other's lowest
  residual,        // two fitted parts of an approximate split whose residual is not zero
};

// A pair of modules whose rewards can pull against each other, and the state of a module merged
// over both: a candidate for run-time merging, which only detection while training confirms.
// One candidate stands for every pair between its two sides, a side being a family or a module
// outside one; both sides are one family when the pair is two of its members.
struct MergeCandidate {
  // The pair shown for the sides, a < b: the first that shares a sensor when one does, else the
  // first pair. A family's members are alike, so its pair stands for the others.
  std::array<std::int32_t, 2> modules{};
  bool within_family = false;
  std::uint64_t pairs = 1;           // module pairs between the sides
  std::vector<MergeReason> reasons;  // each holds for at least one of the pairs; in enum order
  std::vector<SlotId> shared;        // slots both modules of the pair shown see, sorted
  // For `discarded`: which side's values the maximum never picks (both sides of one family: a
  // member's).
  std::array<bool, 2> discarded{};
  std::vector<SlotId> sensors;  // the union of the pair's sensors, sorted: the merged state
  StateCount states;            // their mixed-radix product; past 64 bits a logarithm
};

// Sides (families and modules outside one) beyond which merge candidates are not looked for:
// their pairs grow with the square, and a spec that long is not read one pair at a time.
inline constexpr std::size_t merge_side_limit = 256;
// Candidates recorded at most, the first in side order; the others are only counted.
inline constexpr std::size_t merge_candidate_limit = 1000;

// One part of an approximate split: its fitted local reward, a table over the part's reward
// slots, which becomes one module's reward.
struct FittedPart {
  std::vector<SlotId> slots;  // sorted: the table's mixed-radix digits, the last fastest
  // The local reward of each assignment of `slots`, the first value of every slot at 0 (the
  // gauge: the fit's constant holds the rest); values below the fit's tolerance are 0.
  std::vector<double> values;
  double low = 0;
  double high = 0;
  std::int32_t module = -1;       // the module it became, when the split is applied
  std::int32_t const_array = -1;  // the agent model's Model::const_arrays entry with `values`
};

// Where the fitted sum differs from the group's reward, over the states fitted.
struct Residual {
  double max_abs = 0;               // the largest |reward - approximation|
  double rms = 0;                   // root mean square, weighted like the fit
  std::uint64_t nonzero = 0;        // states where it is not zero (above the tolerance)
  double nonzero_share = 0;         // of the states fitted
  std::vector<std::int32_t> worst;  // an assignment of the group's slots where max_abs is reached
  double worst_value = 0;           // the residual there, signed
  // Slots that hold one value in every state where the residual is not zero, with that value:
  // where the approximation fails, when that is narrower than everywhere.
  std::vector<std::pair<SlotId, std::int32_t>> common;
  std::string where;  // a readable description of the above
};

// A pair of parts whose residual is not zero: a merge candidate whose active states are known
// before training (docs/merging.md, "Pre-activation").
struct ResidualPair {
  std::array<std::int32_t, 2> parts{};
  std::vector<SlotId> slots;  // the two parts' slots, sorted
  // Mixed-radix indices (over `slots`, the last fastest) of the assignments where the residual
  // is not zero for some value of the group's other slots, sorted.
  std::vector<std::uint64_t> region;
  double max_abs = 0;
};

// The user's weight on the fit in the states matching every assignment (`--fit-weight`).
struct FitWeight {
  std::vector<std::pair<SlotId, std::int32_t>> assignment;
  double weight = 1;
  std::string text;  // as written on the command line
};

// One group that the exact analysis keeps together, split approximately into parts, each with
// a local reward fitted in least squares to the group's reward (the paper's section 5.2).
struct ApproximateSplit {
  std::int32_t exact_module = -1;   // in the exact decomposition
  std::string group;                // that module's name
  std::vector<std::int32_t> terms;  // the group's terms (indices into Decomposition::terms)
  std::vector<SlotId> slots;        // the group's reward slots, sorted
  std::string rule;                 // how the parts were chosen (docs/report.md)
  std::vector<FittedPart> parts;
  // The fit's intercept: part of the approximation and its residual, but not of the constant
  // offset, which the agent pays to every module on each step (docs/approximate.md).
  double constant = 0;
  bool sampled = false;  // states drawn at random (seeded), not enumerated
  std::uint64_t fitted_states = 0;
  StateCount domain_states;  // every assignment of `slots`
  std::uint64_t seed = 0;
  Residual residual;
  std::uint64_t exact_states = 0;  // the exact module's states
  std::uint64_t split_states = 0;  // the parts' modules' states together (when applied)
  bool applied = false;
  std::string not_applied;  // why not, when not
  std::vector<ResidualPair> pairs;
};

// An approximate decomposition (`--approximate`): never proved; its splits say what it costs.
struct Approximation {
  bool enabled = false;
  std::vector<ApproximateSplit> splits;
  std::vector<FitWeight> weights;
};

enum class VerificationMethod : std::uint8_t { enumeration, sampling };

struct Warning {
  std::optional<Span> span;
  std::string message;
};

struct Decomposition {
  std::vector<Term> terms;
  std::vector<Module> modules;
  std::vector<Family> families;
  // Constant terms, which no module holds (the agent pays them to the payer below, or to every
  // module on each step; payment_rules.hpp); the global reward is the modules' sum plus this.
  double constant_offset = 0;
  // The module paid the constant terms alone, exactly: the first lone module that is no
  // achievement and sees every slot the episode's end reads (all of them under `terminates
  // never`, which reads none); -1 where there is none, or no constant terms, and every module
  // is paid them (payment_rules.hpp).
  std::int32_t constant_payer = -1;
  std::vector<std::int32_t> constant_terms;
  // The remainders of split terms that read no action: constants, summed into the offset.
  std::vector<Piece> constant_pieces;
  // One value per slot: where a piece pins that slot. The split identity holds at any point
  // of the domain; the domain's lowest value unless a piece's term is not finite there (a
  // division), so that every piece is finite (docs/report.md, "pinning").
  std::vector<std::int32_t> pin_values;
  StateCount monolithic_states;
  ArbiterKind recommended = ArbiterKind::nearest_neighbor;
  std::string arbiter_reason;
  ArbiterKind arbiter = ArbiterKind::nearest_neighbor;  // the recommendation unless overridden
  bool arbiter_overridden = false;
  // In side order (by each side's first module), at most merge_candidate_limit of the
  // merge_candidate_count found; none, and `merge_candidates_skipped`, past merge_side_limit
  // sides.
  std::vector<MergeCandidate> merge_candidates;
  std::uint64_t merge_candidate_count = 0;
  bool merge_candidates_skipped = false;
  VerificationMethod verification = VerificationMethod::enumeration;
  std::int64_t verification_states = 0;  // enumerated, or random states checked in full
  // The reward reads prev: each "state" checked is a transition, the observation reached with
  // the previous values of the slots read through prev.
  bool verification_over_transitions = false;
  // Sampling only: states of a random walk (one slot changed per step), each checked by
  // re-checking the group of terms whose slot changed.
  std::int64_t verification_walk_states = 0;
  // Over every check: the largest difference between the modules' sum and the reward (0: the
  // doubles were equal everywhere), and the largest rounding bound computed (0: every
  // computation was exact). Bounds are computed at every state until one is not zero, and
  // after that wherever the doubles differ. A difference beyond its bound is an internal error.
  double verification_largest_difference = 0;
  double verification_rounding_bound = 0;
  std::vector<Warning> warnings;
  std::uint64_t analysis_seed = 0;
  // Empty (enabled false) for the exact analysis, the default.
  Approximation approximation;
};

}  // namespace rewardc::analyzer
