// What the spec's objective pays a module besides the reward it reads: an achievement's value on
// the transition that achieves it, and each learning module's share of the constant terms.
#pragma once

#include <algorithm>
#include <cstddef>
#include <span>
#include <stdexcept>

#include "rewardc/arbiter.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"

namespace rewardc::modular {

// The spec's objective. A reward is read on the observation a transition reaches
// (m.reward(g, i, next, a)), so an achievement's c is first paid on the transition that sets
// its slot, and, the slot being latched, on every transition after it. The module's terminal
// target is therefore what the latched reward pays from that transition on, c + gamma c +
// ... = c / (1 - gamma), r / (1 - gamma) for the reward r = c the module reads there. Paid
// once, the achievement would weigh 1 / (1 - gamma) times less than the spec says next to
// per-step terms. The value is the same when the environment ends the episode later, or on
// that very transition: the module cannot see when an episode will end (k steps on, the
// spec as written would pay gamma^k c / (1 - gamma) less), and counting the end exactly only
// where it can would make an achievement that is often the last one (the grid world's
// goals end the episode) worth c at times and c / (1 - gamma) at others, in the same state.
// After its achievement the module's reward is c whatever the agent does, so it no longer
// votes. Gamma 1 with an achievement is refused: c on every later step has no finite value.
//
// Constant terms (the module set's constant_offset(), k): k on every transition adds
// k / (1 - gamma) to every value while the episode goes on, which changes no choice; what
// does change choices is the end: sum_{t<T} gamma^t k = k / (1 - gamma) - gamma^T k / (1 -
// gamma). So the agent pays -gamma k / (1 - gamma) on a transition that terminates the
// episode, and nothing on the others (at gamma 1, where that is unbounded, k on every
// transition). The modules that learn on that transition share it: equally under greatest
// mass, whose sum then sees it once; each whole under nearest neighbor and minimum worst loss,
// which compare single modules. A merged module, which stands for two modules, takes two
// shares (merged_modules.hpp).
class ObjectivePayments {
 public:
  ObjectivePayments() = default;
  // Refuses what has no finite value; `refs` says which modules have achievements.
  template <ModuleSet Modules>
  ObjectivePayments(const Modules& modules, std::span<const ModuleRef> refs, double gamma) {
    const bool any_achievement = std::any_of(
        refs.begin(), refs.end(), [](const ModuleRef& r) { return r.achievement_slot >= 0; });
    if (any_achievement && !(gamma < 1.0)) {
      throw std::invalid_argument(
          "gamma 1 with an achievement module: its reward is paid on every step after the "
          "achievement, which has no finite value; use a gamma below 1");
    }
    if constexpr (HasConstantOffset<Modules>) {
      offset_ = double(modules.constant_offset());
    } else {
      (void)modules;
    }
    if (gamma < 1.0) {
      at_end_ = offset_ == 0.0 ? 0.0 : -gamma * offset_ / (1.0 - gamma);
    } else {
      each_step_ = offset_;
    }
  }

  // What a module's update is paid for reward r on this transition: r / (1 - gamma) on the
  // transition that achieves it, r on the others.
  static double spec_reward(const LearnerConfig& learner, double r, bool achieves) {
    if (achieves) [[unlikely]] {
      return r / (1.0 - learner.gamma);
    }
    return r;
  }

  // Each learning module's part of the constant terms on this transition: their value at the
  // end of an episode (or, at gamma 1, k on every step), shared as the arbiter combines them.
  // `learning()` counts the modules learning on it, asked only where the share depends on it.
  template <ArbiterKind Arbiter, class Count>
  double constant_share(bool terminated, Count&& learning) const {
    const double whole = (terminated ? at_end_ : 0.0) + each_step_;
    if (whole == 0.0) [[likely]] {
      return 0.0;
    }
    if constexpr (Arbiter == ArbiterKind::greatest_mass) {
      const std::size_t n = learning();
      return n == 0 ? 0.0 : whole / double(n);
    } else {
      return whole;
    }
  }

  // The constant terms' k, as the module set gives it (0 without constant terms).
  double offset() const { return offset_; }

 private:
  double offset_ = 0.0;
  // The constant terms' value where the episode terminates, and per step at gamma 1.
  double at_end_ = 0.0;
  double each_step_ = 0.0;
};

}  // namespace rewardc::modular
