// Semantic refinement: which slots a group of terms really depends on, and whether its sum
// splits into additively independent parts. Exact by enumeration on small domains, by seeded
// randomized interaction tests (mixed second differences) on large ones.
#pragma once

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include <rewardc/rng.hpp>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/term_evaluator.hpp"

namespace rewardc::analyzer {

// A function f(x, a) = the sum of some terms, over the slots they read (and the action).
struct GroupFunction {
  std::vector<std::int32_t> terms;
  std::vector<SlotId> slots;  // sorted
  bool reads_action = false;
};

struct Separation {
  SplitMethod method = SplitMethod::exact;
  std::int64_t samples = 0;     // points at which f was evaluated
  std::vector<SlotId> support;  // the slots f depends on, sorted
  // The finest partition of the support into additively independent parts, each sorted,
  // ordered by their first slot: f(x) = sum_k f(x_k, rest at lowest) - (n-1) f(lowest).
  std::vector<std::vector<SlotId>> components;
  // The largest rounding bound of a difference the tests took as none (rounding.hpp): 0 when
  // every such difference was exactly zero, computed exactly.
  double rounding_bound = 0;
};

// Domains up to this many points (slots x actions) are enumerated, when that takes at most
// exact_work_limit operations (points times the cost of evaluating the group's terms once);
// larger ones are sampled.
inline constexpr std::int64_t exact_points_limit = std::int64_t{1} << 20;
inline constexpr std::int64_t exact_work_limit = std::int64_t{1} << 28;

// Operations that all the enumerations and randomized tests of one analysis may spend
// together (about two seconds): each group and each module is bounded on its own, but a spec
// of thousands of groups each just under its bound would take minutes (found by fuzzing).
// What the budget refuses is decided the cheaper way: sampled instead of enumerated, a group
// left unsplit (`too_large`), a value range by interval arithmetic.
inline constexpr std::int64_t analysis_work_limit = std::int64_t{1} << 28;

class WorkBudget {
 public:
  explicit WorkBudget(std::int64_t total = analysis_work_limit) : remaining_(total) {}
  // Spends `work` operations if that many are left.
  bool try_spend(std::int64_t work) {
    if (work > remaining_) {
      return false;
    }
    remaining_ -= work;
    return true;
  }
  std::int64_t remaining() const { return remaining_; }

 private:
  std::int64_t remaining_;
};

// `observation` holds every slot at its lowest value; it is used as scratch and restored.
// The work of the tests is taken from `budget`.
Separation separate(const Model& model, TermEvaluator& evaluator, const GroupFunction& group,
                    std::span<std::int32_t> observation, std::uint64_t seed, WorkBudget& budget);

// The analyzer's seeded generator, so proofs repeat on every platform: the runtime's
// SplitMix64 with a bounded draw.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : mix_(seed) {}
  std::uint64_t next() { return mix_.next(); }
  // Uniform in [0, n); the bias of a 64-bit modulo is far below what sampling could notice.
  std::int64_t below(std::int64_t n) {
    return static_cast<std::int64_t>(next() % static_cast<std::uint64_t>(n));
  }

 private:
  rewardc::SplitMix64 mix_;
};

// Operations of one evaluation of an expression, as the evaluator spends them (a sum counts
// its body once per binder value), saturating just past exact_work_limit.
std::int64_t expression_cost(const Model& model, ExprId id,
                             std::unordered_map<ExprId, std::int64_t>& memo);

}  // namespace rewardc::analyzer
