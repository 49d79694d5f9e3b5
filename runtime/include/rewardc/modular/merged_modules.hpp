// Merged modules (AgentConfig::merge; docs/merging.md): their table, the marking that creates
// and grows them, which are active where, how they learn and vote, pre-activation, and the
// fit and restoring of the merged modules a checkpoint carries.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_loss.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/sparse_q_table.hpp"

namespace rewardc::modular {

// A merged module joins two base modules. It has a row only in the union states that detection
// (the arbitration judge, arbitration.hpp) marked, and there, when both constituents learn and
// neither is already taken by an earlier merged module, it is active: it votes instead of them
// and learns their summed reward, while they go on learning as before (the paper's Figure 4).
// Elsewhere it costs one lookup per step.
//
// Interface: the voters' (core.hpp's BaseVoters, which it replaces when merging is on) for the
// step; resolve(core, false) when an episode begins; mark(...) for the judge; for the facade,
// what it holds (modules, table, stats, voting), q_values(...) for explanations, preactivate(...)
// before training, and fit_error(...) and restore(...) for checkpoints.
template <ModuleSet Modules>
class MergedModules {
 public:
  static constexpr bool kBaseOnly = false;
  static constexpr bool kMerging = true;
  using Core = modular::Core<Modules>;

  MergedModules() = default;
  explicit MergedModules(const Core& core) {
    if (!core.config.merge.enabled) {
      return;
    }
    if (core.refs.size() < 2) {
      throw std::invalid_argument("merging needs at least two modules; this agent has " +
                                  std::to_string(core.refs.size()));
    }
    flags_.assign(core.refs.size(), MergeFlags{});
    table_ = SparseQTable(core.action_count);
    row_.assign(std::size_t(core.action_count), 0.0f);
    greedy_state_.assign(core.refs.size(), 0);
    greedy_learns_.assign(core.refs.size(), 0);
    greedy_superseded_.assign(core.refs.size(), 0);
    grow_scratch();
  }

  // The merged modules in creation order, their rows, and what the bound on merged states
  // refused. Checkpoints carry the first two.
  std::span<const MergedModule> modules() const { return merged_; }
  const SparseQTable& table() const { return table_; }
  const MergeStats& stats() const { return stats_; }
  // Whether merged module j votes in the current state of the episode.
  bool voting(std::size_t j) const { return state_.at(j).active; }
  // Merged module j's Q-row in obs, or null where it has no row or would not vote.
  const float* q_values(Core& core, std::size_t j, Observation obs) {
    if (j >= merged_.size()) {
      throw std::out_of_range("no merged module " + std::to_string(j));
    }
    resolve_greedy(core, obs);
    return greedy_row_[j] == SparseQTable::none ? nullptr : table_.row(greedy_row_[j]);
  }

  // ---- The voters' interface (core.hpp, BaseVoters) ---------------------------------

  // Each voter's row in obs, resolved as an episode's would be, in scratch.
  template <class F>
  void for_each_greedy_voter(Core& core, Observation obs, F&& f) {
    resolve_greedy(core, obs);
    core.for_each_group([&](auto g, std::size_t first) {
      const auto t = core.table_of(g);
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        if (greedy_learns_[k] && !greedy_superseded_[k]) {
          f(t.row(i, greedy_state_[k]), std::uint32_t(k));
        }
      }
    });
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      if (greedy_row_[j] != SparseQTable::none) {
        f(table_.row(greedy_row_[j]), std::uint32_t(core.refs.size() + j));
      }
    }
  }
  // Each voter's row in s (or s'), with its number: base module k, or K + merged module j.
  // The base modules no merged module took vote in module order, then the active merged
  // modules in creation order.
  template <class F>
  void for_each_voter(Core& core, bool in_next_state, F&& f) const {
    core.for_each_group([&](auto g, std::size_t first) {
      const auto t = core.table_of(g);
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        const ModuleState& m = core.states[k];
        if ((in_next_state ? m.next_active : m.active) && !superseded(k, in_next_state)) {
          f(t.row(i, in_next_state ? m.next_state : m.state), std::uint32_t(k));
        }
      }
    });
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedState& ms = state_[j];
      if (in_next_state ? ms.next_active : ms.active) {
        f(table_.row(in_next_state ? ms.next_row : ms.row), std::uint32_t(core.refs.size() + j));
      }
    }
  }
  std::size_t voter_bound(const Core& core) const { return core.refs.size() + merged_.size(); }
  // A voter's scales: a merged module's are its constituents' summed.
  template <class Scales>
  ModuleScale scale(const Scales& base, std::uint32_t who) const {
    if (who < base.size()) {
      return base[who];
    }
    const MergedModule& m = merged_[who - base.size()];
    return {base[m.first].reward + base[m.second].reward,
            base[m.first].value + base[m.second].value};
  }
  bool superseded(std::size_t k, bool in_next_state) const {
    return in_next_state ? flags_[k].next_superseded : flags_[k].superseded;
  }

  // Once s' is known: growth, then who is active there.
  void look_ahead(Core& core, bool terminated) {
    if (core.config.merge.grow && !terminated) {
      grow_merged(core);
    }
    resolve(core, true);
  }
  // The active merged modules' updates, before the base modules' (whose rows at s' they may
  // bootstrap on). A merged module stands for two modules' shares of the constant terms.
  template <LearnerKind Kind, ArbiterKind Arbiter, class Payments>
  void learn(Core& core, const Payments& payments, Observation next, std::int32_t taken,
             bool terminated, std::int32_t bootstrap_action) {
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedState& ms = state_[j];
      if (ms.active) {
        update<Kind, Arbiter>(core, payments, merged_[j], ms, next, taken, terminated,
                              bootstrap_action);
      }
    }
  }
  // s' becomes s.
  void advance() {
    for (MergeFlags& f : flags_) {
      f.superseded = f.next_superseded;
    }
    for (MergedState& ms : state_) {
      ms.row = ms.next_row;
      ms.active = ms.next_active;
    }
  }
  // A choice was made in s (or s'): counted when a merged module voted in it.
  void decided(bool in_next_state) {
    for (const MergedState& ms : state_) {
      if (in_next_state ? ms.next_active : ms.active) {
        ++stats_.decided_steps;
        return;
      }
    }
  }

  // Which merged modules are active in s (or s'), from the base modules' states there: in
  // creation order, each where it has a row, both constituents learn, and neither is taken.
  void resolve(const Core& core, bool in_next_state) {
    for (MergeFlags& f : flags_) {
      (in_next_state ? f.next_superseded : f.superseded) = false;
    }
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedModule& mm = merged_[j];
      const ModuleState& a = core.states[mm.first];
      const ModuleState& b = core.states[mm.second];
      const bool learn = in_next_state ? a.next_active && b.next_active : a.active && b.active;
      std::uint32_t row = SparseQTable::none;
      if (learn) {
        row = table_.find({std::uint32_t(j), in_next_state ? a.next_state : a.state,
                           in_next_state ? b.next_state : b.state});
      }
      bool& taken_a =
          in_next_state ? flags_[mm.first].next_superseded : flags_[mm.first].superseded;
      bool& taken_b =
          in_next_state ? flags_[mm.second].next_superseded : flags_[mm.second].superseded;
      const bool active = row != SparseQTable::none && !taken_a && !taken_b;
      if (active) {
        taken_a = taken_b = true;
      }
      MergedState& ms = state_[j];
      (in_next_state ? ms.next_row : ms.row) = row;
      (in_next_state ? ms.next_active : ms.active) = active;
    }
  }

  // Marks the state the pair's modules are in now (s, before the transition's updates) for
  // their merged module, creating it on its first mark. Its row starts as the constituents'
  // summed rows, so that taking over changes no value the arbiter sums; it is refused when
  // the bound on merged states is reached.
  void mark(const Core& core, std::uint32_t a, std::uint32_t b, MergeTrigger trigger,
            double discrepancy) {
    const std::uint32_t first = std::min(a, b);
    const std::uint32_t second = std::max(a, b);
    const std::size_t j = find(first, second);
    const MergedKey key{std::uint32_t(j), core.states[first].state, core.states[second].state};
    if (j < merged_.size() && table_.find(key) != SparseQTable::none) {
      return;
    }
    if (refused_by_bound(core)) {
      return;
    }
    if (j == merged_.size()) {
      create({first, second, core.steps, trigger, discrepancy, 0, 0, 0, 0, 0});
    }
    store_mark(core, j, key, trigger);
  }

  // Pre-activation (docs/merging.md, "Pre-activation"; ModularAgent::preactivate): merged
  // module a + b active before training in `states`, refused whole, changing nothing, when the
  // new states would pass the bound on merged states or do not fit the constituents.
  void preactivate(const Core& core, std::uint32_t a, std::uint32_t b,
                   std::span<const MergedPairState> states, double discrepancy) {
    if (core.in_episode) {
      throw std::logic_error("merged modules are pre-activated between episodes only");
    }
    if (!core.config.merge.enabled) {
      throw std::invalid_argument("pre-activation needs merging, and this agent does not merge");
    }
    const std::uint32_t first = std::min(a, b);
    const std::uint32_t second = std::max(a, b);
    if (first == second || second >= core.refs.size()) {
      throw std::invalid_argument("pre-activating modules " + std::to_string(a) + " and " +
                                  std::to_string(b) + ": the agent has " +
                                  std::to_string(core.refs.size()) + " modules");
    }
    const std::size_t j = find(first, second);
    // Checked whole before anything changes: the states the constituents have, and how many
    // are new (a state given twice or already marked counts once, or not at all).
    std::vector<MergedPairState> fresh;
    fresh.reserve(states.size());
    for (const MergedPairState& s : states) {
      if (s.first >= core.states_of(first) || s.second >= core.states_of(second)) {
        throw std::invalid_argument(
            "pre-activating modules " + std::to_string(first) + " and " + std::to_string(second) +
            " at states (" + std::to_string(s.first) + ", " + std::to_string(s.second) +
            "), which they do not have (" + std::to_string(core.states_of(first)) + " and " +
            std::to_string(core.states_of(second)) + " states)");
      }
      if (j < merged_.size() &&
          table_.find({std::uint32_t(j), s.first, s.second}) != SparseQTable::none) {
        continue;
      }
      fresh.push_back(s);
    }
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    const std::uint64_t bound = core.config.merge.max_merged_states;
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
      create({first, second, core.steps, MergeTrigger::residual, discrepancy, 0, 0, 0, 0, 0});
    }
    // In the order given (first occurrences), so that the rows' order is the caller's.
    std::vector<char> done(fresh.size(), 0);
    for (const MergedPairState& s : states) {
      const auto at = std::size_t(std::lower_bound(fresh.begin(), fresh.end(), s) - fresh.begin());
      if (at < fresh.size() && fresh[at] == s && !done[at]) {
        done[at] = 1;
        store_mark(core, j, {std::uint32_t(j), s.first, s.second}, MergeTrigger::residual);
      }
    }
  }

  // ---- The checkpoint's section -----------------------------------------------------

  // Why merged modules and their rows (a checkpoint's) do not fit this agent, if they do
  // not: constituents that exist, rows of known merged modules, of this action count, at
  // states the constituents have, as many as each module says, within the bound.
  static std::optional<std::string> fit_error(const Core& core,
                                              const std::vector<MergedModule>& merged,
                                              const SparseQTable& table) {
    const std::size_t modules = core.refs.size();
    if (!core.config.merge.enabled && !merged.empty()) {
      return std::string(std::to_string(merged.size()) +
                         " merged modules, and this agent does not merge (merging is off)");
    }
    if (table.actions() != core.action_count && !merged.empty()) {
      return std::string("merged rows of " + std::to_string(table.actions()) +
                         " actions; the agent has " + std::to_string(core.action_count));
    }
    std::vector<std::uint64_t> marks(merged.size(), 0);
    for (std::size_t j = 0; j < merged.size(); ++j) {
      const MergedModule& m = merged[j];
      if (!(m.first < m.second && m.second < modules)) {
        return std::string("merged module " + std::to_string(j) + " joins modules " +
                           std::to_string(m.first) + " and " + std::to_string(m.second) +
                           "; the agent has " + std::to_string(modules));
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
      if (key.first >= core.states_of(m.first) || key.second >= core.states_of(m.second)) {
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
    if (total > core.config.merge.max_merged_states) {
      return std::string(std::to_string(total) + " merged states; the bound is " +
                         std::to_string(core.config.merge.max_merged_states));
    }
    return std::nullopt;
  }
  // Replaces the merged modules and their rows with ones that fit (fit_error). Only between
  // episodes.
  void restore(const Core& core, std::vector<MergedModule> merged, SparseQTable table) {
    if (core.in_episode) {
      throw std::logic_error("merged modules are restored between episodes only");
    }
    if (auto why = fit_error(core, merged, table)) {
      throw std::invalid_argument(*why);
    }
    std::uint64_t total = 0;
    for (const MergedModule& m : merged) {
      total += m.marks;
    }
    merged_ = std::move(merged);
    table_ = std::move(table);
    if (table_.keys().empty()) {
      table_ = SparseQTable(core.action_count);
    }
    total_marks_ = total;
    state_.assign(merged_.size(), MergedState{});
    grow_scratch();
  }

 private:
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

 public:
  // The merged modules' share of an episode's state (ModularAgent::EpisodeContext): who is
  // active and superseded where that episode is.
  struct Episode {
    std::vector<MergedState> state;
    std::vector<MergeFlags> flags;
  };
  Episode fresh_episode() const {
    return {std::vector<MergedState>(state_.size()), std::vector<MergeFlags>(flags_.size())};
  }
  // A merged module created while e was out starts inactive in e's episode, as it does in the
  // episode in progress when it is created (create() grows state_ with inactive entries), until
  // that episode's next step resolves it. Growing allocates, as creating the module did.
  void swap_episode(Episode& e) {
    state_.swap(e.state);
    flags_.swap(e.flags);
    state_.resize(merged_.size(), MergedState{});
  }

 private:
  // The merged module joining first and second, or merged_.size() if there is none yet.
  std::size_t find(std::uint32_t first, std::uint32_t second) const {
    std::size_t j = 0;
    while (j < merged_.size() && !(merged_[j].first == first && merged_[j].second == second)) {
      ++j;
    }
    return j;
  }
  void create(const MergedModule& m) {
    merged_.push_back(m);
    grow_scratch();
  }
  // The per-merged-module scratch, sized to the merged modules there are.
  void grow_scratch() {
    state_.resize(merged_.size(), MergedState{});
    greedy_row_.resize(merged_.size(), SparseQTable::none);
  }
  // Whether the bound on merged states refuses one more mark; a refusal is counted, with the
  // step of the first.
  bool refused_by_bound(const Core& core) {
    if (total_marks_ < core.config.merge.max_merged_states) {
      return false;
    }
    if (stats_.refused_marks++ == 0) {
      stats_.first_refused_step = core.steps;
    }
    return true;
  }
  // A new row for merged module j at key: the constituents' summed rows there.
  void store_mark(const Core& core, std::size_t j, const MergedKey& key, MergeTrigger trigger) {
    MergedModule& m = merged_[j];
    const float* row_a = core.base_row(m.first, key.first);
    const float* row_b = core.base_row(m.second, key.second);
    for (std::size_t c = 0; c < row_.size(); ++c) {
      row_[c] = row_a[c] + row_b[c];
    }
    table_.insert(key, row_);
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
  void grow_merged(const Core& core) {
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      if (!state_[j].active) {
        continue;
      }
      const MergedModule& m = merged_[j];
      const ModuleState& a = core.states[m.first];
      const ModuleState& b = core.states[m.second];
      if (!a.next_active || !b.next_active) {
        continue;
      }
      const MergedKey key{std::uint32_t(j), a.next_state, b.next_state};
      if (table_.find(key) != SparseQTable::none) {
        continue;
      }
      if (refused_by_bound(core)) {
        continue;
      }
      store_mark(core, j, key, MergeTrigger::growth);
    }
  }

  // greedy() with merging: the same resolution as an episode's, over obs, in scratch.
  void resolve_greedy(Core& core, Observation obs) {
    core.for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        greedy_state_[k] = core.index_of(g, i, obs);
        greedy_learns_[k] = !core.achieved(g, i, core.states[k], obs) && core.is_active(g, i, obs);
        greedy_superseded_[k] = 0;
      }
    });
    for (std::size_t j = 0; j < merged_.size(); ++j) {
      const MergedModule& mm = merged_[j];
      std::uint32_t row = SparseQTable::none;
      if (greedy_learns_[mm.first] && greedy_learns_[mm.second] && !greedy_superseded_[mm.first] &&
          !greedy_superseded_[mm.second]) {
        row = table_.find({std::uint32_t(j), greedy_state_[mm.first], greedy_state_[mm.second]});
      }
      if (row != SparseQTable::none) {
        greedy_superseded_[mm.first] = greedy_superseded_[mm.second] = 1;
      }
      greedy_row_[j] = row;
    }
  }

  // A merged module's update: the constituents' summed reward (each as its own update is
  // paid), and a bootstrap on its own row where s' is marked, on the constituents' rows at
  // the edge of its region (their summed row; the remaining one's alone where the other
  // achieves), and none where both achieve or the episode terminates.
  template <LearnerKind Kind, ArbiterKind Arbiter, class Payments>
  void update(Core& core, const Payments& payments, MergedModule& mm, const MergedState& ms,
              Observation next, std::int32_t taken, bool terminated,
              std::int32_t bootstrap_action) {
    const LearnerConfig& learner = core.config.learner;
    const std::int32_t actions_count = core.action_count;
    auto ends_of = [&](std::size_t k) {
      const std::int32_t slot = core.refs[k].achievement_slot;
      return slot >= 0 && next[std::size_t(slot)] != 0;
    };
    auto reward_of = [&](std::size_t k, bool ends) {
      const ModuleRef& ref = core.refs[k];
      return payments.spec_reward(learner, core.module_reward(ref.group, ref.member, next, taken),
                                  ends && !core.pays_once(ref.group));
    };
    const bool ends_a = ends_of(mm.first);
    const bool ends_b = ends_of(mm.second);
    // Under greatest mass each constituent's share, for its own end; under the others one
    // module's, for the merged module's end, where either constituent is paid it.
    const std::int32_t group_a = core.refs[mm.first].group;
    const std::int32_t group_b = core.refs[mm.second].group;
    const double constant = Arbiter == ArbiterKind::greatest_mass
                                ? payments.constant_share(group_a, terminated || ends_a) +
                                      payments.constant_share(group_b, terminated || ends_b)
                            : payments.pays_constant(group_a) || payments.pays_constant(group_b)
                                ? payments.constant_share(terminated || (ends_a && ends_b))
                                : 0.0;
    const double reward = reward_of(mm.first, ends_a) + reward_of(mm.second, ends_b) + constant;
    double target = reward;
    if (!terminated && !(ends_a && ends_b)) {
      const auto actions = std::size_t(actions_count);
      double bootstrap = 0;
      if (ends_a || ends_b) {
        const std::size_t k = ends_a ? mm.second : mm.first;
        bootstrap = bootstrap_value<Kind>(core.base_row(k, core.states[k].next_state),
                                          actions_count, bootstrap_action);
      } else if (ms.next_row != SparseQTable::none) {
        bootstrap = bootstrap_value<Kind>(table_.row(ms.next_row), actions_count, bootstrap_action);
      } else {
        const float* qa = core.base_row(mm.first, core.states[mm.first].next_state);
        const float* qb = core.base_row(mm.second, core.states[mm.second].next_state);
        if constexpr (Kind == LearnerKind::q_learning) {
          bootstrap = double(qa[0]) + double(qb[0]);
          for (std::size_t c = 1; c < actions; ++c) {
            bootstrap = std::max(bootstrap, double(qa[c]) + double(qb[c]));
          }
        } else if constexpr (Kind == LearnerKind::mean) {
          bootstrap = bootstrap_value<Kind>(qa, actions_count, 0) +
                      bootstrap_value<Kind>(qb, actions_count, 0);
        } else {
          const auto at = std::size_t(bootstrap_action);
          bootstrap = double(qa[at]) + double(qb[at]);
        }
      }
      target = reward + learner.gamma * bootstrap;
    }
    td_update(learner, table_.row(ms.row)[taken], table_.visit_row(ms.row)[taken], target);
  }

  std::vector<MergedModule> merged_;
  SparseQTable table_;
  std::vector<MergedState> state_;  // per merged module j, in the episode
  std::vector<MergeFlags> flags_;   // per base module k
  MergeStats stats_;
  std::uint64_t total_marks_ = 0;
  std::vector<float> row_;  // scratch: a new mark's row
  // greedy()'s resolution over an observation that need not be the episode's.
  std::vector<std::uint64_t> greedy_state_;
  std::vector<char> greedy_learns_;
  std::vector<char> greedy_superseded_;
  std::vector<std::uint32_t> greedy_row_;
};

// Merging compiled out (AgentFeatures::merging false): no merged modules, ever. What a
// checkpoint's merged section or a pre-activation asks of it is refused in words.
class NoMerging {
 public:
  NoMerging() = default;
  explicit NoMerging(const auto&) {}

  static std::span<const MergedModule> modules() { return {}; }
  const SparseQTable& table() const { return table_; }
  const MergeStats& stats() const { return stats_; }
  static bool voting(std::size_t j) { throw std::out_of_range(no_merged_module(j)); }
  static const float* q_values(const auto&, std::size_t j, Observation) {
    throw std::out_of_range(no_merged_module(j));
  }
  static void preactivate(const auto&, std::uint32_t, std::uint32_t,
                          std::span<const MergedPairState>, double) {
    throw std::invalid_argument(
        "pre-activation needs merging, and this agent type is compiled without it "
        "(rewardc::AgentFeatures::merging is false)");
  }
  static std::optional<std::string> fit_error(const auto&, const std::vector<MergedModule>& merged,
                                              const SparseQTable& table) {
    if (merged.empty() && table.rows() == 0) {
      return std::nullopt;
    }
    return "the checkpoint has " + std::to_string(merged.size()) +
           " merged modules, and this agent type is compiled without merging "
           "(rewardc::AgentFeatures::merging is false)";
  }
  static void restore(const auto&, std::vector<MergedModule>, SparseQTable) {}

  struct Episode {};
  static Episode fresh_episode() { return {}; }
  static void swap_episode(Episode&) noexcept {}

 private:
  static std::string no_merged_module(std::size_t j) {
    return "merged module " + std::to_string(j) + ": this agent type has none";
  }
  SparseQTable table_;
  MergeStats stats_;
};

}  // namespace rewardc::modular
