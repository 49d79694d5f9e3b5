// What the spec's objective pays a module besides the reward it reads: an achievement's value on
// the transition that achieves it, and each learning module's share of the constant terms.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "rewardc/arbiter.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"

namespace rewardc::modular {

// The spec's objective. An achievement comes in two kinds, by what its reward pays after the
// transition that sets its slot (m.achievement_pays_once(g), module_set.hpp):
//
// Latched (c * s, the default). A reward is read on the transition (m.reward(g, i, next, a),
// or m.transition_reward(g, i, previous, next, a)), so the achievement's c is first paid on
// the transition that sets its slot, and, the slot being latched, on every transition after
// it. The module's terminal target is therefore what the latched reward pays from that
// transition on, c + gamma c + ... = c / (1 - gamma), r / (1 - gamma) for the reward r = c the
// module reads there. Paid once, the achievement would weigh 1 / (1 - gamma) times less than
// the spec says next to per-step terms. The value is the same when the environment ends the
// episode later, or on that very transition: the module cannot see when an episode will end
// (k steps on, the spec as written would pay gamma^k c / (1 - gamma) less), and counting the
// end exactly only where it can would make an achievement that is often the last one (the
// grid world's goals end the episode) worth c at times and c / (1 - gamma) at others, in the
// same state. Gamma 1 with a latched achievement is refused: c on every later step has no
// finite value.
//
// Paid once (c * became(s)). The reward is c on the transition that sets the slot and 0 on
// every other, so the terminal target there is the reward r = c itself, whether or not the
// episode ends then, and gamma 1 is allowed when every achievement is of this kind.
//
// Either way, after its achievement the module's reward no longer depends on what the agent
// does (c, or 0), so it neither learns nor votes until the next episode.
//
// Constant terms (the module set's constant_offset(), k): the spec pays k on every transition
// of an episode, so a step cost (k < 0) makes the agent hurry. No module holds k. The agent's
// rule: each module is paid k on every transition it learns on, up to and including the one
// that ends its part of the episode (its achievement, or the episode's termination). Each
// module then prefers, on its own, the shorter way to its goal, and its values do not depend on
// which goal happens to end the episode. (The rule before paid k's end value only where the
// episode terminated, to the modules still learning there: in the grid world only the last
// goal's module, which cannot see that its goal is the last, so its values became
// inconsistent and the greedy policy looped.)
//
// It is paid in an equivalent form: with gamma < 1 a module's values are counted from
// k / (1 - gamma), the value of paying k for ever, so that k on each step becomes
// -gamma k / (1 - gamma) on the transition that ends the module's part and nothing on the
// others (Q' = Q - k / (1 - gamma) has the same Bellman equation with that reward). The shift
// is the same for every action of a state and every voter in it, so no choice changes; what
// it changes is where learning starts: a table's 0 is "never reaching the goal", not a value
// better than any the step cost allows, which with k = -1 kept the greedy policy of
// alpha 0.1 chasing untried actions. At gamma 1 the module is paid k on every transition.
// The rule is exact with one module; with several, greatest mass sums their costs, which
// counts a step once per module still learning (docs/report.md, "The objective").
//
// Where the module set names a payer (HasConstantPayer: a lone module that is no achievement
// and sees every slot the episode's end reads, analyzer's Decomposition::constant_payer), that
// group alone is paid k, on every transition up to the end, which its own state shows: the
// modules' rewards then sum to the spec's on every transition, so the rule is exact. The others
// learn their own rewards only. (The every-module rule made the taxi's penalty module, which
// cannot see the destination that ends the episode, pay the step cost up to an end it cannot
// predict: its values became inconsistent and the greedy taxi failed 40-80% of its episodes.)
//
// A merged module pays what its two constituents pay under greatest mass, one module's share
// under the other arbiters when either constituent pays (merged_modules.hpp).
class ObjectivePayments {
 public:
  ObjectivePayments() = default;
  // Refuses what has no finite value; `refs` says which modules have achievements.
  template <ModuleSet Modules>
  ObjectivePayments(const Modules& modules, std::span<const ModuleRef> refs, double gamma) {
    const bool any_latched = std::any_of(refs.begin(), refs.end(), [&](const ModuleRef& r) {
      if constexpr (HasPayOnceAchievements<Modules>) {
        if (modules.achievement_pays_once(r.group)) {
          return false;
        }
      }
      return r.achievement_slot >= 0;
    });
    if (any_latched && !(gamma < 1.0)) {
      throw std::invalid_argument(
          "gamma 1 with a latched achievement module: its reward is paid on every step after "
          "the achievement, which has no finite value; use a gamma below 1");
    }
    if constexpr (HasConstantOffset<Modules>) {
      offset_ = double(modules.constant_offset());
    } else {
      (void)modules;
    }
    if constexpr (HasConstantPayer<Modules>) {
      payer_ = std::int32_t(modules.constant_payer());
      if (payer_ >= modules.group_count()) {
        throw std::invalid_argument("the constant terms' payer, group " + std::to_string(payer_) +
                                    ", is not one of the module set's " +
                                    std::to_string(modules.group_count()) + " groups");
      }
    }
    if (gamma < 1.0) {
      at_end_ = offset_ == 0.0 ? 0.0 : -gamma * offset_ / (1.0 - gamma);
    } else {
      at_end_ = offset_;
      each_step_ = offset_;
    }
    for (std::int32_t g = 0; g < std::int32_t(modules.group_count()); ++g) {
      group_shares_.push_back(pays_constant(g) ? GroupShare{at_end_, each_step_} : GroupShare{});
    }
  }

  // What a module's update is paid for reward r on this transition: r / (1 - gamma) on the
  // transition that achieves a latched achievement (`achieves_latched`), r on the others and
  // for one paid once. Callers ask whether it pays once only where it achieves, so that the
  // step's other updates read nothing more.
  static double spec_reward(const LearnerConfig& learner, double r, bool achieves_latched) {
    if (achieves_latched) [[unlikely]] {
      return r / (1.0 - learner.gamma);
    }
    return r;
  }

  // Whether group g is paid the constant terms: every group, or the payer alone.
  bool pays_constant(std::int32_t g) const { return payer_ < 0 || g == payer_; }

  // Group g's share of the constant terms, constant_share(g, ends_part) as a function of
  // ends_part, for a core that reads it once for the group's members (Core::share_of).
  struct GroupShare {
    double at_end = 0.0;
    double each_step = 0.0;
    double operator()(bool ends_part) const { return ends_part ? at_end : each_step; }
  };
  GroupShare group_share(std::int32_t g) const { return group_shares_[std::size_t(g)]; }

  // What a learning module of group g is paid for the constant terms on a transition: their
  // end value on the one that ends its part of the episode (`ends_part`), 0 on the others (k on
  // each at gamma 1); 0 throughout for a group that is not paid them.
  double constant_share(std::int32_t g, bool ends_part) const {
    return pays_constant(g) ? constant_share(ends_part) : 0.0;
  }
  // The share of a module that is paid them.
  double constant_share(bool ends_part) const { return ends_part ? at_end_ : each_step_; }

  // The constant terms' k, as the module set gives it (0 without constant terms).
  double offset() const { return offset_; }

 private:
  double offset_ = 0.0;
  std::int32_t payer_ = -1;  // -1: every group
  double at_end_ = 0.0;
  double each_step_ = 0.0;
  std::vector<GroupShare> group_shares_;  // per group
};

}  // namespace rewardc::modular
