// The baseline the modular agent is measured against: one Q-table over every sensor (a
// mixed-radix index over the whole observation), learning from the environment's reward.
#pragma once

#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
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

inline constexpr std::uint64_t default_table_byte_limit = std::uint64_t{4} << 30;  // 4 GiB

// Memory per table entry: a float32 Q-value and a uint32 visit count.
inline constexpr std::uint64_t table_bytes_per_entry = sizeof(float) + sizeof(std::uint32_t);

// Same protocol as ModularAgent, except that observe() takes the environment's reward. With
// one table every arbiter picks the argmax, and global greedy is Q-learning.
class MonolithicAgent {
 public:
  MonolithicAgent(const ObservationLayout& layout, std::int32_t actions, AgentConfig config,
                  std::uint64_t byte_limit = default_table_byte_limit)
      : layout_(layout), config_(config), actions_(actions), rng_(config.seed, config.stream) {
    config_.validate();
    if (actions <= 0) {
      throw std::invalid_argument("a monolithic agent needs at least one action");
    }
    if (config_.arbitration.enabled) {
      throw std::invalid_argument(
          "a monolithic agent has no arbiter: its arbitration statistics would measure nothing");
    }
    if (config_.relabel) {
      throw std::invalid_argument(
          "a monolithic agent has no modules, so no module's static sensor to relabel: "
          "relabelling is the modular agent's");
    }
    // Slot 0 is the most significant digit, as in a row-major array over the slots.
    strides_.assign(layout_.size(), 0);
    std::uint64_t states = 1;
    bool overflow = false;
    for (std::size_t i = layout_.size(); i-- > 0;) {
      const std::int64_t values = layout_[i].values;
      if (values <= 0) {
        throw std::invalid_argument("sensor '" + layout_[i].name + "' has an empty domain");
      }
      strides_[i] = states;
      overflow = overflow || __builtin_mul_overflow(states, std::uint64_t(values), &states);
    }
    const std::string what = "a monolithic Q-table over " + std::to_string(layout_.size()) +
                             " observation slots and " + std::to_string(actions) + " actions";
    std::uint64_t bytes = 0;
    if (overflow) {
      throw std::length_error(what +
                              " would need more than 2^64 states (the product of the "
                              "sensors' domain sizes overflows 64 bits); the limit is " +
                              std::to_string(byte_limit) + " bytes");
    }
    if (__builtin_mul_overflow(states, std::uint64_t(actions) * table_bytes_per_entry, &bytes)) {
      throw std::length_error(what + " would have " + std::to_string(states) +
                              " states and more than 2^64 bytes, over the limit of " +
                              std::to_string(byte_limit) + " bytes");
    }
    if (bytes > byte_limit) {
      throw std::length_error(what + " would have " + std::to_string(states) + " states and " +
                              std::to_string(bytes) + " bytes (" +
                              std::to_string(table_bytes_per_entry) +
                              " per entry: Q-value and visit count), over the limit of " +
                              std::to_string(byte_limit) + " bytes");
    }
    tables_.emplace_back(1, states, actions_, config_.initial_q);
    scores_.assign(std::size_t(actions_), 0.0);
  }

  std::uint64_t states() const { return tables_[0].states(); }

  std::uint64_t index(Observation obs) const {
    check_size(obs);
    std::uint64_t s = 0;
    for (std::size_t i = 0; i < strides_.size(); ++i) {
      s += std::uint64_t(std::int64_t(obs[i]) - layout_[i].lowest) * strides_[i];
    }
    return s;
  }

  std::int32_t begin_episode(Observation obs) {
    state_ = index(obs);
    in_episode_ = true;
    action_ = choose(state_);
    return action_;
  }

  std::int32_t act() const { return action_; }
  bool in_episode() const { return in_episode_; }
  void override_action(std::int32_t action) {
    if (action < 0 || action >= actions_) {
      throw std::out_of_range("action " + std::to_string(action) + " is not in 0 .. " +
                              std::to_string(actions_ - 1));
    }
    action_ = action;
  }

  std::int32_t observe(Observation next, double reward, bool terminated) {
    if (!in_episode_) {
      throw std::logic_error("observe() outside an episode: call begin_episode() first");
    }
    const std::uint64_t next_state = index(next);
    ++steps_;
    QTable& table = tables_[0];
    std::int32_t next_action = -1;
    std::int32_t bootstrap_action = 0;
    if (!terminated) {
      if (config_.learner.kind == LearnerKind::sarsa) {
        next_action = choose(next_state);
        bootstrap_action = next_action;
      } else if (config_.learner.kind == LearnerKind::global_greedy) {
        bootstrap_action = arbitrate(config_.arbiter, rows(next_state), scores_, rng_);
      }
    }
    const double target = td_target(config_.learner, reward, terminated, table.row(0, next_state),
                                    actions_, bootstrap_action);
    td_update(config_.learner, table.row(0, state_)[action_], table.visit_row(0, state_)[action_],
              target);
    state_ = next_state;
    if (terminated) {
      in_episode_ = false;
      action_ = -1;
      return -1;
    }
    if (config_.learner.kind != LearnerKind::sarsa) {
      next_action = choose(state_);
    }
    action_ = next_action;
    return action_;
  }

  std::int32_t greedy(Observation obs) { return greedy(obs, rng_); }
  std::int32_t greedy(Observation obs, Rng& tie_breaker) {
    return arbitrate(config_.arbiter, rows(index(obs)), scores_, tie_breaker);
  }

  std::int32_t action_count() const { return actions_; }
  const AgentConfig& config() const { return config_; }
  const ObservationLayout& layout() const { return layout_; }
  std::vector<QTable>& tables() { return tables_; }
  const std::vector<QTable>& tables() const { return tables_; }
  Rng& rng() { return rng_; }
  const Rng& rng() const { return rng_; }
  std::uint64_t steps() const { return steps_; }
  void set_steps(std::uint64_t steps) { steps_ = steps; }

 private:
  std::span<const float* const> rows(std::uint64_t state) {
    row_ = tables_[0].row(0, state);
    return {&row_, 1};
  }
  std::int32_t choose(std::uint64_t state) {
    arbiter_scores(config_.arbiter, rows(state), scores_);
    return explore(config_.exploration, scores_, steps_, rng_);
  }
  void check_size(Observation obs) const {
    if (obs.size() != layout_.size()) {
      throw std::invalid_argument("an observation of " + std::to_string(obs.size()) +
                                  " slots; the agent's layout has " +
                                  std::to_string(layout_.size()));
    }
  }

  ObservationLayout layout_;
  AgentConfig config_;
  std::int32_t actions_ = 0;
  std::vector<std::uint64_t> strides_;
  std::vector<QTable> tables_;  // one; a vector so that checkpoints treat both agents alike
  std::vector<double> scores_;
  const float* row_ = nullptr;
  Rng rng_;
  std::uint64_t steps_ = 0;
  std::uint64_t state_ = 0;
  std::int32_t action_ = -1;
  bool in_episode_ = false;
};

}  // namespace rewardc
