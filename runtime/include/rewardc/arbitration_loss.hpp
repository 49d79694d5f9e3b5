// Where an arbiter fails (Karlsson 1994, section 6), judged from the Q-rows it combined: the
// arbitration loss of its choice in a state, and the reward surprise of a transition.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>

#include "rewardc/arbiter.hpp"

namespace rewardc {

// What a module's numbers are judged against, from the reward range the analysis reports, so
// that one threshold means the same for a spec of any scale.
struct ModuleScale {
  double reward = 0;  // max |r| over the module's reward range: the most one step pays it
  double value = 0;   // reward / (1 - gamma) (reward for an achievement paid once): the most
                      // its value can be, in either sign
};

// The paper's relevance: a module takes part in a state when some value of its row there
// reaches `relevance` times its value scale in magnitude; one whose values are all below takes
// no part (it still learns and votes; only the measures leave it out). A module with value
// scale 0 (a reward that is always 0) never takes part: it has nothing to lose.
inline bool is_relevant(const float* row, std::size_t actions, double value_scale,
                        double relevance) {
  if (!(value_scale > 0)) {
    return false;
  }
  const double floor = relevance * value_scale;
  return std::any_of(row, row + actions,
                     [floor](float q) { return std::fabs(double(q)) >= floor; });
}

// The arbitration loss of the action `chosen` in a state, over the relevant modules i:
//
//   value    = sum_i [max_b Q_i(s, b) - Q_i(s, chosen)]
//   relative = sum_i [max_b Q_i(s, b) - Q_i(s, chosen)] / V_i     (V_i: its value scale)
//   worst    = max_i [max_b Q_i(s, b) - Q_i(s, chosen)] / V_i
//
// what the modules' own best actions are worth to them against what the choice is worth to
// them. The form is the same for every arbiter, so that runs with different arbiters compare;
// what differs is which action each makes `chosen`:
// - greatest mass chooses argmax_a sum_i Q_i(s, a), so with every module relevant `value` is
//   sum_i max_b Q_i(s, b) - max_a sum_i Q_i(s, a), the least loss any action has: its
//   loss measures the conflict between the modules, not a mistake of the arbiter;
// - nearest neighbor lets the module with the largest value decide: it loses nothing, and
//   the others lose what they give up;
// - minimum worst loss chooses the action whose largest single loss (in values, not scaled)
//   is least; `worst` is that criterion in scaled terms.
// `relative` is in units of one module's whole value scale: 0.5 is half of what one module
// can ever be worth, whatever the spec's rewards are. `rows` holds one Q-row of `actions`
// floats per module voting in the state, `scales` their scales in the same order.
struct ArbitrationLoss {
  double value = 0;
  double relative = 0;
  double worst = 0;
  std::int32_t relevant = 0;  // modules that took part
};

inline ArbitrationLoss arbitration_loss(std::span<const float* const> rows,
                                        std::span<const ModuleScale> scales, std::size_t actions,
                                        std::int32_t chosen, double relevance) {
  ArbitrationLoss loss;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const float* row = rows[k];
    if (!is_relevant(row, actions, scales[k].value, relevance)) {
      continue;
    }
    const double given_up =
        double(*std::max_element(row, row + actions)) - double(row[std::size_t(chosen)]);
    const double scaled = given_up / scales[k].value;
    loss.value += given_up;
    loss.relative += scaled;
    loss.worst = std::max(loss.worst, scaled);
    ++loss.relevant;
  }
  return loss;
}

// Whether the modules that decided `chosen` foresaw a penalty for it: some deciding module's
// value for it is below -threshold times its reward scale (a module that pays nothing, scale
// 0, foresees nothing). Who decides: under nearest neighbor the module (or the tied modules)
// whose value for `chosen` is the arbiter's score, the largest; under greatest mass and
// minimum worst loss every voting module, since each one's values move the combination.
// `rows` and `scales` as for arbitration_loss; only the chosen column is read.
inline bool deciders_foresee_penalty(ArbiterKind kind, std::span<const float* const> rows,
                                     std::span<const ModuleScale> scales, std::int32_t chosen,
                                     double threshold) {
  const auto at = std::size_t(chosen);
  auto foresees = [&](std::size_t k) {
    return scales[k].reward > 0 && double(rows[k][at]) < -threshold * scales[k].reward;
  };
  if (kind == ArbiterKind::nearest_neighbor) {
    float score = -std::numeric_limits<float>::infinity();
    for (const float* row : rows) {
      score = std::max(score, row[at]);
    }
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k][at] == score && foresees(k)) {
        return true;
      }
    }
    return false;
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (foresees(k)) {
      return true;
    }
  }
  return false;
}

// A transition's spec reward is a penalty when it is below -threshold times the spec reward's
// scale (max |R| over the range the analysis gives the whole reward).
constexpr bool is_penalty(double reward, double reward_scale, double threshold) {
  return reward < -threshold * reward_scale;
}

// The paper's reward surprise: a penalty that the modules which decided the action did not
// foresee (deciders_foresee_penalty with the same threshold).
constexpr bool is_reward_surprise(double reward, double reward_scale, double threshold,
                                  bool foreseen) {
  return is_penalty(reward, reward_scale, threshold) && !foreseen;
}

}  // namespace rewardc
