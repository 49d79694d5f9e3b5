// The modular agent (Whitehead, Karlsson & Tenenberg 1993): one tabular learner per module,
// combined by an arbiter over the modules active in the current state. Generated agents and
// the dynamic agent are both this template, so they learn and decide bit for bit alike.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rewardc/agent_config.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_loss.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/q_table.hpp"
#include "rewardc/rng.hpp"
#include "rewardc/sparse_q_table.hpp"

namespace rewardc {

// Where module k (in group order, members in order) lives.
struct ModuleRef {
  std::int32_t group = 0;
  std::int64_t member = 0;
  std::int32_t achievement_slot = -1;
};

// Compile-time facts the agent specializes on when the module set offers them (StaticModules
// does, the compiler's interpreting module set does not): the action count, and the whole
// shape (groups, family sizes, states, achievement slots) as constant expressions.
template <class M>
concept FixedActionCount = requires {
  std::integral_constant<std::int32_t, M::action_count()>{};
};

template <class M>
concept FixedShape = FixedActionCount<M> && requires {
  std::integral_constant<std::int32_t, M::group_count()>{};
  std::integral_constant<std::int64_t, M::family_size(0)>{};
  std::integral_constant<std::uint64_t, M::states(0)>{};
  std::integral_constant<std::int32_t, M::achievement_slot(0, 0)>{};
};

// Relabel slots as constant expressions too (StaticModules offers them), so that relabelled
// learning folds away for the modules that relabel nothing.
template <class M>
concept FixedRelabelSlots = FixedShape<M> && HasRelabelSlots<M> && requires {
  std::integral_constant<std::int32_t, M::relabel_slot(0, 0)>{};
};

// Use:
//   agent.begin_episode(obs)              -> the first action (exploring)
//   agent.observe(next_obs, terminated)   -> learns from the transition, returns the next
//                                            action (exploring), or -1 when terminated
//   agent.act()                           -> the action chosen last, to take now
//   agent.greedy(obs)                     -> the arbiter's greedy choice in obs; learns nothing
// A truncated episode (a step cap) is observed as not terminated, so it bootstraps; then the
// caller starts the next one with begin_episode and the returned action is dropped.
//
// Achievement modules: when a module's latched slot becomes true its last update is terminal
// (no bootstrap); it then neither learns nor votes until the next episode. A module whose slot
// is already true when the episode begins sits it out.
//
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
// which compare single modules.
//
// The hot path: observe() dispatches once per step on the learner and the arbiter, to code in
// which both are constants; with a FixedShape module set the groups are unrolled, so a
// family's index, reward, achievement slot, table size and the action count fold into the
// loop. Q-learning takes one pass over the modules: each module's update needs only its own
// next row, and the arbiter's scores for the next choice are summed in the same pass (each
// module owns its rows, so a row read after that module's update is the one a later pass
// would read). Sarsa and global greedy need the arbiter's choice in s' before any update:
// two passes.
//
// Arbitration statistics (AgentConfig::arbitration, off by default; arbitration_stats.hpp):
// when on, each choice is judged right after it is made, from the rows the arbiter combined,
// and each transition's spec reward against that judgement, in functions of their own that
// only read the tables and draw nothing, so the agent chooses and learns exactly as without
// them. observe() tests the flag once and runs one of two instantiations of the learner's
// code, so that without the statistics it is the code it was before they existed. They need
// the module set's reward ranges (HasRewardRanges).
//
// Relabelled learning (AgentConfig::relabel, off by default), Hybrid Reward Architecture's
// "learn from every transition as if the fruit were there": a module may name one relabel
// slot (HasRelabelSlots), an observation slot of a static sensor among its own, one that is
// constant within an episode and on which the dynamics of the module's other sensors do not
// depend. The analyzer checks both conditions; the agent checks what it can see: that the
// slot is the layout's, not the module's achievement slot (which changes), and that the
// environment keeps its promise (a slot that changes within an episode is a std::logic_error).
// Under them, a transition (s, a, s') observed with the slot at o is also a sample of the
// transition with the slot at any other value v of its domain: the other sensors moved as
// they would have, the slot stays v, and the reward is the module's reward read on the
// relabelled s'. So after its real update an active module also updates, for each v != o in
// increasing order, the row of its state with v in place of o, with the same action, the same
// end (the achievement slot is not the relabelled one) and the same share of the constant
// terms. Only the q and the mean learner relabel: their targets do not depend on the agent's
// next choice; Sarsa's and global greedy's bootstrap on the agent's choice in the real s',
// which says nothing of the relabelled one. Merged modules are not relabelled (the two are
// refused together). Relabelling draws nothing and changes no choice: observe() tests the flag
// once and runs the one-pass code instantiated with it, the code without it being what it was.
template <ModuleSet Modules>
class ModularAgent {
  static constexpr bool kFixedShape = FixedShape<Modules>;
  // Whether any module can relabel: for module sets whose slots are constants (generated
  // code), only if one of them names a slot, so that the relabelling code is compiled only
  // into the agents that can run it (the constructor refuses relabel for the others).
  static constexpr bool kMayRelabel = [] {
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
  }();
  static constexpr std::int32_t kFixedActions = [] {
    if constexpr (FixedActionCount<Modules>) {
      return std::int32_t(Modules::action_count());
    } else {
      return std::int32_t{0};
    }
  }();
  // The arbiter's running scores: a local array (registers) when the action count is a
  // constant, else the preallocated scores_.
  using Scores = std::conditional_t<(kFixedActions > 0),
                                    std::array<double, std::size_t(std::max(kFixedActions, 1))>,
                                    std::span<double>>;

 public:
  ModularAgent(Modules modules, const ObservationLayout& environment_layout, AgentConfig config)
      : modules_(std::move(modules)), config_(config), rng_(config.seed, config.stream) {
    config_.validate();
    layout_ = modules_.layout();
    if (auto why = layout_mismatch(layout_, environment_layout)) {
      throw std::invalid_argument("the environment does not match the agent's spec: " + *why);
    }
    slot_count_ = layout_.size();
    actions_ = std::int32_t(modules_.action_count());
    if (actions_ <= 0) {
      throw std::invalid_argument("a modular agent needs at least one action");
    }
    const std::int32_t groups = std::int32_t(modules_.group_count());
    if (groups <= 0) {
      throw std::invalid_argument("a modular agent needs at least one module");
    }
    tables_.reserve(std::size_t(groups));
    for (std::int32_t g = 0; g < groups; ++g) {
      const std::int64_t members = std::int64_t(modules_.family_size(g));
      tables_.emplace_back(members, std::uint64_t(modules_.states(g)), actions_, config_.initial_q);
      group_members_.push_back(members);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::int32_t slot = std::int32_t(modules_.achievement_slot(g, i));
        if (slot >= 0) {
          const auto s = std::size_t(slot);
          if (s >= layout_.size() || layout_[s].values != 2 || layout_[s].lowest != 0) {
            throw std::invalid_argument("module " + std::to_string(refs_.size()) +
                                        ": achievement slot " + std::to_string(slot) +
                                        " is not a bool slot of the layout");
          }
        }
        refs_.push_back({g, i, slot});
        modules_state_.push_back({0, 0, slot, false, false, false});
      }
    }
    scores_.assign(std::size_t(actions_), 0.0);
    const double gamma = config_.learner.gamma;
    const bool any_achievement = std::any_of(
        refs_.begin(), refs_.end(), [](const ModuleRef& r) { return r.achievement_slot >= 0; });
    if (any_achievement && !(gamma < 1.0)) {
      throw std::invalid_argument(
          "gamma 1 with an achievement module: its reward is paid on every step after the "
          "achievement, which has no finite value; use a gamma below 1");
    }
    double offset = 0.0;
    if constexpr (HasConstantOffset<Modules>) {
      offset = double(modules_.constant_offset());
    }
    if (gamma < 1.0) {
      constant_at_end_ = offset == 0.0 ? 0.0 : -gamma * offset / (1.0 - gamma);
    } else {
      constant_each_step_ = offset;
    }
    if (config_.arbitration.enabled) {
      prepare_arbitration_stats(offset);
    }
    if (config_.merge.enabled) {
      prepare_merging();
    }
    if (config_.relabel) {
      prepare_relabelling();
    }
  }

  std::int32_t begin_episode(Observation obs) {
    check_size(obs);
    for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = modules_state_[first + std::size_t(i)];
        m.state = index_of(g, i, obs);
        m.done = achieved(g, i, m, obs);
        m.active = !m.done && is_active(g, i, obs);
      }
    });
    in_episode_ = true;
    if (config_.relabel) [[unlikely]] {
      std::copy(obs.begin(), obs.end(), relabel_start_.begin());
    }
    if (config_.merge.enabled) [[unlikely]] {
      resolve_merged(false);
    }
    action_ = with_arbiter([&]<ArbiterKind Arbiter>() {
      const std::int32_t chosen =
          config_.merge.enabled ? choose_merging<Arbiter>() : choose<Arbiter>();
      if (config_.arbitration.enabled) [[unlikely]] {
        note_decision(chosen, false);
      }
      return chosen;
    });
    return action_;
  }

  std::int32_t act() const { return action_; }
  // The action actually taken is `action`, not the one the agent chose (demonstrations,
  // tests). Sarsa then bootstraps on it.
  void override_action(std::int32_t action) {
    if (action < 0 || action >= actions_) {
      throw std::out_of_range("action " + std::to_string(action) + " is not in 0 .. " +
                              std::to_string(actions_ - 1));
    }
    action_ = action;
  }
  bool in_episode() const { return in_episode_; }

  std::int32_t observe(Observation next, bool terminated) {
    check_size(next);
    if (!in_episode_) {
      throw std::logic_error("observe() outside an episode: call begin_episode() first");
    }
    if constexpr (kMayRelabel) {
      if (config_.relabel) [[unlikely]] {
        return observe_relabelled(next, terminated);
      }
    }
    ++steps_;
    if (config_.merge.enabled) [[unlikely]] {
      return observe_merging(next, terminated);
    }
    if (config_.arbitration.enabled) [[unlikely]] {
      return observe_measured(next, terminated);
    }
    return observe_as<false>(next, terminated);
  }

  // The arbiter's greedy choice in obs (ties at random from the agent's stream). Modules vote
  // whose achievement slot is false in obs (latched: true means achieved) and that are active.
  std::int32_t greedy(Observation obs) { return greedy(obs, rng_); }
  std::int32_t greedy(Observation obs, Rng& tie_breaker) {
    check_size(obs);
    if (config_.merge.enabled) [[unlikely]] {
      return greedy_merging(obs, tie_breaker);
    }
    return with_arbiter([&]<ArbiterKind Arbiter>() {
      Scores scores = fresh_scores();
      scores_begin<Arbiter>(scores);
      bool any = false;
      for_each_group([&](auto g, std::size_t first) {
        const auto table = table_of(g);
        const std::int64_t members = members_of(g);
        for (std::int64_t i = 0; i < members; ++i) {
          const ModuleState& m = modules_state_[first + std::size_t(i)];
          if (!achieved(g, i, m, obs) && is_active(g, i, obs)) {
            any = true;
            scores_add<Arbiter>(scores, table.row(i, index_of(g, i, obs)));
          }
        }
      });
      if (!any) {
        scores_none(scores);
      }
      return argmax_random_tie(const_span(scores), tie_breaker);
    });
  }

  // Explanations: module k's Q-values in obs, one per action.
  std::span<const float> module_q_values(std::size_t k, Observation obs) {
    const ModuleRef& m = refs_.at(k);
    const auto s = std::uint64_t(modules_.index(m.group, m.member, obs));
    assert(s < tables_[std::size_t(m.group)].states() && "a module's index is below its states");
    return {tables_[std::size_t(m.group)].row(m.member, s), std::size_t(actions_)};
  }
  // Whether module k votes in the current state of the episode.
  bool module_voting(std::size_t k) const { return modules_state_.at(k).active; }
  std::uint64_t module_state(std::size_t k) const { return modules_state_.at(k).state; }

  // Module k's relabel slot, as the agent checked it; -1 if it relabels nothing or relabelling
  // is off.
  std::int32_t module_relabel_slot(std::size_t k) const {
    const ModuleRef& checked = refs_.at(k);  // std::out_of_range for a k that is no module
    (void)checked;
    return relabels_.empty() ? -1 : relabels_[k].slot;
  }
  std::size_t module_count() const { return refs_.size(); }
  const ModuleRef& module(std::size_t k) const { return refs_.at(k); }
  std::int32_t action_count() const { return actions_; }
  const AgentConfig& config() const { return config_; }
  const ObservationLayout& layout() const { return layout_; }
  Modules& modules() { return modules_; }

  std::vector<QTable>& tables() { return tables_; }
  const std::vector<QTable>& tables() const { return tables_; }
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }
  // Transitions observed so far: the t of the exploration schedule.
  std::uint64_t steps() const { return steps_; }
  void set_steps(std::uint64_t steps) { steps_ = steps; }

  // What the arbitration statistics counted (all 0 when they are off). They are a measure of
  // this agent object's training, not part of its state: checkpoints do not carry them.
  const ArbitrationStats& arbitration_stats() const { return stats_; }
  // The scales they judge by: module k's, and the spec reward's (max |R| over the range the
  // module ranges and the constant terms give it). Empty and 0 when the statistics are off.
  std::span<const ModuleScale> module_scales() const { return scales_; }
  double reward_scale() const { return reward_scale_; }
  // Whether the ranges allow any penalty at all; if not, no transition's reward is computed.
  bool penalties_possible() const { return penalty_possible_; }

  // Merging (AgentConfig::merge): the merged modules in creation order, their rows, and what
  // the bound on merged states refused. Checkpoints carry the first two.
  std::span<const MergedModule> merged_modules() const { return merged_; }
  const SparseQTable& merged_table() const { return merged_table_; }
  const MergeStats& merge_stats() const { return merge_stats_; }
  // Merged module j's Q-row in obs, or null where it has no row or would not vote (a
  // constituent achieved, or superseded by an earlier merged module). For explanations.
  const float* merged_q_values(std::size_t j, Observation obs) {
    check_size(obs);
    if (j >= merged_.size()) {
      throw std::out_of_range("no merged module " + std::to_string(j));
    }
    resolve_greedy(obs);
    return greedy_merged_row_[j] == SparseQTable::none ? nullptr
                                                       : merged_table_.row(greedy_merged_row_[j]);
  }
  // Whether merged module j votes in the current state of the episode (and so supersedes its
  // constituents, which module_voting then reports as not voting).
  bool merged_voting(std::size_t j) const { return merged_state_.at(j).active; }
  // Why merged modules and their rows (a checkpoint's) do not fit this agent, if they do
  // not: constituents that exist, rows of known merged modules, of this action count, at
  // states the constituents have, as many as each module says, within the bound.
  std::optional<std::string> merged_fit_error(const std::vector<MergedModule>& merged,
                                              const SparseQTable& table) const {
    if (!config_.merge.enabled && !merged.empty()) {
      return std::string(std::to_string(merged.size()) +
                         " merged modules, and this agent does not merge (merging is off)");
    }
    if (table.actions() != actions_ && !merged.empty()) {
      return std::string("merged rows of " + std::to_string(table.actions()) +
                         " actions; the agent has " + std::to_string(actions_));
    }
    std::vector<std::uint64_t> marks(merged.size(), 0);
    for (std::size_t j = 0; j < merged.size(); ++j) {
      const MergedModule& m = merged[j];
      if (!(m.first < m.second && m.second < refs_.size())) {
        return std::string("merged module " + std::to_string(j) + " joins modules " +
                           std::to_string(m.first) + " and " + std::to_string(m.second) +
                           "; the agent has " + std::to_string(refs_.size()));
      }
      for (std::size_t e = 0; e < j; ++e) {
        if (merged[e].first == m.first && merged[e].second == m.second) {
          return std::string("merged modules " + std::to_string(e) + " and " + std::to_string(j) +
                             " join the same two modules");
        }
      }
    }
    for (const MergedKey& key : table.keys()) {
      if (key.merged >= merged.size()) {
        return std::string("a merged row of merged module " + std::to_string(key.merged) +
                           "; there are " + std::to_string(merged.size()));
      }
      const MergedModule& m = merged[key.merged];
      if (key.first >= states_of(m.first) || key.second >= states_of(m.second)) {
        return std::string("a merged row of merged module " + std::to_string(key.merged) +
                           " at a state its constituents do not have");
      }
      ++marks[key.merged];
    }
    std::uint64_t total = 0;
    for (std::size_t j = 0; j < merged.size(); ++j) {
      if (marks[j] != merged[j].marks || merged[j].trigger_marks() != marks[j]) {
        return std::string("merged module " + std::to_string(j) + " says " +
                           std::to_string(merged[j].marks) + " marked states and has " +
                           std::to_string(marks[j]) + " rows");
      }
      total += marks[j];
    }
    if (total > config_.merge.max_merged_states) {
      return std::string(std::to_string(total) + " merged states; the bound is " +
                         std::to_string(config_.merge.max_merged_states));
    }
    return std::nullopt;
  }
  // Replaces the merged modules and their rows with ones that fit (merged_fit_error). Only
  // between episodes.
  void restore_merged(std::vector<MergedModule> merged, SparseQTable table) {
    if (in_episode_) {
      throw std::logic_error("merged modules are restored between episodes only");
    }
    if (auto why = merged_fit_error(merged, table)) {
      throw std::invalid_argument(*why);
    }
    std::uint64_t total = 0;
    for (const MergedModule& m : merged) {
      total += m.marks;
    }
    merged_ = std::move(merged);
    merged_table_ = std::move(table);
    if (merged_table_.keys().empty()) {
      merged_table_ = SparseQTable(actions_);
    }
    total_marks_ = total;
    merged_state_.assign(merged_.size(), MergedState{});
    merged_scales_.clear();
    for (const MergedModule& m : merged_) {
      merged_scales_.push_back(merged_scale(m));
    }
    grow_merge_scratch();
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
                   double discrepancy = 0) {
    if (in_episode_) {
      throw std::logic_error("merged modules are pre-activated between episodes only");
    }
    if (!config_.merge.enabled) {
      throw std::invalid_argument("pre-activation needs merging, and this agent does not merge");
    }
    const std::uint32_t first = std::min(a, b);
    const std::uint32_t second = std::max(a, b);
    if (first == second || second >= refs_.size()) {
      throw std::invalid_argument("pre-activating modules " + std::to_string(a) + " and " +
                                  std::to_string(b) + ": the agent has " +
                                  std::to_string(refs_.size()) + " modules");
    }
    std::size_t j = 0;
    while (j < merged_.size() && !(merged_[j].first == first && merged_[j].second == second)) {
      ++j;
    }
    // Checked whole before anything changes: the states the constituents have, and how many
    // are new (a state given twice or already marked counts once, or not at all).
    std::vector<MergedPairState> fresh;
    fresh.reserve(states.size());
    for (const MergedPairState& s : states) {
      if (s.first >= states_of(first) || s.second >= states_of(second)) {
        throw std::invalid_argument(
            "pre-activating modules " + std::to_string(first) + " and " + std::to_string(second) +
            " at states (" + std::to_string(s.first) + ", " + std::to_string(s.second) +
            "), which they do not have (" + std::to_string(states_of(first)) + " and " +
            std::to_string(states_of(second)) + " states)");
      }
      if (j < merged_.size() &&
          merged_table_.find({std::uint32_t(j), s.first, s.second}) != SparseQTable::none) {
        continue;
      }
      fresh.push_back(s);
    }
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    const std::uint64_t bound = config_.merge.max_merged_states;
    if (fresh.size() > bound - std::min(bound, total_marks_)) {
      throw std::invalid_argument("pre-activating " + std::to_string(fresh.size()) +
                                  " states of modules " + std::to_string(first) + " + " +
                                  std::to_string(second) + " would pass the bound of " +
                                  std::to_string(bound) + " merged states (" +
                                  std::to_string(total_marks_) + " marked already)");
    }
    if (fresh.empty()) {
      return;
    }
    if (j == merged_.size()) {
      merged_.push_back(
          {first, second, steps_, MergeTrigger::residual, discrepancy, 0, 0, 0, 0, 0});
      merged_scales_.push_back(merged_scale(merged_.back()));
      grow_merge_scratch();
    }
    // In the order given (first occurrences), so that the rows' order is the caller's.
    std::vector<char> done(fresh.size(), 0);
    for (const MergedPairState& s : states) {
      const auto at = std::size_t(std::lower_bound(fresh.begin(), fresh.end(), s) - fresh.begin());
      if (at < fresh.size() && fresh[at] == s && !done[at]) {
        done[at] = 1;
        store_mark(j, {std::uint32_t(j), s.first, s.second}, MergeTrigger::residual);
      }
    }
  }

 private:
  // Module k's episode state. bool, not std::uint8_t: a store through an unsigned char may
  // alias anything and would make the compiler reload the tables' pointers after it.
  struct ModuleState {
    std::uint64_t state = 0;       // its state now
    std::uint64_t next_state = 0;  // s', between the two passes of Sarsa and global greedy
    std::int32_t achievement_slot = -1;
    bool done = false;         // achieved in this episode: neither learns nor votes
    bool active = false;       // votes and learns in the current state
    bool next_active = false;  // the same in s', between the two passes
  };

  // One group's table for one step: the rows of member i are contiguous from i * states, as
  // QTable lays them out (QTable::row), with the sizes constants when the shape is fixed.
  template <class States, class Actions>
  struct GroupTable {
    float* q;
    std::uint32_t* visits;
    States states;
    Actions actions;

    std::size_t offset(std::int64_t i, std::uint64_t s) const {
      return std::size_t((std::uint64_t(i) * std::uint64_t(states) + s) * std::uint64_t(actions));
    }
    float* row(std::int64_t i, std::uint64_t s) const { return q + offset(i, s); }
    std::uint32_t* visit_row(std::int64_t i, std::uint64_t s) const {
      return visits + offset(i, s);
    }
  };
  using Table = GroupTable<std::uint64_t, std::int32_t>;

  // f(g, first) for each group g, first its first module's k. With a fixed shape g is a
  // std::integral_constant, so everything the module set says about g is a constant.
  template <class F>
  void for_each_group(F&& f) {
    if constexpr (kFixedShape) {
      [&]<std::size_t... G>(std::index_sequence<G...>) {
        std::size_t first = 0;
        ((f(std::integral_constant<std::int32_t, std::int32_t(G)>{}, first),
          first += std::size_t(Modules::family_size(std::int32_t(G)))),
         ...);
      }
      (std::make_index_sequence<std::size_t(Modules::group_count())>{});
    } else {
      std::size_t first = 0;
      for (std::size_t g = 0; g < group_members_.size(); ++g) {
        f(std::int32_t(g), first);
        first += std::size_t(group_members_[g]);
      }
    }
  }

  template <class F>
  std::int32_t with_arbiter(F&& f) {
    switch (config_.arbiter) {
      case ArbiterKind::nearest_neighbor:
        return f.template operator()<ArbiterKind::nearest_neighbor>();
      case ArbiterKind::greatest_mass:
        return f.template operator()<ArbiterKind::greatest_mass>();
      default:
        return f.template operator()<ArbiterKind::min_worst_loss>();
    }
  }

  auto actions() const {
    if constexpr (kFixedActions > 0) {
      return std::integral_constant<std::int32_t, kFixedActions>{};
    } else {
      return actions_;
    }
  }
  std::int64_t members_of(auto g) const {
    if constexpr (kFixedShape) {
      return std::integral_constant<std::int64_t, Modules::family_size(decltype(g)::value)>{};
    } else {
      return group_members_[std::size_t(g)];
    }
  }
  auto table_of(auto g) {
    QTable& t = tables_[std::size_t(g)];
    if constexpr (kFixedShape) {
      using States = std::integral_constant<std::uint64_t, Modules::states(decltype(g)::value)>;
      return GroupTable<States, decltype(actions())>{t.values().data(), t.visit_counts().data(),
                                                     States{}, actions()};
    } else {
      return Table{t.values().data(), t.visit_counts().data(), t.states(), actions_};
    }
  }

  std::uint64_t index_of(auto g, std::int64_t i, Observation obs) {
    const auto s = std::uint64_t(modules_.index(g, i, obs));
    if constexpr (kFixedShape) {
      assert(s < Modules::states(g) && "a module's index is below its states");
    } else {
      assert(s < tables_[std::size_t(g)].states() && "a module's index is below its states");
    }
    return s;
  }
  static bool achieved([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                       const ModuleState& m, Observation obs) {
    std::int32_t slot = m.achievement_slot;
    if constexpr (kFixedShape) {
      slot = Modules::achievement_slot(decltype(g)::value, i);
    }
    return slot >= 0 && obs[std::size_t(slot)] != 0;
  }
  bool is_active([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                 [[maybe_unused]] Observation obs) {
    if constexpr (HasActiveModules<Modules>) {
      return bool(modules_.active(g, i, obs));
    } else {
      return true;
    }
  }

  Scores fresh_scores() {
    if constexpr (kFixedActions > 0) {
      return Scores{};
    } else {
      return Scores(scores_);
    }
  }
  static auto span(Scores& scores) {
    if constexpr (kFixedActions > 0) {
      return std::span<double, std::size_t(kFixedActions)>(scores);
    } else {
      return scores;
    }
  }
  static auto const_span(Scores& scores) {
    if constexpr (kFixedActions > 0) {
      return std::span<const double, std::size_t(kFixedActions)>(scores);
    } else {
      return std::span<const double>(scores);
    }
  }

  // The exploring choice among the modules voting in the current state.
  template <ArbiterKind Arbiter>
  std::int32_t choose() {
    Scores scores = fresh_scores();
    scores_begin<Arbiter>(scores);
    bool any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const ModuleState& m = modules_state_[first + std::size_t(i)];
        if (m.active) {
          any = true;
          scores_add<Arbiter>(scores, table.row(i, m.state));
        }
      }
    });
    if (!any) {
      scores_none(scores);
    }
    return explore(config_.exploration, span(scores), steps_, rng_);
  }

  // observe() once the step is counted: the learner's and the arbiter's code, with the
  // arbitration statistics' hooks compiled in only when Measured, relabelled learning only
  // when Relabel (the q and the mean learner only; validate() refuses the others).
  template <bool Measured, bool Relabel = false>
  std::int32_t observe_as(Observation next, bool terminated) {
    if constexpr (Measured) {
      note_transition(next);
    }
    if constexpr (Relabel) {
      if (config_.learner.kind == LearnerKind::mean) {
        return with_arbiter([&]<ArbiterKind Arbiter>() {
          return observe_one_pass<LearnerKind::mean, Arbiter, Measured, true>(next, terminated);
        });
      }
      return with_arbiter([&]<ArbiterKind Arbiter>() {
        return observe_one_pass<LearnerKind::q_learning, Arbiter, Measured, true>(next, terminated);
      });
    } else {
      switch (config_.learner.kind) {
        case LearnerKind::sarsa:
          return with_arbiter([&]<ArbiterKind Arbiter>() {
            return observe_two_pass<LearnerKind::sarsa, Arbiter, Measured>(next, terminated);
          });
        case LearnerKind::global_greedy:
          return with_arbiter([&]<ArbiterKind Arbiter>() {
            return observe_two_pass<LearnerKind::global_greedy, Arbiter, Measured>(next,
                                                                                   terminated);
          });
        case LearnerKind::mean:
          return with_arbiter([&]<ArbiterKind Arbiter>() {
            return observe_one_pass<LearnerKind::mean, Arbiter, Measured>(next, terminated);
          });
        default:
          return with_arbiter([&]<ArbiterKind Arbiter>() {
            return observe_one_pass<LearnerKind::q_learning, Arbiter, Measured>(next, terminated);
          });
      }
    }
  }
  // Out of line, so that the unmeasured steps' code stays as compact as without statistics.
  [[gnu::noinline]] std::int32_t observe_measured(Observation next, bool terminated) {
    return observe_as<true>(next, terminated);
  }
  // Relabelled learning's step, out of line like the measured one: the promise checked before
  // anything learns, the step counted, then the one-pass code with relabelling compiled in.
  [[gnu::noinline]] std::int32_t observe_relabelled(Observation next, bool terminated) {
    for (const RelabelSlot& r : relabels_) {
      const auto p = std::size_t(r.slot);
      if (r.slot >= 0 && relabel_start_[p] != next[p]) [[unlikely]] {
        static_changed(p, next[p]);
      }
    }
    ++steps_;
    std::copy(next.begin(), next.end(), relabel_next_.begin());
    return config_.arbitration.enabled ? observe_as<true, true>(next, terminated)
                                       : observe_as<false, true>(next, terminated);
  }

  // The learners whose bootstrap does not depend on the next action (Q-learning, the mean):
  // one pass updates every module and sums the votes in s' from the rows as they are read.
  template <LearnerKind Kind, ArbiterKind Arbiter, bool Measured, bool Relabel = false>
  std::int32_t observe_one_pass(Observation next, bool terminated) {
    // Copies, so that the compiler keeps them in registers across the table stores.
    const LearnerConfig learner = config_.learner;
    const std::int32_t taken = action_;
    const double constant = constant_share<Arbiter>(terminated);
    Scores scores = fresh_scores();
    scores_begin<Arbiter>(scores);
    bool any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      ModuleState* state = modules_state_.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        const std::uint64_t next_state = index_of(g, i, next);
        const bool ends = achieved(g, i, m, next);
        const bool next_active = !m.done && !ends && is_active(g, i, next);
        const float* next_row = table.row(i, next_state);
        if (m.active) {
          const double reward =
              spec_reward(learner, double(modules_.reward(g, i, next, taken)), ends) + constant;
          const double target =
              td_target<Kind>(learner, reward, terminated || ends, next_row, table.actions, 0);
          const std::size_t at = table.offset(i, m.state) + std::size_t(taken);
          td_update(learner, table.q[at], table.visits[at], target);
          if constexpr (Relabel) {
            learn_relabelled<Kind>(g, i, first + std::size_t(i), table, m.state, next_state, taken,
                                   terminated || ends, ends, constant);
          }
          m.done = m.done || ends;
        }
        m.state = next_state;
        m.active = next_active;
        if (next_active) {
          any = true;
          scores_add<Arbiter>(scores, next_row);
        }
      }
    });
    if (terminated) {
      return end_episode();
    }
    if (!any) {
      scores_none(scores);
    }
    action_ = explore(config_.exploration, span(scores), steps_, rng_);
    if constexpr (Measured) {
      note_decision(action_, false);
    }
    return action_;
  }

  template <LearnerKind Kind, ArbiterKind Arbiter, bool Measured>
  std::int32_t observe_two_pass(Observation next, bool terminated) {
    const LearnerConfig learner = config_.learner;
    const std::int32_t taken = action_;
    // s', who votes there, and the arbiter's scores in s' before any update.
    Scores scores = fresh_scores();
    scores_begin<Arbiter>(scores);
    bool any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      ModuleState* state = modules_state_.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        m.next_state = index_of(g, i, next);
        m.next_active = !m.done && !achieved(g, i, m, next) && is_active(g, i, next);
        if (m.next_active) {
          any = true;
          scores_add<Arbiter>(scores, table.row(i, m.next_state));
        }
      }
    });
    std::int32_t bootstrap_action = 0;
    std::int32_t next_action = -1;
    if (!terminated) {
      if (!any) {
        scores_none(scores);
      }
      if constexpr (Kind == LearnerKind::sarsa) {
        next_action = explore(config_.exploration, span(scores), steps_, rng_);
        bootstrap_action = next_action;
        // Judged on the rows it was chosen from, before the updates change any of them.
        if constexpr (Measured) {
          note_decision(next_action, true);
        }
      } else {
        bootstrap_action = argmax_random_tie(const_span(scores), rng_);
      }
    }
    // The updates; global greedy then scores the new state for its exploring choice.
    const double constant = constant_share<Arbiter>(terminated);
    scores_begin<Arbiter>(scores);
    any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      ModuleState* state = modules_state_.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        if (m.active) {
          const bool ends = achieved(g, i, m, next);
          const double reward =
              spec_reward(learner, double(modules_.reward(g, i, next, taken)), ends) + constant;
          const double target =
              td_target<Kind>(learner, reward, terminated || ends, table.row(i, m.next_state),
                              table.actions, bootstrap_action);
          const std::size_t at = table.offset(i, m.state) + std::size_t(taken);
          td_update(learner, table.q[at], table.visits[at], target);
          m.done = m.done || ends;
        }
        m.state = m.next_state;
        m.active = m.next_active;
        if constexpr (Kind == LearnerKind::global_greedy) {
          if (m.active) {
            any = true;
            scores_add<Arbiter>(scores, table.row(i, m.state));
          }
        }
      }
    });
    if (terminated) {
      return end_episode();
    }
    if constexpr (Kind == LearnerKind::global_greedy) {
      if (!any) {
        scores_none(scores);
      }
      next_action = explore(config_.exploration, span(scores), steps_, rng_);
      if constexpr (Measured) {
        note_decision(next_action, false);
      }
    }
    action_ = next_action;
    return action_;
  }

  // Member i's updates from the transition relabelled, after its real one (the class
  // comment): for each value v of its relabel slot p but the one observed, in increasing order,
  // the transition from its state with v at p, by the action taken, to its next state with v
  // at p. Those rows differ from the real ones in p's digit, so the real next row the arbiter
  // sums for the next choice is not among those updated here. The states are the observed
  // ones moved by p's digit weight (prepare_relabelling); the reward is read on relabel_next_,
  // the next observation with v at p, restored to what was observed after each module.
  template <LearnerKind Kind>
  [[gnu::always_inline]] inline void learn_relabelled(auto g, std::int64_t i, std::size_t k,
                                                      const auto& table, std::uint64_t state,
                                                      std::uint64_t next_state, std::int32_t taken,
                                                      bool terminal, bool ends, double constant) {
    const std::int32_t slot = relabel_slot_of(g, i, k);
    if (slot < 0) {
      return;
    }
    const LearnerConfig& learner = config_.learner;
    const RelabelSlot& r = relabels_[k];
    const auto p = std::size_t(slot);
    const std::int32_t observed = relabel_next_[p];
    const Observation next(relabel_next_);
    for (std::int32_t v = r.lowest; v < r.lowest + r.values; ++v) {
      if (v == observed) {
        continue;
      }
      relabel_next_[p] = v;
      // Unsigned arithmetic wraps, so a lower v moves the states down as it should.
      const std::uint64_t shift = std::uint64_t(std::int64_t(v) - observed) * r.stride;
      const std::uint64_t s = state + shift;
      const std::uint64_t s_next = next_state + shift;
      const double reward =
          spec_reward(learner, double(modules_.reward(g, i, next, taken)), ends) + constant;
      const double target =
          td_target<Kind>(learner, reward, terminal, table.row(i, s_next), table.actions, 0);
      const std::size_t at = table.offset(i, s) + std::size_t(taken);
      td_update(learner, table.q[at], table.visits[at], target);
    }
    relabel_next_[p] = observed;
  }
  std::int32_t relabel_slot_of([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                               std::size_t k) const {
    if constexpr (FixedRelabelSlots<Modules>) {
      return std::int32_t(Modules::relabel_slot(decltype(g)::value, i));
    } else {
      return relabels_[k].slot;
    }
  }

  // Each module's relabel slot, checked against the layout, and the scratch observations, so
  // that a relabelled step allocates nothing.
  void prepare_relabelling() {
    relabels_.assign(refs_.size(), RelabelSlot{});
    bool any = false;
    if constexpr (HasRelabelSlots<Modules>) {
      for (std::size_t k = 0; k < refs_.size(); ++k) {
        const ModuleRef& ref = refs_[k];
        const std::int32_t slot = std::int32_t(modules_.relabel_slot(ref.group, ref.member));
        if (slot < 0) {
          continue;
        }
        const std::string module =
            "module " + std::to_string(k) + ": relabel slot " + std::to_string(slot);
        if (std::size_t(slot) >= layout_.size()) {
          throw std::invalid_argument(module + " is not a slot of the layout, which has " +
                                      std::to_string(layout_.size()));
        }
        const SensorLayout& sensor = layout_[std::size_t(slot)];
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
        std::vector<std::int32_t> probe(slot_count_);
        for (std::size_t s = 0; s < slot_count_; ++s) {
          probe[s] = layout_[s].lowest;
        }
        const std::uint64_t base = std::uint64_t(modules_.index(ref.group, ref.member, probe));
        std::uint64_t stride = 0;
        for (std::int32_t v = 1; v < std::int32_t(sensor.values); ++v) {
          probe[std::size_t(slot)] = sensor.lowest + v;
          const std::uint64_t at = std::uint64_t(modules_.index(ref.group, ref.member, probe));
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
    }
    if (!any) {
      throw std::invalid_argument(
          "relabelling is on, and no module has a static sensor it can relabel");
    }
    relabel_start_.assign(slot_count_, 0);
    relabel_next_.assign(slot_count_, 0);
  }
  // Cold: the environment broke the promise relabelling learns by.
  [[noreturn, gnu::noinline, gnu::cold]] void static_changed(std::size_t p,
                                                             std::int32_t now) const {
    throw std::logic_error("relabelling: the static sensor '" + layout_[p].name + "' (slot " +
                           std::to_string(p) + ") changed within an episode, from " +
                           std::to_string(relabel_start_[p]) + " to " + std::to_string(now) +
                           "; a relabel slot must be constant within an episode");
  }

  // What a module's update is paid for reward r on this transition (see the class comment):
  // r / (1 - gamma) on the transition that achieves it, r on the others.
  static double spec_reward(const LearnerConfig& learner, double r, bool achieves) {
    if (achieves) [[unlikely]] {
      return r / (1.0 - learner.gamma);
    }
    return r;
  }

  // Each learning module's part of the constant terms on this transition: their value at the
  // end of an episode (or, at gamma 1, k on every step), shared as the arbiter combines them.
  template <ArbiterKind Arbiter>
  double constant_share(bool terminated) const {
    const double whole = (terminated ? constant_at_end_ : 0.0) + constant_each_step_;
    if (whole == 0.0) [[likely]] {
      return 0.0;
    }
    if constexpr (Arbiter == ArbiterKind::greatest_mass) {
      std::size_t learning = 0;
      for (const ModuleState& m : modules_state_) {
        learning += m.active ? 1 : 0;
      }
      return learning == 0 ? 0.0 : whole / double(learning);
    } else {
      return whole;
    }
  }

  std::int32_t end_episode() {
    in_episode_ = false;
    action_ = -1;
    return -1;
  }

  // The arbitration statistics: the scales from the module set's reward ranges, and scratch
  // for a state's voting rows, allocated here so that a step allocates nothing.
  void prepare_arbitration_stats(double constant_offset) {
    if constexpr (HasRewardRanges<Modules>) {
      const double gamma = config_.learner.gamma;
      RewardRange total{constant_offset, constant_offset};
      for (const ModuleRef& ref : refs_) {
        const RewardRange r = modules_.reward_range(ref.group, ref.member);
        const double bound = std::max(std::fabs(r.low), std::fabs(r.high));
        scales_.push_back({bound, bound / (1.0 - gamma)});
        total.low += r.low;
        total.high += r.high;
      }
      constant_offset_ = constant_offset;
      reward_scale_ = std::max(std::fabs(total.low), std::fabs(total.high));
      // Where even the lowest reward the ranges allow is no penalty, no transition needs its
      // reward computed.
      penalty_possible_ =
          is_penalty(total.low, reward_scale_, config_.arbitration.surprise_threshold);
      stat_rows_.assign(refs_.size(), nullptr);
      stat_scales_.assign(refs_.size(), ModuleScale{});
      stat_scores_.assign(std::size_t(actions_), 0.0);
    } else {
      (void)constant_offset;
      throw std::invalid_argument(
          "the arbitration statistics need each module's reward range, and this module set "
          "gives none (reward_range(g, i), module_set.hpp)");
    }
  }

  // Judges the choice `chosen`, made from the rows of the modules voting in the current state
  // (or, between Sarsa's passes, in s'), for the transition that will take it. Not a hot
  // path: one function for every arbiter, which it reads from the configuration.
  [[gnu::noinline]] void note_decision(std::int32_t chosen, bool in_next_state) {
    decision_ = Decision{};
    if (steps_ + 1 <= config_.arbitration.warmup) {
      return;  // it chooses the action of step steps_ + 1, which the warm-up leaves out
    }
    std::size_t voting = 0;
    const bool merging = config_.merge.enabled;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        const ModuleState& m = modules_state_[k];
        if ((in_next_state ? m.next_active : m.active) &&
            !(merging && superseded(k, in_next_state))) {
          stat_rows_[voting] = table.row(i, in_next_state ? m.next_state : m.state);
          stat_scales_[voting] = scales_[k];
          if (merging) {
            stat_who_[voting] = std::uint32_t(k);
          }
          ++voting;
        }
      }
    });
    if (merging) {
      for (std::size_t j = 0; j < merged_.size(); ++j) {
        const MergedState& ms = merged_state_[j];
        if (in_next_state ? ms.next_active : ms.active) {
          stat_rows_[voting] = merged_table_.row(in_next_state ? ms.next_row : ms.row);
          stat_scales_[voting] = merged_scales_[j];
          stat_who_[voting] = std::uint32_t(refs_.size() + j);
          ++voting;
        }
      }
    }
    const std::span<const float* const> rows(stat_rows_.data(), voting);
    const std::span<const ModuleScale> scales(stat_scales_.data(), voting);
    // The arbiter's own scores, summed in its order: equal bit for bit to those it chose from.
    arbiter_scores(config_.arbiter, rows, stat_scores_);
    const double best = *std::max_element(stat_scores_.begin(), stat_scores_.end());
    decision_.counted = true;
    decision_.action = chosen;
    decision_.greedy = stat_scores_[std::size_t(chosen)] == best;
    if (!decision_.greedy) {
      return;
    }
    const ArbitrationStatsConfig& c = config_.arbitration;
    decision_.loss = arbitration_loss(rows, scales, std::size_t(actions_), chosen, c.relevance);
    decision_.foreseen =
        penalty_possible_ &&
        deciders_foresee_penalty(config_.arbiter, rows, scales, chosen, c.surprise_threshold);
    if (merging) {
      find_conflict(rows, scales, chosen);
    }
  }

  // Counts the transition that took the last action (action_, still): its choice's loss, and
  // whether its spec reward was a penalty the deciders did not foresee.
  [[gnu::noinline]] void note_transition(Observation next) {
    const Decision d = decision_;
    decision_ = Decision{};
    const ArbitrationStatsConfig& c = config_.arbitration;
    if (steps_ <= c.warmup) {
      return;
    }
    ++stats_.steps;
    // A choice the caller overrode, or that no step took, is not this transition's.
    if (!d.counted || !d.greedy || d.action != action_) {
      return;
    }
    ++stats_.greedy_steps;
    stats_.relative_loss += d.loss.relative;
    stats_.value_loss += d.loss.value;
    stats_.worst_loss += d.loss.worst;
    stats_.losses_above += d.loss.relative > c.loss_threshold ? 1 : 0;
    const bool merging = config_.merge.enabled;
    if (merging && d.loss.relative > c.loss_threshold && d.loser >= 0 && d.winner >= 0) {
      mark(std::uint32_t(d.loser), std::uint32_t(d.winner), MergeTrigger::loss, d.loss.relative);
    }
    if (!penalty_possible_) {
      return;
    }
    // The spec's reward: every module's, achieved ones included, and the constant terms.
    // Merging also notes the learning module whose reward, against its scale, is lowest.
    double reward = constant_offset_;
    std::int64_t worst = -1;
    double worst_share = 0;
    for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const double r = double(modules_.reward(g, i, next, action_));
        reward += r;
        if (merging) {
          const std::size_t k = first + std::size_t(i);
          const double share = scales_[k].reward > 0 ? r / scales_[k].reward : 0.0;
          if (modules_state_[k].active && share < worst_share) {
            worst_share = share;
            worst = std::int64_t(k);
          }
        }
      }
    });
    if (is_penalty(reward, reward_scale_, c.surprise_threshold)) {
      ++stats_.penalties;
      stats_.surprises += d.foreseen ? 0 : 1;
      // The module whose reward made the penalty takes part whatever its values: the penalty,
      // not its values, is the evidence. One already superseded here is not merged again.
      if (merging && !d.foreseen && worst >= 0 && d.winner >= 0 && worst != d.winner &&
          !superseded(std::size_t(worst), false)) {
        mark(std::uint32_t(worst), std::uint32_t(d.winner), MergeTrigger::surprise, reward);
      }
    }
  }

  // ---- Merging (AgentConfig::merge; docs/merging.md) ----------------------------------
  //
  // A merged module joins two base modules. It has a row only in the union states that
  // detection marked, and there, when both constituents learn and neither is already taken
  // by an earlier merged module, it is active: it votes instead of them and learns their
  // summed reward, while they go on learning as before (the paper's Figure 4). Elsewhere it
  // costs one lookup per step.

  // Base module k's and merged module j's per-step flags, kept apart from ModuleState so that
  // the agent without merging keeps its layout.
  struct MergeFlags {
    bool superseded = false;       // an active merged module votes for it in s
    bool next_superseded = false;  // the same in s'
  };
  struct MergedState {
    std::uint32_t row = SparseQTable::none;  // its row in s, if marked there
    std::uint32_t next_row = SparseQTable::none;
    bool active = false;  // votes and learns in s
    bool next_active = false;
  };

  void prepare_merging() {
    if (refs_.size() < 2) {
      throw std::invalid_argument("merging needs at least two modules; this agent has " +
                                  std::to_string(refs_.size()));
    }
    merge_flags_.assign(refs_.size(), MergeFlags{});
    merged_table_ = SparseQTable(actions_);
    merge_row_.assign(std::size_t(actions_), 0.0f);
    stat_who_.assign(refs_.size(), 0);
    greedy_state_.assign(refs_.size(), 0);
    greedy_learns_.assign(refs_.size(), 0);
    greedy_superseded_.assign(refs_.size(), 0);
    grow_merge_scratch();
  }
  // The per-merged-module scratch, sized to the merged modules there are.
  void grow_merge_scratch() {
    const std::size_t n = refs_.size() + merged_.size();
    stat_rows_.resize(n, nullptr);
    stat_scales_.resize(n, ModuleScale{});
    stat_who_.resize(n, 0);
    merged_state_.resize(merged_.size(), MergedState{});
    greedy_merged_row_.resize(merged_.size(), SparseQTable::none);
  }
  ModuleScale merged_scale(const MergedModule& m) const {
    if (scales_.empty()) {
      return {};
    }
    return {scales_[m.first].reward + scales_[m.second].reward,
            scales_[m.first].value + scales_[m.second].value};
  }
  std::uint64_t states_of(std::size_t k) const {
    return tables_[std::size_t(refs_[k].group)].states();
  }
  const float* base_row(std::size_t k, std::uint64_t state) const {
    return tables_[std::size_t(refs_[k].group)].row(refs_[k].member, state);
  }
  bool superseded(std::size_t k, bool in_next_state) const {
    return in_next_state ? merge_flags_[k].next_superseded : merge_flags_[k].superseded;
  }

  // Which merged modules are active in s (or s'), from the base modules' states there: in
  // creation order, each where it has a row, both constituents learn, and neither is taken.
  void resolve_merged(bool in_next_state) {
    for (MergeFlags& f : merge_flags_) {
      (in_next_state ? f.next_superseded : f.superseded) = false;
    }
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedModule& mm = merged_[j];
      const ModuleState& a = modules_state_[mm.first];
      const ModuleState& b = modules_state_[mm.second];
      const bool learn = in_next_state ? a.next_active && b.next_active : a.active && b.active;
      std::uint32_t row = SparseQTable::none;
      if (learn) {
        row = merged_table_.find({std::uint32_t(j), in_next_state ? a.next_state : a.state,
                                  in_next_state ? b.next_state : b.state});
      }
      bool& taken_a = in_next_state ? merge_flags_[mm.first].next_superseded
                                    : merge_flags_[mm.first].superseded;
      bool& taken_b = in_next_state ? merge_flags_[mm.second].next_superseded
                                    : merge_flags_[mm.second].superseded;
      const bool active = row != SparseQTable::none && !taken_a && !taken_b;
      if (active) {
        taken_a = taken_b = true;
      }
      MergedState& ms = merged_state_[j];
      (in_next_state ? ms.next_row : ms.row) = row;
      (in_next_state ? ms.next_active : ms.active) = active;
    }
  }

  // The arbiter's scores over who votes in s (or s'): the base modules no merged module took,
  // in module order, then the active merged modules, in creation order.
  template <ArbiterKind Arbiter>
  void merging_votes(Scores& scores, bool in_next_state) {
    scores_begin<Arbiter>(scores);
    bool any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        const ModuleState& m = modules_state_[k];
        if ((in_next_state ? m.next_active : m.active) && !superseded(k, in_next_state)) {
          any = true;
          scores_add<Arbiter>(scores, table.row(i, in_next_state ? m.next_state : m.state));
        }
      }
    });
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedState& ms = merged_state_[j];
      if (in_next_state ? ms.next_active : ms.active) {
        any = true;
        scores_add<Arbiter>(scores, merged_table_.row(in_next_state ? ms.next_row : ms.row));
      }
    }
    if (!any) {
      scores_none(scores);
    }
  }

  template <ArbiterKind Arbiter>
  std::int32_t choose_merging() {
    Scores scores = fresh_scores();
    merging_votes<Arbiter>(scores, false);
    count_merged_decision(false);
    return explore(config_.exploration, span(scores), steps_, rng_);
  }
  void count_merged_decision(bool in_next_state) {
    for (const MergedState& ms : merged_state_) {
      if (in_next_state ? ms.next_active : ms.active) {
        ++merge_stats_.decided_steps;
        return;
      }
    }
  }

  // greedy() with merging: the same resolution as an episode's, over obs, in scratch.
  void resolve_greedy(Observation obs) {
    for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        greedy_state_[k] = index_of(g, i, obs);
        greedy_learns_[k] = !achieved(g, i, modules_state_[k], obs) && is_active(g, i, obs);
        greedy_superseded_[k] = 0;
      }
    });
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedModule& mm = merged_[j];
      std::uint32_t row = SparseQTable::none;
      if (greedy_learns_[mm.first] && greedy_learns_[mm.second] && !greedy_superseded_[mm.first] &&
          !greedy_superseded_[mm.second]) {
        row = merged_table_.find(
            {std::uint32_t(j), greedy_state_[mm.first], greedy_state_[mm.second]});
      }
      if (row != SparseQTable::none) {
        greedy_superseded_[mm.first] = greedy_superseded_[mm.second] = 1;
      }
      greedy_merged_row_[j] = row;
    }
  }
  std::int32_t greedy_merging(Observation obs, Rng& tie_breaker) {
    resolve_greedy(obs);
    return with_arbiter([&]<ArbiterKind Arbiter>() {
      Scores scores = fresh_scores();
      scores_begin<Arbiter>(scores);
      bool any = false;
      for_each_group([&](auto g, std::size_t first) {
        const auto table = table_of(g);
        const std::int64_t members = members_of(g);
        for (std::int64_t i = 0; i < members; ++i) {
          const std::size_t k = first + std::size_t(i);
          if (greedy_learns_[k] && !greedy_superseded_[k]) {
            any = true;
            scores_add<Arbiter>(scores, table.row(i, greedy_state_[k]));
          }
        }
      });
      for (const std::uint32_t row : greedy_merged_row_) {
        if (row != SparseQTable::none) {
          any = true;
          scores_add<Arbiter>(scores, merged_table_.row(row));
        }
      }
      if (!any) {
        scores_none(scores);
      }
      return argmax_random_tie(const_span(scores), tie_breaker);
    });
  }

  // From a judged choice: the relevant base modules that lost most and least by it (the loser
  // and the winner, the pair a merge would join). The winner loses least, ties to the one
  // whose value for the choice is largest against its value scale, then the first; under
  // nearest neighbor that is the module that decided. A merged module may win or lose; then
  // nothing is merged (merges join two base modules).
  void find_conflict(std::span<const float* const> rows, std::span<const ModuleScale> scales,
                     std::int32_t chosen) {
    const auto at = std::size_t(chosen);
    const auto actions = std::size_t(actions_);
    const double relevance = config_.arbitration.relevance;
    std::int64_t loser = -1;
    std::int64_t winner = -1;
    double most = 0;
    double least = 0;
    double winner_value = 0;
    for (std::size_t v = 0; v < rows.size(); ++v) {
      const float* row = rows[v];
      if (!is_relevant(row, actions, scales[v].value, relevance)) {
        continue;
      }
      const double given_up =
          (double(*std::max_element(row, row + actions)) - double(row[at])) / scales[v].value;
      const double value = double(row[at]) / scales[v].value;
      if (loser < 0 || given_up > most) {
        loser = std::int64_t(v);
        most = given_up;
      }
      if (winner < 0 || given_up < least || (given_up == least && value > winner_value)) {
        winner = std::int64_t(v);
        least = given_up;
        winner_value = value;
      }
    }
    auto base = [&](std::int64_t v) {
      return v >= 0 && stat_who_[std::size_t(v)] < refs_.size()
                 ? std::int64_t(stat_who_[std::size_t(v)])
                 : std::int64_t(-1);
    };
    decision_.winner = base(winner);
    decision_.loser = loser != winner && most > 0 ? base(loser) : -1;
  }

  // Marks the state the pair's modules are in now (s, before the transition's updates) for
  // their merged module, creating it on its first mark. Its row starts as the constituents'
  // summed rows, so that taking over changes no value the arbiter sums; it is refused when
  // the bound on merged states is reached.
  void mark(std::uint32_t a, std::uint32_t b, MergeTrigger trigger, double discrepancy) {
    const std::uint32_t first = std::min(a, b);
    const std::uint32_t second = std::max(a, b);
    std::size_t j = 0;
    while (j < merged_.size() && !(merged_[j].first == first && merged_[j].second == second)) {
      ++j;
    }
    const MergedKey key{std::uint32_t(j), modules_state_[first].state,
                        modules_state_[second].state};
    if (j < merged_.size() && merged_table_.find(key) != SparseQTable::none) {
      return;
    }
    if (refused_by_bound()) {
      return;
    }
    if (j == merged_.size()) {
      merged_.push_back({first, second, steps_, trigger, discrepancy, 0, 0, 0, 0, 0});
      merged_scales_.push_back(merged_scale(merged_.back()));
      grow_merge_scratch();
    }
    store_mark(j, key, trigger);
  }
  // Whether the bound on merged states refuses one more mark; a refusal is counted, with the
  // step of the first.
  bool refused_by_bound() {
    if (total_marks_ < config_.merge.max_merged_states) {
      return false;
    }
    if (merge_stats_.refused_marks++ == 0) {
      merge_stats_.first_refused_step = steps_;
    }
    return true;
  }
  // A new row for merged module j at key: the constituents' summed rows there.
  void store_mark(std::size_t j, const MergedKey& key, MergeTrigger trigger) {
    MergedModule& m = merged_[j];
    const float* row_a = base_row(m.first, key.first);
    const float* row_b = base_row(m.second, key.second);
    for (std::size_t c = 0; c < merge_row_.size(); ++c) {
      merge_row_[c] = row_a[c] + row_b[c];
    }
    merged_table_.insert(key, merge_row_);
    ++m.marks;
    ++(trigger == MergeTrigger::loss       ? m.loss_marks
       : trigger == MergeTrigger::surprise ? m.surprise_marks
       : trigger == MergeTrigger::residual ? m.residual_marks
                                           : m.growth_marks);
    ++total_marks_;
  }
  // Growth: each merged module active in s marks s' where it has no row yet and both its
  // constituents still learn, so that it bootstraps on its own values along the way it leads
  // rather than on the constituents' sum, the arbiter's view that failed.
  void grow_merged() {
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      if (!merged_state_[j].active) {
        continue;
      }
      const MergedModule& m = merged_[j];
      const ModuleState& a = modules_state_[m.first];
      const ModuleState& b = modules_state_[m.second];
      if (!a.next_active || !b.next_active) {
        continue;
      }
      const MergedKey key{std::uint32_t(j), a.next_state, b.next_state};
      if (merged_table_.find(key) != SparseQTable::none) {
        continue;
      }
      if (refused_by_bound()) {
        continue;
      }
      store_mark(j, key, MergeTrigger::growth);
    }
  }

  [[gnu::noinline]] std::int32_t observe_merging(Observation next, bool terminated) {
    switch (config_.learner.kind) {
      case LearnerKind::sarsa:
        return with_arbiter([&]<ArbiterKind Arbiter>() {
          return observe_merging_as<LearnerKind::sarsa, Arbiter>(next, terminated);
        });
      case LearnerKind::global_greedy:
        return with_arbiter([&]<ArbiterKind Arbiter>() {
          return observe_merging_as<LearnerKind::global_greedy, Arbiter>(next, terminated);
        });
      case LearnerKind::mean:
        return with_arbiter([&]<ArbiterKind Arbiter>() {
          return observe_merging_as<LearnerKind::mean, Arbiter>(next, terminated);
        });
      default:
        return with_arbiter([&]<ArbiterKind Arbiter>() {
          return observe_merging_as<LearnerKind::q_learning, Arbiter>(next, terminated);
        });
    }
  }

  // One step with merging, for every learner: s' and who is active there first, then (Sarsa,
  // global greedy) the arbiter's choice in s' before any update, then the merged modules'
  // updates, then the base modules' (as without merging), then (Q-learning, global greedy) the
  // exploring choice from the updated rows. With no merged module this learns and chooses
  // exactly as observe_as does.
  template <LearnerKind Kind, ArbiterKind Arbiter>
  std::int32_t observe_merging_as(Observation next, bool terminated) {
    note_transition(next);  // may mark s
    const LearnerConfig learner = config_.learner;
    const std::int32_t taken = action_;
    for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = members_of(g);
      ModuleState* state = modules_state_.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        m.next_state = index_of(g, i, next);
        m.next_active = !m.done && !achieved(g, i, m, next) && is_active(g, i, next);
      }
    });
    if (config_.merge.grow && !terminated) {
      grow_merged();
    }
    resolve_merged(true);
    Scores scores = fresh_scores();
    std::int32_t bootstrap_action = 0;
    std::int32_t next_action = -1;
    if constexpr (Kind == LearnerKind::sarsa || Kind == LearnerKind::global_greedy) {
      if (!terminated) {
        merging_votes<Arbiter>(scores, true);
        if constexpr (Kind == LearnerKind::sarsa) {
          next_action = explore(config_.exploration, span(scores), steps_, rng_);
          bootstrap_action = next_action;
          count_merged_decision(true);
          note_decision(next_action, true);
        } else {
          bootstrap_action = argmax_random_tie(const_span(scores), rng_);
        }
      }
    }
    const double constant = constant_share<Arbiter>(terminated);
    // A merged module stands for two modules' shares of the constant terms.
    const double merged_constant =
        Arbiter == ArbiterKind::greatest_mass ? 2.0 * constant : constant;
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedState& ms = merged_state_[j];
      if (ms.active) {
        update_merged<Kind>(merged_[j], ms, next, taken, terminated, bootstrap_action,
                            merged_constant);
      }
    }
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      ModuleState* state = modules_state_.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        if (m.active) {
          const bool ends = achieved(g, i, m, next);
          const double reward =
              spec_reward(learner, double(modules_.reward(g, i, next, taken)), ends) + constant;
          const double target =
              td_target<Kind>(learner, reward, terminated || ends, table.row(i, m.next_state),
                              table.actions, bootstrap_action);
          const std::size_t at = table.offset(i, m.state) + std::size_t(taken);
          td_update(learner, table.q[at], table.visits[at], target);
          m.done = m.done || ends;
        }
        m.state = m.next_state;
        m.active = m.next_active;
      }
    });
    for (MergeFlags& f : merge_flags_) {
      f.superseded = f.next_superseded;
    }
    for (MergedState& ms : merged_state_) {
      ms.row = ms.next_row;
      ms.active = ms.next_active;
    }
    if (terminated) {
      return end_episode();
    }
    if constexpr (Kind != LearnerKind::sarsa) {
      merging_votes<Arbiter>(scores, false);
      next_action = explore(config_.exploration, span(scores), steps_, rng_);
      count_merged_decision(false);
      note_decision(next_action, false);
    }
    action_ = next_action;
    return action_;
  }

  // A merged module's update: the constituents' summed reward (each as its own update is
  // paid), and a bootstrap on its own row where s' is marked, on the constituents' rows at
  // the edge of its region (their summed row; the remaining one's alone where the other
  // achieves), and none where both achieve or the episode terminates.
  template <LearnerKind Kind>
  void update_merged(MergedModule& mm, const MergedState& ms, Observation next, std::int32_t taken,
                     bool terminated, std::int32_t bootstrap_action, double constant) {
    const LearnerConfig& learner = config_.learner;
    auto ends_of = [&](std::size_t k) {
      const std::int32_t slot = refs_[k].achievement_slot;
      return slot >= 0 && next[std::size_t(slot)] != 0;
    };
    auto reward_of = [&](std::size_t k, bool ends) {
      return spec_reward(
          learner, double(modules_.reward(refs_[k].group, refs_[k].member, next, taken)), ends);
    };
    const bool ends_a = ends_of(mm.first);
    const bool ends_b = ends_of(mm.second);
    const double reward = reward_of(mm.first, ends_a) + reward_of(mm.second, ends_b) + constant;
    double target = reward;
    if (!terminated && !(ends_a && ends_b)) {
      const auto actions = std::size_t(actions_);
      double bootstrap = 0;
      if (ends_a || ends_b) {
        const std::size_t k = ends_a ? mm.second : mm.first;
        bootstrap = bootstrap_value<Kind>(base_row(k, modules_state_[k].next_state), actions_,
                                          bootstrap_action);
      } else if (ms.next_row != SparseQTable::none) {
        bootstrap =
            bootstrap_value<Kind>(merged_table_.row(ms.next_row), actions_, bootstrap_action);
      } else {
        const float* qa = base_row(mm.first, modules_state_[mm.first].next_state);
        const float* qb = base_row(mm.second, modules_state_[mm.second].next_state);
        if constexpr (Kind == LearnerKind::q_learning) {
          bootstrap = double(qa[0]) + double(qb[0]);
          for (std::size_t c = 1; c < actions; ++c) {
            bootstrap = std::max(bootstrap, double(qa[c]) + double(qb[c]));
          }
        } else if constexpr (Kind == LearnerKind::mean) {
          bootstrap =
              bootstrap_value<Kind>(qa, actions_, 0) + bootstrap_value<Kind>(qb, actions_, 0);
        } else {
          const auto at = std::size_t(bootstrap_action);
          bootstrap = double(qa[at]) + double(qb[at]);
        }
      }
      target = reward + learner.gamma * bootstrap;
    }
    td_update(learner, merged_table_.row(ms.row)[taken], merged_table_.visit_row(ms.row)[taken],
              target);
  }

  void check_size(Observation obs) const {
    if (obs.size() != slot_count_) [[unlikely]] {
      size_mismatch(obs.size());
    }
  }
  // Out of line and cold: the message's string building stays out of the hot path.
  [[noreturn, gnu::noinline, gnu::cold]] void size_mismatch(std::size_t slots) const {
    throw std::invalid_argument("an observation of " + std::to_string(slots) +
                                " slots; the agent's layout has " + std::to_string(layout_.size()));
  }

  Modules modules_;
  AgentConfig config_;
  ObservationLayout layout_;
  std::size_t slot_count_ = 0;
  std::int32_t actions_ = 0;
  std::vector<QTable> tables_;
  std::vector<std::int64_t> group_members_;
  std::vector<ModuleRef> refs_;
  // Per module k, preallocated so that a step allocates nothing.
  std::vector<ModuleState> modules_state_;
  std::vector<double> scores_;
  Rng rng_;
  std::uint64_t steps_ = 0;
  // The constant terms' value where the episode terminates, and per step at gamma 1.
  double constant_at_end_ = 0.0;
  double constant_each_step_ = 0.0;
  std::int32_t action_ = -1;
  bool in_episode_ = false;

  // The arbitration statistics, when on: the last choice's judgement until a transition takes
  // it, per module k its scales, and scratch for the voting rows.
  struct Decision {
    bool counted = false;  // made for a step after the warm-up
    bool greedy = false;   // the best of the arbiter's scores; only then is the rest set
    bool foreseen = false;
    std::int32_t action = -1;
    ArbitrationLoss loss;
    // Merging: the base modules (k) that lost most and least by the choice, -1 if none.
    std::int64_t loser = -1;
    std::int64_t winner = -1;
  };
  Decision decision_;
  ArbitrationStats stats_;
  std::vector<ModuleScale> scales_;
  double reward_scale_ = 0.0;
  double constant_offset_ = 0.0;
  bool penalty_possible_ = false;
  std::vector<const float*> stat_rows_;
  std::vector<ModuleScale> stat_scales_;
  std::vector<double> stat_scores_;

  // Merging, when on: the merged modules, their rows, their states in the episode, and scratch.
  std::vector<MergedModule> merged_;
  std::vector<ModuleScale> merged_scales_;
  SparseQTable merged_table_;
  std::vector<MergedState> merged_state_;
  std::vector<MergeFlags> merge_flags_;
  MergeStats merge_stats_;
  std::uint64_t total_marks_ = 0;
  std::vector<float> merge_row_;
  std::vector<std::uint32_t> stat_who_;  // per voting row: base module k, or K + merged j
  std::vector<std::uint64_t> greedy_state_;
  std::vector<char> greedy_learns_;
  std::vector<char> greedy_superseded_;
  std::vector<std::uint32_t> greedy_merged_row_;

  // Relabelled learning, when on: per module k its relabel slot (slot -1: none) and that
  // slot's domain and digit weight; the episode's first observation (a static slot must keep
  // its value there), and the next observation as scratch for the relabelled rewards.
  struct RelabelSlot {
    std::int32_t slot = -1;
    std::int32_t lowest = 0;
    std::int32_t values = 0;
    std::uint64_t stride = 0;  // the state's change per unit of the slot's value
  };
  std::vector<RelabelSlot> relabels_;
  std::vector<std::int32_t> relabel_start_;
  std::vector<std::int32_t> relabel_next_;
};

}  // namespace rewardc
