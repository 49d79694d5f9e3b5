// The ModuleSet concept: what ModularAgent needs to know about its modules. Generated code
// (through StaticModules) and the compiler's IR-interpreting module set both satisfy it.
#pragma once

#include <concepts>
#include <cstdint>
#include <span>
#include <utility>

#include "rewardc/observation_layout.hpp"

namespace rewardc {

using Observation = std::span<const std::int32_t>;

// The contract, for a module set `m` (held by value inside the agent):
//
//   m.group_count() -> std::int32_t             number of groups G >= 1. A group is one module
//                                               or one family of modules with the same shape.
//   m.family_size(g) -> std::int64_t            members of group g (1 for a lone module).
//   m.states(g) -> std::uint64_t                states of each member of group g (> 0).
//   m.achievement_slot(g, i) -> std::int32_t    the observation slot of member i's achievement
//                                               (a latched bool), or -1 if it is not one.
//   m.action_count() -> std::int32_t            actions A >= 1, in the spec's order.
//   m.layout() -> ObservationLayout             the sensors the spec expects, slot by slot.
//   m.index(g, i, obs) -> std::uint64_t         member i's state: a mixed-radix number over
//                                               its sensors, in [0, states(g)). Must not fail.
//   m.reward(g, i, obs, a) -> double            member i's reward for the transition that
//                                               took action a and reached obs.
//
// and optionally, for merged modules that supersede others in some states:
//
//   m.active(g, i, obs) -> bool                 whether member i votes and learns in obs.
//                                               Without it every module is active.
//
// g is an std::int32_t in [0, G), i an std::int64_t in [0, family_size(g)), obs an
// Observation (one std::int32_t per slot of layout(), each in its slot's domain), a an
// std::int32_t in [0, A). index, reward and active are the hot path: called once per module
// per step, they must not allocate. They may be non-const (an interpreter keeps scratch
// state); the rest is read once, when the agent is built.
template <class M>
concept ModuleSet = requires(M& m, const M& cm, std::int32_t g, std::int64_t i, Observation obs,
                             std::int32_t a) {
  { cm.group_count() } -> std::convertible_to<std::int32_t>;
  { cm.family_size(g) } -> std::convertible_to<std::int64_t>;
  { cm.states(g) } -> std::convertible_to<std::uint64_t>;
  { cm.achievement_slot(g, i) } -> std::convertible_to<std::int32_t>;
  { cm.action_count() } -> std::convertible_to<std::int32_t>;
  { cm.layout() } -> std::convertible_to<ObservationLayout>;
  { m.index(g, i, obs) } -> std::convertible_to<std::uint64_t>;
  { m.reward(g, i, obs, a) } -> std::convertible_to<double>;
};

// Optionally, a module set whose members' indices share a part (a family's members all read the
// agent's position): m.shared_index(g, obs), computed once for group g, and
// m.member_index(g, i, obs, shared), which equals m.index(g, i, obs). The agent's step then
// computes the shared part once a group.
template <class M>
concept HasSharedIndex = requires(const M& m, std::int32_t g, std::int64_t i, Observation obs,
                                  std::uint64_t shared) {
  { m.shared_index(g, obs) } -> std::convertible_to<std::uint64_t>;
  { m.member_index(g, i, obs, shared) } -> std::convertible_to<std::uint64_t>;
};

template <class M>
concept HasActiveModules = requires(M& m, std::int32_t g, std::int64_t i, Observation obs) {
  { m.active(g, i, obs) } -> std::convertible_to<bool>;
};

// Optionally, for module sets whose rewards read the observation before the transition too
// (a spec's prev and became):
//
//   m.transition_reward(g, i, previous, next, a) -> double
//                                               member i's reward for the transition from
//                                               previous by action a to next. previous is
//                                               the observation the agent saw last: on an
//                                               episode's first transition, the episode's
//                                               first observation.
//
// With it the agent reads every module reward through transition_reward, never through
// reward, and keeps a copy of the observation before each transition, allocated when the
// agent is built; without it the agent keeps none, and its step is what it was before
// transition rewards existed. The agent passes previous as that copy, a
// const std::vector<std::int32_t>& that converts to an Observation, so that a module set
// that reads it on some paths only may take it as a template parameter and make the
// Observation there. The hot path, like reward: it must not allocate. A module set
// that knows only at run time whether any module reads previous (an interpreter) may also say
//
//   m.reads_previous() -> bool                  false: no module's transition_reward reads
//                                               previous; the agent then keeps no copy and
//                                               passes an empty observation for previous.
//                                               Read once.
template <class M>
concept HasTransitionRewards = requires(M& m, std::int32_t g, std::int64_t i, Observation previous,
                                        Observation next, std::int32_t a) {
  { m.transition_reward(g, i, previous, next, a) } -> std::convertible_to<double>;
};

template <class M>
concept SaysWhetherItReadsPrevious = HasTransitionRewards<M> && requires(const M& cm) {
  { cm.reads_previous() } -> std::convertible_to<bool>;
};

// Optionally, for achievements paid once (the spec's c * became(s), s latched):
//
//   m.achievement_pays_once(g) -> bool          whether group g's achievement pays its reward
//                                               only on the transition that sets its slot (0
//                                               before and after), rather than on that one
//                                               and every later one, as a latched c * s does.
//                                               A family's members share one kind. Read only
//                                               for groups with achievements.
//
// Read once, when the agent is built; without it every achievement is latched. What each
// kind is paid, and which gamma it allows: modular/objective_payments.hpp.
template <class M>
concept HasPayOnceAchievements = requires(const M& cm, std::int32_t g) {
  { cm.achievement_pays_once(g) } -> std::convertible_to<bool>;
};

// Optionally, for relabelled learning (AgentConfig::relabel; see ModularAgent's class comment):
//
//   m.relabel_slot(g, i) -> std::int32_t        the observation slot member i may relabel, or
//                                               -1. The promise: a sensor of member i that is
//                                               constant within an episode (static), on which
//                                               the dynamics of member i's other sensors do
//                                               not depend, so that an observed transition is
//                                               also one for every other value of that slot.
//                                               The analyzer checks it; the agent trusts it,
//                                               except that it refuses a slot that changes
//                                               within an episode.
//
// Read once, when the agent is built; without it no module relabels.
template <class M>
concept HasRelabelSlots = requires(const M& cm, std::int32_t g, std::int64_t i) {
  { cm.relabel_slot(g, i) } -> std::convertible_to<std::int32_t>;
};

// Optionally, each module's reward range as the analysis found it (its reward_low and
// reward_high): what the arbitration statistics judge its values against
// (arbitration_loss.hpp). The agent needs them only when those statistics are on.
//
//   m.reward_range(g, i) -> RewardRange         low <= high, the reward in [low, high].
struct RewardRange {
  double low = 0;
  double high = 0;
};

template <class M>
concept HasRewardRanges = requires(const M& cm, std::int32_t g, std::int64_t i) {
  { cm.reward_range(g, i) } -> std::convertible_to<RewardRange>;
};

// Optionally, the spec's constant terms, which no module holds (the analysis's
// constant_offset): spec reward == sum of the modules' rewards + constant_offset().
//
//   m.constant_offset() -> double               0 when absent.
//
// ModularAgent pays it to every module on each step the module learns, up to its goal or the
// episode's end (modular/objective_payments.hpp, "Constant terms"), or to one group alone:
//
//   m.constant_payer() -> std::int32_t          the group that is paid the constant terms, a
//                                               lone module that sees the episode's end; -1
//                                               (or absent): every module.
template <class M>
concept HasConstantOffset = requires(const M& cm) {
  { cm.constant_offset() } -> std::convertible_to<double>;
};

template <class M>
concept HasConstantPayer = requires(const M& cm) {
  { cm.constant_payer() } -> std::convertible_to<std::int32_t>;
};

// Optionally, when the spec says an episode ends (`terminates when COND` or `terminates never`):
//
//   m.termination_kind() -> TerminationKind     undeclared: the environment decides.
//   m.terminates(obs) -> bool                   the condition on the state reached (when).
//   m.termination_slots() -> span of int32      the slots the condition reads, for messages.
//
// With a declared end the agent checks every transition's terminated flag against it before it
// learns anything (a mismatch is an error naming the step and the slots), and relabelled
// updates take their end from the condition on the relabelled observation.
enum class TerminationKind : std::uint8_t { undeclared, when, never };

template <class M>
concept HasTermination = requires(M& m, const M& cm, Observation obs) {
  { cm.termination_kind() } -> std::convertible_to<TerminationKind>;
  { m.terminates(obs) } -> std::convertible_to<bool>;
  { cm.termination_slots() } -> std::convertible_to<std::span<const std::int32_t>>;
};

// Optionally, M::terminates_slowly (a constant true): terminates() interprets the condition
// (the dynamic agent's), so the agent keeps its last value with its slots' values and asks again
// only when they change. Compiled conditions are asked every time: a compare costs what they do.
template <class M>
concept TerminatesSlowly = HasTermination<M> && requires {
  requires M::terminates_slowly;
};

// What the code generator emits, one struct per module or module family:
//
//   struct VisitGoal {                                        // family `visited[i] / N`
//     static constexpr std::uint64_t states = 800;
//     static constexpr std::int64_t family_size = 10;
//     static constexpr bool achievement = true;
//     static constexpr std::int32_t achievement_slot(std::int64_t i) { return 2 + i; }
//     static std::uint64_t index(Observation obs, std::int64_t i);
//     static double reward(Observation obs, std::int32_t action, std::int64_t i);
//   };
//
// achievement_slot is only read when achievement is true. A module whose reward reads the
// observation before the transition says so, and its reward takes that observation first:
//
//     static constexpr bool reads_previous = true;
//     static double reward(Observation previous, Observation obs, std::int32_t action,
//                          std::int64_t i);                       // instead of the above
//
// StaticModules then offers transition_reward (HasTransitionRewards), which reads the other
// modules' one-observation rewards on the observation reached, and its reward(g, i, obs, a)
// reads such a module on (obs, obs), as a transition without a predecessor. An achievement
// paid once (HasPayOnceAchievements) says
//
//     static constexpr bool pays_once = true;                     // only with achievement
//
// and StaticModules offers achievement_pays_once when some module says it. A module may also say
//
//     static constexpr RewardRange reward_range(std::int64_t i);   // member i's, optional
//
// (the code generator writes it for every module), and StaticModules offers reward_range when
// every module does. A module may name a relabel slot (HasRelabelSlots) too:
//
//     static constexpr bool relabels = true;
//     static constexpr std::int32_t relabel_slot(std::int64_t i);  // member i's static slot
//
// relabel_slot, like achievement_slot, is only read when relabels is true; StaticModules'
// relabel_slot(g, i) is -1 for a module without `relabels`. And one struct for the task:
//
//   struct Task {
//     static constexpr std::int32_t action_count = 4;
//     static ObservationLayout layout();
//     static constexpr double constant_offset = 0;  // optional: the spec's constant terms
//   };
// A module whose reward reads the observation before the transition: `reads_previous` true.
// A type without the member reads the observation reached alone.
template <class M>
concept StaticModuleSaysReadsPrevious = requires {
  { M::reads_previous } -> std::convertible_to<bool>;
};
template <class M>
concept StaticModuleReadsPrevious = StaticModuleSaysReadsPrevious<M> && bool(M::reads_previous);

// Its reward, of the one form or the other.
template <class M>
concept StaticModuleRewardForm = (!StaticModuleReadsPrevious<M> &&
                                  requires(Observation obs, std::int32_t a, std::int64_t i) {
                                    { M::reward(obs, a, i) } -> std::convertible_to<double>;
                                  }) ||
                                 (StaticModuleReadsPrevious<M> &&
                                  requires(Observation previous, Observation obs, std::int32_t a,
                                           std::int64_t i) {
                                    {
                                      M::reward(previous, obs, a, i)
                                      } -> std::convertible_to<double>;
                                  });

template <class M>
concept StaticModule = requires(Observation obs, std::int64_t i) {
  { M::states } -> std::convertible_to<std::uint64_t>;
  { M::family_size } -> std::convertible_to<std::int64_t>;
  { M::achievement } -> std::convertible_to<bool>;
  { M::index(obs, i) } -> std::convertible_to<std::uint64_t>;
}
&&StaticModuleRewardForm<M> && (!M::achievement || requires(std::int64_t i) {
  { M::achievement_slot(i) } -> std::convertible_to<std::int32_t>;
});

// An achievement paid once: `pays_once` true. A type without the member is latched.
template <class M>
concept StaticModuleSaysPaysOnce = requires {
  { M::pays_once } -> std::convertible_to<bool>;
};
template <class M>
concept StaticModulePaysOnce = StaticModuleSaysPaysOnce<M> && bool(M::pays_once);

// A module that relabels: `relabels` true, and then relabel_slot(i). A type without a
// `relabels` member is a plain module.
template <class M>
concept StaticModuleSaysRelabels = requires {
  { M::relabels } -> std::convertible_to<bool>;
};

template <class M>
concept StaticModuleRelabelling = StaticModule<M> && StaticModuleSaysRelabels<M> &&
                                  bool(M::relabels) &&
                                  requires(std::int64_t i) {
  { M::relabel_slot(i) } -> std::convertible_to<std::int32_t>;
};

// StaticModules refuses relabels = true without relabel_slot, as StaticModule refuses an
// achievement without its slot, rather than read it as relabelling nothing.
template <class M>
concept StaticModuleRelabelsWell =
    !StaticModuleSaysRelabels<M> || StaticModuleRelabelling<M> || !bool(M::relabels);

template <class M>
concept StaticModuleWithRange = StaticModule<M> && requires(std::int64_t i) {
  { M::reward_range(i) } -> std::convertible_to<RewardRange>;
};

template <class T>
concept StaticTask = requires {
  { T::action_count } -> std::convertible_to<std::int32_t>;
  { T::layout() } -> std::convertible_to<ObservationLayout>;
};

// A task may also say `static constexpr double constant_offset` (generated code does).
template <class T>
concept StaticTaskWithOffset = StaticTask<T> && requires {
  { T::constant_offset } -> std::convertible_to<double>;
};

// And `static constexpr std::int32_t constant_payer`, the one group paid the constant terms
// (HasConstantPayer); generated code says it where the analysis found one.
template <class T>
concept StaticTaskWithPayer = StaticTask<T> && requires {
  { T::constant_payer } -> std::convertible_to<std::int32_t>;
};

// A task may say when its episodes end: `static constexpr rewardc::TerminationKind
// termination_kind`, `static bool terminates(Observation)` and `termination_slots` (an array of
// the slots it reads); generated code does.
template <class T>
concept StaticTaskWithTermination = StaticTask<T> && requires(Observation obs) {
  { T::termination_kind } -> std::convertible_to<TerminationKind>;
  { T::terminates(obs) } -> std::convertible_to<bool>;
  {std::span<const std::int32_t>(T::termination_slots)};
};

// Compile-time module types as a ModuleSet: group g is the g-th type. The group switch is a
// chain of constant comparisons the compiler folds; a family is a loop over members inside
// the agent, so nothing grows with N.
template <StaticTask Task, StaticModule... Modules>
class StaticModules {
  static_assert(sizeof...(Modules) > 0, "a task needs at least one module");
  static_assert((StaticModuleRelabelsWell<Modules> && ...),
                "a module with relabels = true needs relabel_slot(std::int64_t i)");
  static_assert(((!StaticModulePaysOnce<Modules> || bool(Modules::achievement)) && ...),
                "a module with pays_once = true needs achievement = true");

 public:
  static constexpr std::int32_t group_count() { return std::int32_t(sizeof...(Modules)); }
  static constexpr std::int32_t action_count() { return Task::action_count; }
  static ObservationLayout layout() { return Task::layout(); }
  static constexpr double constant_offset() {
    if constexpr (StaticTaskWithOffset<Task>) {
      return double(Task::constant_offset);
    } else {
      return 0.0;
    }
  }
  static constexpr std::int32_t constant_payer() {
    if constexpr (StaticTaskWithPayer<Task>) {
      return std::int32_t(Task::constant_payer);
    } else {
      return -1;
    }
  }

  static constexpr TerminationKind termination_kind() requires StaticTaskWithTermination<Task> {
    return Task::termination_kind;
  }
  static bool terminates(Observation obs) requires StaticTaskWithTermination<Task> {
    return Task::terminates(obs);
  }
  static std::span<const std::int32_t> termination_slots() requires
      StaticTaskWithTermination<Task> {
    return std::span<const std::int32_t>(Task::termination_slots);
  }

  static constexpr std::int64_t family_size(std::int32_t g) {
    return pick<std::int64_t>(g, []<class M>() { return std::int64_t(M::family_size); });
  }
  static constexpr std::uint64_t states(std::int32_t g) {
    return pick<std::uint64_t>(g, []<class M>() { return std::uint64_t(M::states); });
  }
  static constexpr std::int32_t achievement_slot(std::int32_t g, std::int64_t i) {
    return pick<std::int32_t>(g, [i]<class M>() -> std::int32_t {
      if constexpr (M::achievement) {
        return std::int32_t(M::achievement_slot(i));
      } else {
        return -1;
      }
    });
  }
  // -1 for a module type without `relabels` (or with it false): it relabels nothing.
  static constexpr std::int32_t relabel_slot(std::int32_t g, std::int64_t i) {
    return pick<std::int32_t>(g, [i]<class M>() -> std::int32_t {
      if constexpr (StaticModuleRelabelling<M>) {
        return std::int32_t(M::relabel_slot(i));
      } else {
        return -1;
      }
    });
  }
  static std::uint64_t index(std::int32_t g, std::int64_t i, Observation obs) {
    return pick<std::uint64_t>(g, [i, obs]<class M>() { return std::uint64_t(M::index(obs, i)); });
  }
  // A module that reads the previous observation reads obs there: a transition without a
  // predecessor, as the header's one-observation reward() says.
  static double reward(std::int32_t g, std::int64_t i, Observation obs, std::int32_t a) {
    return pick<double>(g, [i, obs, a]<class M>() { return module_reward<M>(obs, obs, a, i); });
  }
  // Only when some module reads the previous observation, so that the agent keeps it only
  // for those specs.
  static double transition_reward(std::int32_t g, std::int64_t i, Observation previous,
                                  Observation next,
                                  std::int32_t a) requires(StaticModuleReadsPrevious<Modules> ||
                                                           ...) {
    return pick<double>(
        g, [i, previous, next, a]<class M>() { return module_reward<M>(previous, next, a, i); });
  }
  static constexpr bool achievement_pays_once(std::int32_t g) requires(
      StaticModulePaysOnce<Modules> || ...) {
    return pick<bool>(g, []<class M>() { return StaticModulePaysOnce<M>; });
  }
  static constexpr RewardRange reward_range(std::int32_t g, std::int64_t i) requires(
      StaticModuleWithRange<Modules>&&...) {
    return pick<RewardRange>(g, [i]<class M>() { return RewardRange(M::reward_range(i)); });
  }

 private:
  template <class M>
  static double module_reward([[maybe_unused]] Observation previous, Observation obs,
                              std::int32_t a, std::int64_t i) {
    if constexpr (StaticModuleReadsPrevious<M>) {
      return double(M::reward(previous, obs, a, i));
    } else {
      return double(M::reward(obs, a, i));
    }
  }

  // f.template operator()<M_g>() for the g-th module type.
  template <class R, class F>
  static constexpr R pick(std::int32_t g, F&& f) {
    R result{};
    [&]<std::size_t... I>(std::index_sequence<I...>) {
      (void)((g == std::int32_t(I) ? (result = f.template operator()<Modules>(), true) : false) ||
             ...);
    }
    (std::index_sequence_for<Modules...>{});
    return result;
  }
};

}  // namespace rewardc
