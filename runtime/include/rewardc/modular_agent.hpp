// The modular agent (Whitehead, Karlsson & Tenenberg 1993): one tabular learner per module,
// combined by an arbiter over the modules active in the current state. Generated agents and
// the dynamic agent are both this template, so they learn and decide bit for bit alike.
#pragma once

#include <cassert>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rewardc/agent_config.hpp"
#include "rewardc/agent_features.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_loss.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/modular/arbitration.hpp"
#include "rewardc/modular/base_voters.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/modular/episode_end.hpp"
#include "rewardc/modular/merged_modules.hpp"
#include "rewardc/modular/objective_payments.hpp"
#include "rewardc/modular/relabelling.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/q_table.hpp"
#include "rewardc/rng.hpp"
#include "rewardc/sparse_q_table.hpp"

namespace rewardc {

// Use:
//   agent.begin_episode(obs)              -> the first action (exploring)
//   agent.observe(next_obs, terminated)   -> learns from the transition, returns the next
//                                            action (exploring), or -1 when terminated
//   agent.act()                           -> the action chosen last, to take now
//   agent.greedy(obs)                     -> the arbiter's greedy choice in obs; learns nothing
// A truncated episode (a step cap) is observed as not terminated, so it bootstraps; then the
// caller starts the next one with begin_episode and the returned action is dropped.
//
// Several episodes at once (lanes, for K environments stepped in lockstep): one agent, one set
// of tables, one step count and one RNG, with each episode but the one in the agent kept in an
// EpisodeContext (episode_context()); swap_episode(c) before and after that episode's calls.
// Each lane then behaves as a single agent would, on the tables all lanes share.
//
// Replay (AgentConfig::replay = n > 0, with the q or the mean learner): the agent keeps each update
// an episode makes (the real ones and the relabelled ones, each with the reward it learned and the
// row it bootstrapped on) and, when the episode ends, makes them again n times, each pass from the
// last update to the first, with targets computed anew from the tables. The updates are the same
// transitions learned the same way, so replay changes how fast the modules learn, not what they
// learn. An episode ends at a terminal observe, at the next begin_episode (a truncation) or at
// abandon_episode; one longer than replay_capacity updates is replayed in chunks, each as it fills.
// Loading a checkpoint discards the updates pending. Replay draws nothing and counts no step; each
// replayed update counts as a visit.
//
// Achievement modules: when a module's latched slot becomes true its last update is terminal
// (no bootstrap); it then neither learns nor votes until the next episode. A module whose slot
// is already true when the episode begins sits it out. What an achievement (latched, or paid
// once) and the constant terms pay is the spec's objective (modular/objective_payments.hpp).
//
// Transition rewards (a module set with transition_reward, module_set.hpp, for a spec's prev
// and became): the API stays the same; the agent keeps its own copy of the observation before
// each transition (begin_episode's, then each observe's), in a buffer allocated when it is
// built, and reads every module reward on that pair. Without them it keeps no copy.
//
// The agent is a facade over a core and its rooms, in rewardc/modular/:
//   core.hpp                the tables, the module states, the episode, choosing, the TD step
//   base_voters.hpp         who votes when nothing is merged: the base modules
//   objective_payments.hpp  an achievement's payment and the constant terms' shares
//   arbitration.hpp         the arbitration statistics (AgentConfig::arbitration), the judge
//   merged_modules.hpp      merging (AgentConfig::merge): merged modules as voters
//   relabelling.hpp         relabelled learning (AgentConfig::relabel)
//   episode_end.hpp         the spec's declared end, checked on every transition
// A step checks the environment's promises, counts itself, and runs the core's step with the
// rooms its configuration turns on; a room that is off is an empty stand-in (NoJudge,
// BaseVoters, NoRelabelling), so the step without it is the code it was before it existed. The
// learner and the arbiter are chosen once per step; each combination is its own instantiation.
// A new feature is one more room: its header, a member here, and its place in the step.
//
// Features (agent_features.hpp) says which rooms the type carries at all: a room compiled out
// is its stand-in (NoArbitration, NoMerging), and a configuration that asks for it is refused
// by the constructor. ModularAgent<Modules> carries every room.
template <ModuleSet Modules, AgentFeatures Features = all_features>
class ModularAgent {
  static_assert(Features.arbitration || !Features.merging,
                "merging needs the arbitration statistics: its judge finds what to merge");
  using Core = modular::Core<Modules>;

 public:
  ModularAgent(Modules modules, const ObservationLayout& environment_layout, AgentConfig config);

  std::int32_t begin_episode(Observation obs);

  std::int32_t act() const { return core_.action; }
  // The action actually taken is `action`, not the one the agent chose (demonstrations,
  // tests). Sarsa then bootstraps on it.
  void override_action(std::int32_t action) {
    if (action < 0 || action >= core_.action_count) {
      throw std::out_of_range("action " + std::to_string(action) + " is not in 0 .. " +
                              std::to_string(core_.action_count - 1));
    }
    core_.action = action;
  }
  bool in_episode() const { return core_.in_episode; }
  // Abandons the episode in progress, learning nothing more from it but its replay: the next
  // is begun with begin_episode, and observe() is refused until then.
  void abandon_episode() { core_.end_episode(); }

  std::int32_t observe(Observation next, bool terminated);

  // The arbiter's greedy choice in obs (ties at random from the agent's stream). Modules vote
  // whose achievement slot is false in obs (latched: true means achieved) and that are active.
  std::int32_t greedy(Observation obs) { return greedy(obs, core_.rng); }
  std::int32_t greedy(Observation obs, Rng& tie_breaker);

  // Explanations: module k's Q-values in obs, one per action.
  std::span<const float> module_q_values(std::size_t k, Observation obs);
  // Whether module k votes in the current state of the episode.
  bool module_voting(std::size_t k) const { return core_.states.at(k).active; }
  std::uint64_t module_state(std::size_t k) const { return core_.states.at(k).state; }

  // Module k's relabel slot, as the agent checked it; -1 if it relabels nothing or relabelling
  // is off.
  std::int32_t module_relabel_slot(std::size_t k) const {
    const ModuleRef& checked = core_.refs.at(k);  // std::out_of_range for a k that is no module
    (void)checked;
    return relabel_.slot(k);
  }
  std::size_t module_count() const { return core_.refs.size(); }
  const ModuleRef& module(std::size_t k) const { return core_.refs.at(k); }
  std::int32_t action_count() const { return core_.action_count; }
  const AgentConfig& config() const { return core_.config; }
  const ObservationLayout& layout() const { return core_.layout; }
  Modules& modules() { return core_.modules; }

  std::vector<QTable>& tables() { return core_.tables; }
  const std::vector<QTable>& tables() const { return core_.tables; }
  Rng& rng() { return core_.rng; }
  const Rng& rng() const { return core_.rng; }
  // Transitions observed so far: the t of the exploration schedule.
  std::uint64_t steps() const { return core_.steps; }
  void set_steps(std::uint64_t steps) { core_.steps = steps; }
  // Whether load_checkpoint must wait for the episode's end: merged modules are replaced only
  // between episodes (restore_merged), so an agent that carries them loads between episodes.
  static constexpr bool restores_between_episodes_only = Features.merging;
  // Forgets the updates the episode in progress would replay (load_checkpoint, which replaces
  // the tables they were made on). The episode goes on.
  void discard_replay() { core_.replay_log.clear(); }

  // What the arbitration statistics counted (all 0 when they are off). They are a measure of
  // this agent object's training, not part of its state: checkpoints do not carry them.
  const ArbitrationStats& arbitration_stats() const { return arbitration_.stats(); }
  // The scales they judge by: module k's, and the spec reward's (max |R| over the range the
  // module ranges and the constant terms give it). Empty and 0 when the statistics are off.
  std::span<const ModuleScale> module_scales() const { return arbitration_.scales(); }
  double reward_scale() const { return arbitration_.reward_scale(); }
  // Whether the ranges allow any penalty at all; if not, no transition's reward is computed.
  bool penalties_possible() const { return arbitration_.penalties_possible(); }

  // Merging (AgentConfig::merge): the merged modules in creation order, their rows, and what
  // the bound on merged states refused. Checkpoints carry the first two.
  std::span<const MergedModule> merged_modules() const { return merged_.modules(); }
  const SparseQTable& merged_table() const { return merged_.table(); }
  const MergeStats& merge_stats() const { return merged_.stats(); }
  // Merged module j's Q-row in obs, or null where it has no row or would not vote (a
  // constituent achieved, or superseded by an earlier merged module). For explanations.
  const float* merged_q_values(std::size_t j, Observation obs) {
    core_.check_size(obs);
    return merged_.q_values(core_, j, obs);
  }
  // Whether merged module j votes in the current state of the episode (and so supersedes its
  // constituents, which module_voting then reports as not voting).
  bool merged_voting(std::size_t j) const { return merged_.voting(j); }
  // Why merged modules and their rows (a checkpoint's) do not fit this agent, if they do
  // not: constituents that exist, rows of known merged modules, of this action count, at
  // states the constituents have, as many as each module says, within the bound.
  std::optional<std::string> merged_fit_error(const std::vector<MergedModule>& merged,
                                              const SparseQTable& table) const {
    return Merged::fit_error(core_, merged, table);
  }
  // Replaces the merged modules and their rows with ones that fit (merged_fit_error). Only
  // between episodes.
  void restore_merged(std::vector<MergedModule> merged, SparseQTable table) {
    merged_.restore(core_, std::move(merged), std::move(table));
  }

  // Pre-activation (docs/merging.md, "Pre-activation"): merged module a + b active before
  // training in `states` (each the pair of a's and b's states, the lower module's first, as
  // MergedPairState says), where an approximate decomposition's residual is not zero. It is
  // created if it does not exist yet (trigger residual, at the current step, `discrepancy` the
  // residual's largest |value|); each state not marked yet gets a row that starts as the
  // constituents' summed rows, exactly as a mark during training does, and counts as a
  // residual mark. Draws nothing. Only between episodes; refused whole, changing nothing, when
  // the new states would pass the bound on merged states or do not fit the constituents.
  void preactivate(std::uint32_t a, std::uint32_t b, std::span<const MergedPairState> states,
                   double discrepancy = 0);

 private:
  using Arbitration = std::conditional_t<Features.arbitration, modular::Arbitration<Modules>,
                                         modular::NoArbitration>;
  using Merged =
      std::conditional_t<Features.merging, modular::MergedModules<Modules>, modular::NoMerging>;
  using Relabel = modular::RelabellingFor<Modules>;

 public:
  // An episode's state apart from the agent: the modules' states, the observation before the
  // transition, the pending action, whether an episode is in progress, and what the rooms keep
  // of one episode (the judge's last decision, the merged modules' activity, relabelling's
  // first observation). With contexts, one agent (one set of tables, one step count, one RNG)
  // carries several episodes at once, one "lane" each: the episode in the agent is one lane,
  // each other lane's waits in a context, and swap_episode exchanges them. The swap is outside
  // the step, which stays what it was: a step sees only the episode in the agent.
  class EpisodeContext {
   public:
    bool in_episode() const { return core_.in_episode; }
    std::int32_t action() const { return core_.action; }

   private:
    friend class ModularAgent;
    typename Core::Episode core_;
    typename modular::EpisodeEnd<Modules>::Episode end_;
    typename Arbitration::Episode judge_;
    typename Merged::Episode merged_;
    typename Relabel::Episode relabel_;
  };
  // A context not in an episode, sized for this agent (it allocates; swapping it does not).
  EpisodeContext episode_context() const {
    EpisodeContext c;
    c.core_ = core_.fresh_episode();
    c.end_ = episode_end_.fresh_episode();
    c.judge_ = arbitration_.fresh_episode();
    c.merged_ = merged_.fresh_episode();
    c.relabel_ = relabel_.fresh_episode();
    return c;
  }
  // Exchanges the episode in the agent with c's; twice is the identity. Swapping allocates
  // nothing, but for a merged module created since c was last swapped (its activity entry).
  // restore_merged and preactivate are only for when no context is in an episode either: they
  // replace the merged modules the contexts' activity refers to.
  // Once a step in lockstep training: inline, and the rooms a configuration leaves off, which
  // never read their share of an episode, are not swapped (the configuration is fixed).
  void swap_episode(EpisodeContext& c) {
    if (c.core_.states.size() != core_.states.size() ||
        c.core_.previous.size() != core_.previous.size()) [[unlikely]] {
      wrong_context(c);
    }
    core_.swap_episode(c.core_);
    episode_end_.swap_episode(c.end_);
    if (core_.config.arbitration.enabled) [[unlikely]] {
      arbitration_.swap_episode(c.judge_);
    }
    if (core_.config.merge.enabled) [[unlikely]] {
      merged_.swap_episode(c.merged_);
    }
    if (core_.config.relabel) [[unlikely]] {
      relabel_.swap_episode(c.relabel_);
    }
  }

 private:
  static AgentConfig checked_features(AgentConfig config) {
    if (const std::optional<std::string> why = feature_conflict(Features, config)) {
      throw std::invalid_argument(*why);
    }
    return config;
  }

  [[noreturn, gnu::noinline, gnu::cold]] void wrong_context(const EpisodeContext& c) const {
    throw std::invalid_argument("swap_episode: the context was made for another agent (" +
                                std::to_string(c.core_.states.size()) + " modules; this one has " +
                                std::to_string(core_.states.size()) + ")");
  }

  // An episode's first choice, judged when the statistics are on.
  template <class Voters>
  std::int32_t first_choice(Voters& voters) {
    const std::int32_t chosen = core_.with_arbiter(
        [&]<ArbiterKind Arbiter>() { return core_.template choose<Arbiter>(voters); });
    if (core_.config.arbitration.enabled) [[unlikely]] {
      arbitration_.note_decision(core_, voters, chosen, false);
    }
    return chosen;
  }

  // The core's step for the configured learner and arbiter, with these rooms. Relabelling
  // rooms only ever see the q and the mean learner (AgentConfig::validate refuses the others),
  // so their step is not compiled for the two-pass learners.
  // Always inline: the rooms are references into this agent, which the compiler sees only here.
  template <class R>
  [[gnu::always_inline]] inline std::int32_t step(Observation next, bool terminated, R rooms) {
    const std::int32_t chosen = learn_step(next, terminated, rooms);
    core_.end_step(next);
    return chosen;
  }
  template <class R>
  [[gnu::always_inline]] inline std::int32_t learn_step(Observation next, bool terminated,
                                                        R rooms) {
    const LearnerKind kind = core_.config.learner.kind;
    if constexpr (!R::Relabel::kRelabels) {
      if (kind == LearnerKind::sarsa) {
        return core_.with_arbiter([&]<ArbiterKind Arbiter>() {
          return core_.template td_step<LearnerKind::sarsa, Arbiter>(next, terminated, rooms);
        });
      }
      if (kind == LearnerKind::global_greedy) {
        return core_.with_arbiter([&]<ArbiterKind Arbiter>() {
          return core_.template td_step<LearnerKind::global_greedy, Arbiter>(next, terminated,
                                                                             rooms);
        });
      }
    }
    if (kind == LearnerKind::mean) {
      return core_.with_arbiter([&]<ArbiterKind Arbiter>() {
        return core_.template td_step<LearnerKind::mean, Arbiter>(next, terminated, rooms);
      });
    }
    return core_.with_arbiter([&]<ArbiterKind Arbiter>() {
      return core_.template td_step<LearnerKind::q_learning, Arbiter>(next, terminated, rooms);
    });
  }
  // Out of line, so that the unmeasured steps' code stays as compact as without statistics.
  [[gnu::noinline]] std::int32_t observe_measured(Observation next, bool terminated);
  // Merging needs the statistics (AgentConfig::validate): its judge finds what to merge.
  [[gnu::noinline]] std::int32_t observe_merging(Observation next, bool terminated);
  // Relabelled learning's step, out of line like the measured one: the promise checked before
  // anything learns, the step counted, then the one-pass step with relabelling.
  [[gnu::noinline]] std::int32_t observe_relabelled(Observation next, bool terminated);

  Core core_;
  modular::EpisodeEnd<Modules> episode_end_;
  modular::ObjectivePayments payments_;
  Arbitration arbitration_;
  Merged merged_;
  [[no_unique_address]] Relabel relabel_;
  // The stand-ins for the rooms a step runs without.
  [[no_unique_address]] modular::BaseVoters base_voters_;
  [[no_unique_address]] modular::NoJudge no_judge_;
  [[no_unique_address]] modular::NoRelabelling no_relabel_;
};

// Out of the class, so that a translation unit that declares an instantiation extern (the
// dynamic agent's, analyzer/dynamic/dynamic_modules.hpp) does not compile these again.
template <ModuleSet Modules, AgentFeatures Features>
ModularAgent<Modules, Features>::ModularAgent(Modules modules,
                                              const ObservationLayout& environment_layout,
                                              AgentConfig config)
    : core_(std::move(modules), environment_layout, checked_features(std::move(config))),
      episode_end_(core_),
      payments_(core_.modules, core_.refs, core_.config.learner.gamma),
      arbitration_(core_, payments_.offset()),
      merged_(core_),
      relabel_(core_) {}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::begin_episode(Observation obs) {
  core_.check_size(obs);
  // The episode before, truncated, ends here.
  if (!core_.replay_log.empty()) [[unlikely]] {
    core_.replay_episode();
  }
  core_.begin_states(obs);
  if (core_.config.relabel) [[unlikely]] {
    relabel_.begin_episode(obs);
  }
  if constexpr (Features.merging) {
    if (core_.config.merge.enabled) [[unlikely]] {
      merged_.resolve(core_, false);
      core_.action = first_choice(merged_);
      return core_.action;
    }
  }
  core_.action = first_choice(base_voters_);
  return core_.action;
}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::observe(Observation next, bool terminated) {
  core_.check_size(next);
  if (!core_.in_episode) {
    throw std::logic_error("observe() outside an episode: call begin_episode() first");
  }
  if constexpr (HasTermination<Modules>) {
    if (episode_end_.declared()) [[unlikely]] {
      episode_end_.check(core_, next, terminated);
    }
  }
  // With replay, a log that might not hold this step's updates is replayed first.
  if (core_.records && core_.replay_log.full()) [[unlikely]] {
    core_.replay_episode();
  }
  if constexpr (Relabel::kRelabels) {
    if (core_.config.relabel) [[unlikely]] {
      if (terminated && !episode_end_.declared()) [[unlikely]] {
        episode_end_.undeclared_end(core_);
      }
      return observe_relabelled(next, terminated);
    }
  }
  ++core_.steps;
  if constexpr (Features.merging) {
    if (core_.config.merge.enabled) [[unlikely]] {
      return observe_merging(next, terminated);
    }
  }
  if constexpr (Features.arbitration) {
    if (core_.config.arbitration.enabled) [[unlikely]] {
      return observe_measured(next, terminated);
    }
  }
  return step(next, terminated, modular::Rooms{base_voters_, no_judge_, no_relabel_, payments_});
}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::greedy(Observation obs, Rng& tie_breaker) {
  core_.check_size(obs);
  if constexpr (Features.merging) {
    if (core_.config.merge.enabled) [[unlikely]] {
      return core_.greedy(merged_, obs, tie_breaker);
    }
  }
  return core_.greedy(base_voters_, obs, tie_breaker);
}

template <ModuleSet Modules, AgentFeatures Features>
std::span<const float> ModularAgent<Modules, Features>::module_q_values(std::size_t k,
                                                                        Observation obs) {
  const ModuleRef& m = core_.refs.at(k);
  const auto s = std::uint64_t(core_.modules.index(m.group, m.member, obs));
  assert(s < core_.tables[std::size_t(m.group)].states() && "a module's index is below its states");
  return {core_.tables[std::size_t(m.group)].row(m.member, s), std::size_t(core_.action_count)};
}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::observe_measured(Observation next, bool terminated) {
  if constexpr (Features.arbitration) {
    return step(next, terminated,
                modular::Rooms{base_voters_, arbitration_, no_relabel_, payments_});
  } else {
    return step(next, terminated, modular::Rooms{base_voters_, no_judge_, no_relabel_, payments_});
  }
}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::observe_merging(Observation next, bool terminated) {
  if constexpr (Features.merging) {
    return step(next, terminated, modular::Rooms{merged_, arbitration_, no_relabel_, payments_});
  } else {
    return observe_measured(next, terminated);
  }
}

template <ModuleSet Modules, AgentFeatures Features>
std::int32_t ModularAgent<Modules, Features>::observe_relabelled(Observation next,
                                                                 bool terminated) {
  relabel_.take(core_, next);
  ++core_.steps;
  if constexpr (Features.arbitration) {
    if (core_.config.arbitration.enabled) {
      return step(next, terminated,
                  modular::Rooms{base_voters_, arbitration_, relabel_, payments_});
    }
  }
  return step(next, terminated, modular::Rooms{base_voters_, no_judge_, relabel_, payments_});
}

template <ModuleSet Modules, AgentFeatures Features>
void ModularAgent<Modules, Features>::preactivate(std::uint32_t a, std::uint32_t b,
                                                  std::span<const MergedPairState> states,
                                                  double discrepancy) {
  merged_.preactivate(core_, a, b, states, discrepancy);
}

}  // namespace rewardc
