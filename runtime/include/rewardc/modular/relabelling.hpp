// Relabelled learning (AgentConfig::relabel), Hybrid Reward Architecture's "learn from every
// transition as if the fruit were there": the modular agent's room that adds those updates.
#pragma once

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "rewardc/learner.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/observation_layout.hpp"

namespace rewardc::modular {

// The refusal when relabelling is on and no module can relabel.
[[noreturn]] inline void refuse_relabelling() {
  throw std::invalid_argument(
      "relabelling is on, and no module has a static sensor it can relabel");
}

// A module may name one relabel slot (HasRelabelSlots), an observation slot of a static sensor
// among its own, one that is constant within an episode and on which the dynamics of the
// module's other sensors do not depend. The analyzer checks both conditions; the agent checks
// what it can see: that the slot is the layout's, not the module's achievement slot (which
// changes), and that the environment keeps its promise (a slot that changes within an episode
// is a std::logic_error). Under them, a transition (s, a, s') observed with the slot at o is
// also a sample of the transition with the slot at any other value v of its domain: the other
// sensors moved as they would have, the slot stays v, and the reward is the module's reward
// read on the relabelled s'. So after its real update an active module also updates, for each
// v != o in increasing order, the row of its state with v in place of o, with the same action,
// the same end (the achievement slot is not the relabelled one) and the same share of the
// constant terms. A transition reward (HasTransitionRewards) is read on the relabelled pair:
// the observation before the transition with v at the slot too, the slot being static. Only the q
// and the mean learner relabel: their targets do not depend on the agent's next choice; Sarsa's and
// global greedy's bootstrap on the agent's choice in the real s', which says nothing of the
// relabelled one. Merged modules are not relabelled (the two are refused together). Relabelling
// draws nothing and changes no choice: the agent runs the one-pass step with this room only when
// relabelling is on, the step without it being the code it was before relabelling existed.
//
// Interface: built from the core (checks every module's slot, refuses when none can relabel);
// begin_episode(obs) and take(core, next) before a step's updates (the promise checked, the
// next observation kept); learn<Kind>(...) inside the module loop; slot(k) for explanations.
template <ModuleSet Modules>
class Relabelling {
 public:
  static constexpr bool kRelabels = true;

  Relabelling() = default;
  // Each module's relabel slot, checked against the layout, and the scratch observations, so
  // that a relabelled step allocates nothing.
  explicit Relabelling(Core<Modules>& core) {
    if (!core.config.relabel) {
      return;
    }
    if constexpr (HasTermination<Modules>) {
      ends_by_condition_ = core.modules.termination_kind() != TerminationKind::undeclared;
    }
    const std::vector<ModuleRef>& refs = core.refs;
    const ObservationLayout& layout = core.layout;
    relabels_.assign(refs.size(), RelabelSlot{});
    bool any = false;
    for (std::size_t k = 0; k < refs.size(); ++k) {
      const ModuleRef& ref = refs[k];
      const std::int32_t slot = std::int32_t(core.modules.relabel_slot(ref.group, ref.member));
      if (slot < 0) {
        continue;
      }
      const std::string module =
          "module " + std::to_string(k) + ": relabel slot " + std::to_string(slot);
      if (std::size_t(slot) >= layout.size()) {
        throw std::invalid_argument(module + " is not a slot of the layout, which has " +
                                    std::to_string(layout.size()));
      }
      const SensorLayout& sensor = layout[std::size_t(slot)];
      if (slot == ref.achievement_slot) {
        throw std::invalid_argument(module + " ('" + sensor.name +
                                    "') is its achievement slot, which changes within an "
                                    "episode: a relabel slot is a static sensor");
      }
      if (sensor.values < 1 || sensor.values > 64) {
        throw std::invalid_argument(module + " ('" + sensor.name + "') has " +
                                    std::to_string(sensor.values) +
                                    " values; relabelling learns from each of them on every "
                                    "step, and takes at most 64");
      }
      // A state is a mixed-radix number over the module's sensors (the ModuleSet contract), so
      // a relabelled state is the observed one moved by the slot's digit weight: found here,
      // once, from an observation at every slot's lowest value, and checked at every value.
      std::vector<std::int32_t> probe(core.slot_count);
      for (std::size_t s = 0; s < core.slot_count; ++s) {
        probe[s] = layout[s].lowest;
      }
      const std::uint64_t base = std::uint64_t(core.modules.index(ref.group, ref.member, probe));
      std::uint64_t stride = 0;
      for (std::int32_t v = 1; v < std::int32_t(sensor.values); ++v) {
        probe[std::size_t(slot)] = sensor.lowest + v;
        const std::uint64_t at = std::uint64_t(core.modules.index(ref.group, ref.member, probe));
        if (v == 1) {
          stride = at - base;
        }
        if (stride == 0 || at != base + std::uint64_t(v) * stride) {
          throw std::invalid_argument(module + " ('" + sensor.name +
                                      "') is not a digit of its state: the state does not "
                                      "move by one step per value of it");
        }
      }
      relabels_[k] = {slot, sensor.lowest, std::int32_t(sensor.values), stride};
      any = true;
    }
    if (!any) {
      refuse_relabelling();
    }
    start_.assign(core.slot_count, 0);
    next_.assign(core.slot_count, 0);
  }

  // Module k's checked relabel slot; -1 if it relabels nothing or relabelling is off.
  std::int32_t slot(std::size_t k) const { return relabels_.empty() ? -1 : relabels_[k].slot; }

  // Relabelling's share of an episode's state (ModularAgent::EpisodeContext): the episode's
  // first observation, whose static slots the episode must keep. next_ is a step's scratch.
  struct Episode {
    std::vector<std::int32_t> start;
  };
  Episode fresh_episode() const { return {std::vector<std::int32_t>(start_.size(), 0)}; }
  void swap_episode(Episode& e) noexcept { start_.swap(e.start); }

  // The episode's first observation, where every static slot must keep its value.
  void begin_episode(Observation obs) { std::copy(obs.begin(), obs.end(), start_.begin()); }
  // Before a step learns: the promise checked, and the next observation kept as the scratch
  // the relabelled rewards are read on.
  void take(const Core<Modules>& core, Observation next) {
    for (const RelabelSlot& r : relabels_) {
      const auto p = std::size_t(r.slot);
      if (r.slot >= 0 && start_[p] != next[p]) [[unlikely]] {
        static_changed(core, p, next[p]);
      }
    }
    std::copy(next.begin(), next.end(), next_.begin());
  }

  // Member i's updates from the transition relabelled, after its real one: for each value v
  // of its relabel slot p but the one observed, in increasing order, the transition from its
  // state with v at p, by the action taken, to its next state with v at p. Those rows differ
  // from the real ones in p's digit, so the real next row the arbiter sums for the next choice
  // is not among those updated here. The states are the observed ones moved by p's digit
  // weight; the reward is read on next_, the next observation with v at p (and, with
  // transition rewards, on the core's observation before it with v at p too: the static slot
  // has one value in both, as take checks), each restored to what was observed after each
  // module.
  template <LearnerKind Kind, class Payments>
  [[gnu::always_inline]] inline void learn(Core<Modules>& core, const Payments& payments,
                                           const auto& share, auto g, std::int64_t i, std::size_t k,
                                           const auto& table, std::uint64_t state,
                                           std::uint64_t next_state, std::int32_t taken,
                                           bool terminal, bool ends) {
    const std::int32_t slot = slot_of(g, i, k);
    if (slot < 0) {
      return;
    }
    const LearnerConfig& learner = core.config.learner;
    const RelabelSlot& r = relabels_[k];
    const auto p = std::size_t(slot);
    const std::int32_t observed = next_[p];
    const Observation next(next_);
    for (std::int32_t v = r.lowest; v < r.lowest + r.values; ++v) {
      if (v == observed) {
        continue;
      }
      next_[p] = v;
      if constexpr (Core<Modules>::kTransitionRewards) {
        if (core.keeps_previous) {
          core.previous[p] = v;
        }
      }
      // Unsigned arithmetic wraps, so a lower v moves the states down as it should.
      const std::uint64_t shift = std::uint64_t(std::int64_t(v) - observed) * r.stride;
      const std::uint64_t s = state + shift;
      const std::uint64_t s_next = next_state + shift;
      // The relabelled transition ends where the spec's condition says it does on the
      // relabelled observation, not where the observed one ended: with fruit i absent the
      // last fruit eaten ends the episode, with it present the episode would go on.
      bool relabelled_terminal = terminal;
      if constexpr (HasTermination<Modules>) {
        if (ends_by_condition_) {
          relabelled_terminal = ends || core.modules.terminates(next);
        }
      }
      core.template learn<Kind>(learner, payments, share, g, i, table, s, next, taken,
                                relabelled_terminal, ends, table.row(i, s_next), 0);
    }
    next_[p] = observed;
    if constexpr (Core<Modules>::kTransitionRewards) {
      if (core.keeps_previous) {
        core.previous[p] = observed;
      }
    }
  }

 private:
  // Per module k its relabel slot (slot -1: none) and that slot's domain and digit weight.
  struct RelabelSlot {
    std::int32_t slot = -1;
    std::int32_t lowest = 0;
    std::int32_t values = 0;
    std::uint64_t stride = 0;  // the state's change per unit of the slot's value
  };

  std::int32_t slot_of([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                       std::size_t k) const {
    if constexpr (FixedRelabelSlots<Modules>) {
      return std::int32_t(Modules::relabel_slot(decltype(g)::value, i));
    } else {
      return relabels_[k].slot;
    }
  }
  // Cold: the environment broke the promise relabelling learns by.
  [[noreturn, gnu::noinline, gnu::cold]] void static_changed(const Core<Modules>& core,
                                                             std::size_t p,
                                                             std::int32_t now) const {
    throw std::logic_error("relabelling: the static sensor '" + core.layout[p].name + "' (slot " +
                           std::to_string(p) + ") changed within an episode, from " +
                           std::to_string(start_[p]) + " to " + std::to_string(now) +
                           "; a relabel slot must be constant within an episode");
  }

  std::vector<RelabelSlot> relabels_;
  bool ends_by_condition_ = false;   // the spec declares when episodes end
  std::vector<std::int32_t> start_;  // the episode's first observation
  std::vector<std::int32_t> next_;   // scratch: the next observation, relabelled in place
};

// The room for module sets that cannot relabel (generated code whose modules name no relabel
// slot, module sets without relabel slots): empty, and its update compiles to nothing.
struct NoRelabelling {
  static constexpr bool kRelabels = false;

  NoRelabelling() = default;
  template <class Core>
  explicit NoRelabelling(const Core& core) {
    if (core.config.relabel) {
      refuse_relabelling();
    }
  }
  static constexpr std::int32_t slot(std::size_t) { return -1; }
  struct Episode {};
  static Episode fresh_episode() { return {}; }
  static void swap_episode(Episode&) noexcept {}
  void begin_episode(Observation) {}
  void take(const auto&, Observation) {}
  template <LearnerKind, class Payments>
  void learn(auto&, const Payments&, const auto&, auto, std::int64_t, std::size_t, const auto&,
             std::uint64_t, std::uint64_t, std::int32_t, bool, bool) {}
};

// Whether any module can relabel: for module sets whose slots are constants (generated code),
// only if one of them names a slot, so that the relabelling code is compiled only into the
// agents that can run it.
template <ModuleSet Modules>
constexpr bool may_relabel() {
  if constexpr (FixedRelabelSlots<Modules>) {
    for (std::int32_t g = 0; g < Modules::group_count(); ++g) {
      if (Modules::relabel_slot(g, 0) >= 0) {
        return true;
      }
    }
    return false;
  } else {
    return HasRelabelSlots<Modules>;
  }
}

template <ModuleSet Modules>
using RelabellingFor =
    std::conditional_t<may_relabel<Modules>(), Relabelling<Modules>, NoRelabelling>;

}  // namespace rewardc::modular
