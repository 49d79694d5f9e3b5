// Tabular temporal-difference learners for one module: Q-learning (the paper's equation 1),
// local Sarsa and global-greedy bootstrapping (Russell & Zimdars 2003), Hybrid Reward
// Architecture's mean target (van Seijen et al. 2017), and their step sizes.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rewardc {

// What a module bootstraps on in the next state s':
enum class LearnerKind : std::uint8_t {
  q_learning,     // max_b Q_i(s', b): each module as if it alone chose the actions
  sarsa,          // Q_i(s', a'), a' the action the agent actually takes next
  global_greedy,  // Q_i(s', a*), a* the action the arbiter would pick greedily in s'
  mean,           // the mean over b of Q_i(s', b): the uniformly random policy's values, which
                  // a module learns whatever the agent does (HRA's tabular heads)
};

enum class StepSizeKind : std::uint8_t {
  constant,        // alpha
  inverse_visits,  // 1 / n(s, a), n counting this update: the sample mean of the targets
};

struct LearnerConfig {
  LearnerKind kind = LearnerKind::q_learning;
  double gamma = 0.9;
  StepSizeKind step_size = StepSizeKind::constant;
  double alpha = 0.1;

  void validate() const {
    if (!(gamma >= 0.0 && gamma <= 1.0)) {
      throw std::invalid_argument("the discount gamma must be in [0, 1], not " +
                                  std::to_string(gamma));
    }
    if (step_size == StepSizeKind::constant && !(alpha > 0.0 && alpha <= 1.0)) {
      throw std::invalid_argument("the step size alpha must be in (0, 1], not " +
                                  std::to_string(alpha));
    }
  }
};

// The one name table of the learners, in enum order: what the command line, Python and the
// reports call each one.
inline constexpr std::array<std::string_view, 4> learner_names = {"q", "sarsa", "global_greedy",
                                                                  "mean"};

constexpr std::string_view learner_name(LearnerKind kind) {
  return std::size_t(kind) < learner_names.size() ? learner_names[std::size_t(kind)] : "?";
}

constexpr std::optional<LearnerKind> parse_learner(std::string_view name) {
  const auto at = std::find(learner_names.begin(), learner_names.end(), name);
  if (at == learner_names.end()) {
    return std::nullopt;
  }
  return LearnerKind(at - learner_names.begin());
}

// The value a module bootstraps on in s', given its Q-row there. `next_action` is the
// agent's next action (Sarsa) or the arbiter's greedy one (global greedy); Q-learning and the
// mean ignore it. Terminal transitions never get here. `Actions` is std::int32_t, or a
// std::integral_constant when the agent knows the action count at compile time.
template <LearnerKind Kind, class Actions>
constexpr double bootstrap_value(const float* next_row, Actions actions, std::int32_t next_action) {
  if constexpr (Kind == LearnerKind::q_learning) {
    (void)next_action;
    return double(*std::max_element(next_row, next_row + std::int32_t(actions)));
  } else if constexpr (Kind == LearnerKind::mean) {
    (void)next_action;
    double total = 0;
    for (std::int32_t b = 0; b < std::int32_t(actions); ++b) {
      total += double(next_row[b]);
    }
    return total / double(std::int32_t(actions));
  } else {
    (void)actions;
    return double(next_row[next_action]);
  }
}

inline double bootstrap_value(LearnerKind kind, const float* next_row, std::int32_t actions,
                              std::int32_t next_action) {
  if (kind == LearnerKind::q_learning) {
    return bootstrap_value<LearnerKind::q_learning>(next_row, actions, next_action);
  }
  if (kind == LearnerKind::mean) {
    return bootstrap_value<LearnerKind::mean>(next_row, actions, next_action);
  }
  return bootstrap_value<LearnerKind::sarsa>(next_row, actions, next_action);
}

// One update Q(s, a) += step (target - Q(s, a)), in double and rounded once to the table's
// float; `visits` is n(s, a), counted whatever the step size so that statistics and
// checkpoints do not depend on it (saturating: a count that large no longer moves 1/n).
inline void td_update(const LearnerConfig& config, float& q, std::uint32_t& visits, double target) {
  if (visits != std::numeric_limits<std::uint32_t>::max()) {
    ++visits;
  }
  const double step =
      config.step_size == StepSizeKind::constant ? config.alpha : 1.0 / double(visits);
  const double old = double(q);
  q = float(old + step * (target - old));
}

// The target of a transition with module reward `reward`: r + gamma * bootstrap, or r alone
// when the module's episode ends with it. The template takes the kind from Kind, not from
// config.kind: agents that dispatch on the kind once per step use it.
template <LearnerKind Kind, class Actions>
constexpr double td_target(const LearnerConfig& config, double reward, bool terminal,
                           const float* next_row, Actions actions, std::int32_t next_action) {
  if (terminal) {
    return reward;
  }
  return reward + config.gamma * bootstrap_value<Kind>(next_row, actions, next_action);
}

inline double td_target(const LearnerConfig& config, double reward, bool terminal,
                        const float* next_row, std::int32_t actions, std::int32_t next_action) {
  if (terminal) {
    return reward;
  }
  return reward + config.gamma * bootstrap_value(config.kind, next_row, actions, next_action);
}

}  // namespace rewardc
