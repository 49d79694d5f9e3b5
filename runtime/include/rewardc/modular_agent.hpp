// The modular agent (Whitehead, Karlsson & Tenenberg 1993): one tabular learner per module,
// combined by an arbiter over the modules active in the current state. Generated agents and
// the dynamic agent are both this template, so they learn and decide bit for bit alike.
#pragma once

#include <cassert>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rewardc/agent_config.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/q_table.hpp"
#include "rewardc/rng.hpp"

namespace rewardc {

// Where module k (in group order, members in order) lives.
struct ModuleRef {
  std::int32_t group = 0;
  std::int64_t member = 0;
  std::int32_t achievement_slot = -1;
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
template <ModuleSet Modules>
class ModularAgent {
 public:
  ModularAgent(Modules modules, const ObservationLayout& environment_layout, AgentConfig config)
      : modules_(std::move(modules)), config_(config), rng_(config.seed, config.stream) {
    config_.validate();
    layout_ = modules_.layout();
    if (auto why = layout_mismatch(layout_, environment_layout)) {
      throw std::invalid_argument("the environment does not match the agent's spec: " + *why);
    }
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
      }
    }
    const std::size_t k = refs_.size();
    state_.assign(k, 0);
    next_state_.assign(k, 0);
    done_.assign(k, 0);
    active_.assign(k, 0);
    next_active_.assign(k, 0);
    rows_.assign(k, nullptr);
    scores_.assign(std::size_t(actions_), 0.0);
  }

  std::int32_t begin_episode(Observation obs) {
    check_size(obs);
    for (std::size_t k = 0; k < refs_.size(); ++k) {
      const ModuleRef& m = refs_[k];
      state_[k] = index_of(m, obs);
      done_[k] = achieved(m, obs);
      active_[k] = !done_[k] && is_active(m, obs);
    }
    in_episode_ = true;
    action_ = choose(state_, active_);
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
    ++steps_;
    for (std::size_t k = 0; k < refs_.size(); ++k) {
      const ModuleRef& m = refs_[k];
      next_state_[k] = index_of(m, next);
      next_active_[k] = !done_[k] && !achieved(m, next) && is_active(m, next);
    }
    const LearnerKind kind = config_.learner.kind;
    std::int32_t bootstrap_action = 0;
    std::int32_t next_action = -1;
    if (!terminated) {
      if (kind == LearnerKind::sarsa) {
        next_action = choose(next_state_, next_active_);
        bootstrap_action = next_action;
      } else if (kind == LearnerKind::global_greedy) {
        bootstrap_action =
            arbitrate(config_.arbiter, gather(next_state_, next_active_), scores_, rng_);
      }
    }
    for (std::size_t k = 0; k < refs_.size(); ++k) {
      if (!active_[k]) {
        continue;
      }
      const ModuleRef& m = refs_[k];
      QTable& table = tables_[std::size_t(m.group)];
      const bool ends = achieved(m, next);
      const double reward = double(modules_.reward(m.group, m.member, next, action_));
      const double target =
          td_target(config_.learner, reward, terminated || ends,
                    table.row(m.member, next_state_[k]), actions_, bootstrap_action);
      td_update(config_.learner, table.row(m.member, state_[k])[action_],
                table.visit_row(m.member, state_[k])[action_], target);
      if (ends) {
        done_[k] = 1;
      }
    }
    state_.swap(next_state_);
    active_.swap(next_active_);
    if (terminated) {
      in_episode_ = false;
      action_ = -1;
      return -1;
    }
    if (kind != LearnerKind::sarsa) {
      next_action = choose(state_, active_);
    }
    action_ = next_action;
    return action_;
  }

  // The arbiter's greedy choice in obs (ties at random from the agent's stream). Modules vote
  // whose achievement slot is false in obs (latched: true means achieved) and that are active.
  std::int32_t greedy(Observation obs) { return greedy(obs, rng_); }
  std::int32_t greedy(Observation obs, Rng& tie_breaker) {
    check_size(obs);
    std::size_t n = 0;
    for (const ModuleRef& m : refs_) {
      if (!achieved(m, obs) && is_active(m, obs)) {
        rows_[n++] = tables_[std::size_t(m.group)].row(m.member, index_of(m, obs));
      }
    }
    return arbitrate(config_.arbiter, std::span<const float* const>(rows_.data(), n), scores_,
                     tie_breaker);
  }

  // Explanations: module k's Q-values in obs, one per action.
  std::span<const float> module_q_values(std::size_t k, Observation obs) {
    const ModuleRef& m = refs_.at(k);
    return {tables_[std::size_t(m.group)].row(m.member, index_of(m, obs)), std::size_t(actions_)};
  }
  // Whether module k votes in the current state of the episode.
  bool module_voting(std::size_t k) const { return active_.at(k) != 0; }
  std::uint64_t module_state(std::size_t k) const { return state_.at(k); }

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

 private:
  std::uint64_t index_of(const ModuleRef& m, Observation obs) {
    const auto s = std::uint64_t(modules_.index(m.group, m.member, obs));
    assert(s < tables_[std::size_t(m.group)].states() && "a module's index is below its states");
    return s;
  }
  static bool achieved(const ModuleRef& m, Observation obs) {
    return m.achievement_slot >= 0 && obs[std::size_t(m.achievement_slot)] != 0;
  }
  bool is_active(const ModuleRef& m, Observation obs) {
    if constexpr (HasActiveModules<Modules>) {
      return bool(modules_.active(m.group, m.member, obs));
    } else {
      (void)m;
      (void)obs;
      return true;
    }
  }
  std::span<const float* const> gather(const std::vector<std::uint64_t>& states,
                                       const std::vector<std::uint8_t>& active) {
    std::size_t n = 0;
    for (std::size_t k = 0; k < refs_.size(); ++k) {
      if (active[k]) {
        const ModuleRef& m = refs_[k];
        rows_[n++] = tables_[std::size_t(m.group)].row(m.member, states[k]);
      }
    }
    return {rows_.data(), n};
  }
  std::int32_t choose(const std::vector<std::uint64_t>& states,
                      const std::vector<std::uint8_t>& active) {
    arbiter_scores(config_.arbiter, gather(states, active), scores_);
    return explore(config_.exploration, scores_, steps_, rng_);
  }
  void check_size(Observation obs) const {
    if (obs.size() != layout_.size()) {
      throw std::invalid_argument("an observation of " + std::to_string(obs.size()) +
                                  " slots; the agent's layout has " +
                                  std::to_string(layout_.size()));
    }
  }

  Modules modules_;
  AgentConfig config_;
  ObservationLayout layout_;
  std::int32_t actions_ = 0;
  std::vector<QTable> tables_;
  std::vector<ModuleRef> refs_;
  // Per module k, preallocated so that a step allocates nothing.
  std::vector<std::uint64_t> state_, next_state_;
  std::vector<std::uint8_t> done_, active_, next_active_;
  std::vector<const float*> rows_;
  std::vector<double> scores_;
  Rng rng_;
  std::uint64_t steps_ = 0;
  std::int32_t action_ = -1;
  bool in_episode_ = false;
};

}  // namespace rewardc
