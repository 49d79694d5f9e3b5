// The modular agent's judge (AgentConfig::arbitration): it keeps the arbitration statistics
// (arbitration_stats.hpp) and finds the conflicts merging acts on.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <vector>

#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_loss.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/merging.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"

namespace rewardc::modular {

// The judge when the arbitration statistics are off: nothing judged, nothing drawn.
struct NoJudge {
  void note_transition(const auto&, const auto&, Observation) {}
  void note_decision(const auto&, const auto&, std::int32_t, bool) {}

  // Nothing of an episode to keep (ModularAgent::EpisodeContext).
  struct Episode {};
  static Episode fresh_episode() { return {}; }
  static void swap_episode(Episode&) noexcept {}
};

// When on, each choice is judged right after it is made, from the rows the arbiter combined,
// and each transition's spec reward against that judgement, in functions of their own that
// only read the tables and draw nothing, so the agent chooses and learns exactly as without
// them. The agent runs the step with this judge only when the statistics are on, and with
// NoJudge otherwise, so that without them the step is the code it was before they existed.
// They need the module set's reward ranges (HasRewardRanges).
//
// With merged voters (merged_modules.hpp) the judge also names, from each judged choice, the
// pair of base modules it set against each other, and asks the voters to mark the state for
// their merged module when the choice lost too much or a penalty came unforeseen.
//
// Interface: built from the core and the constant terms' k; note_decision after each choice,
// note_transition before each step learns; what it counted (stats), the scales it judges by
// (scales, reward_scale) and whether any penalty is possible.
template <ModuleSet Modules>
class Arbitration {
 public:
  Arbitration() = default;
  // The scales from the module set's reward ranges, and scratch for a state's voting rows,
  // allocated here so that a step allocates nothing.
  Arbitration(const Core<Modules>& core, double constant_offset) {
    if (!core.config.arbitration.enabled) {
      return;
    }
    if constexpr (HasRewardRanges<Modules>) {
      const double gamma = core.config.learner.gamma;
      RewardRange total{constant_offset, constant_offset};
      for (const ModuleRef& ref : core.refs) {
        const RewardRange r = core.modules.reward_range(ref.group, ref.member);
        const double bound = std::max(std::fabs(r.low), std::fabs(r.high));
        // An achievement paid once is worth at most its one payment; any other module may
        // be paid its bound on every step.
        const bool once = ref.achievement_slot >= 0 && core.pays_once(ref.group);
        scales_.push_back({bound, once ? bound : bound / (1.0 - gamma)});
        total.low += r.low;
        total.high += r.high;
      }
      constant_offset_ = constant_offset;
      reward_scale_ = std::max(std::fabs(total.low), std::fabs(total.high));
      // Where even the lowest reward the ranges allow is no penalty, no transition needs its
      // reward computed.
      penalty_possible_ =
          is_penalty(total.low, reward_scale_, core.config.arbitration.surprise_threshold);
      grow(core.refs.size());
      scores_.assign(std::size_t(core.action_count), 0.0);
    } else {
      (void)constant_offset;
      throw std::invalid_argument(
          "the arbitration statistics need each module's reward range, and this module set "
          "gives none (reward_range(g, i), module_set.hpp)");
    }
  }

  // What the statistics counted (all 0 when they are off).
  const ArbitrationStats& stats() const { return stats_; }
  // Module k's scales, and the spec reward's (max |R| over the range the module ranges and the
  // constant terms give it). Empty and 0 when the statistics are off.
  std::span<const ModuleScale> scales() const { return scales_; }
  double reward_scale() const { return reward_scale_; }
  // Whether the ranges allow any penalty at all; if not, no transition's reward is computed.
  bool penalties_possible() const { return penalty_possible_; }

  // Judges the choice `chosen`, made from the rows of the voters in the current state (or,
  // between Sarsa's passes, in s'), for the transition that will take it. Not a hot path: one
  // function for every arbiter, which it reads from the configuration.
  template <class Voters>
  [[gnu::noinline]] void note_decision(Core<Modules>& core, Voters& voters, std::int32_t chosen,
                                       bool in_next_state) {
    decision_ = Decision{};
    const AgentConfig& config = core.config;
    if (core.steps + 1 <= config.arbitration.warmup) {
      return;  // it chooses the action of step steps + 1, which the warm-up leaves out
    }
    grow(voters.voter_bound(core));
    std::size_t voting = 0;
    const std::span<const ModuleScale> base_scales(scales_);
    voters.for_each_voter(core, in_next_state, [&](const float* row, std::uint32_t who) {
      rows_[voting] = row;
      voter_scales_[voting] = voters.scale(base_scales, who);
      who_[voting] = who;
      ++voting;
    });
    const std::span<const float* const> rows(rows_.data(), voting);
    const std::span<const ModuleScale> scales(voter_scales_.data(), voting);
    // The arbiter's own scores, summed in its order: equal bit for bit to those it chose from.
    arbiter_scores(config.arbiter, rows, scores_);
    const double best = *std::max_element(scores_.begin(), scores_.end());
    decision_.counted = true;
    decision_.action = chosen;
    decision_.greedy = scores_[std::size_t(chosen)] == best;
    if (!decision_.greedy) {
      return;
    }
    const ArbitrationStatsConfig& c = config.arbitration;
    decision_.loss =
        arbitration_loss(rows, scales, std::size_t(core.action_count), chosen, c.relevance);
    decision_.foreseen =
        penalty_possible_ &&
        deciders_foresee_penalty(config.arbiter, rows, scales, chosen, c.surprise_threshold);
    if constexpr (Voters::kMerging) {
      find_conflict(core, rows, scales, chosen);
    }
  }

  // Counts the transition that took the last action (core.action, still): its choice's loss,
  // and whether its spec reward was a penalty the deciders did not foresee.
  template <class Voters>
  [[gnu::noinline]] void note_transition(Core<Modules>& core, Voters& voters, Observation next) {
    const Decision d = decision_;
    decision_ = Decision{};
    const ArbitrationStatsConfig& c = core.config.arbitration;
    if (core.steps <= c.warmup) {
      return;
    }
    ++stats_.steps;
    // A choice the caller overrode, or that no step took, is not this transition's.
    if (!d.counted || !d.greedy || d.action != core.action) {
      return;
    }
    ++stats_.greedy_steps;
    stats_.relative_loss += d.loss.relative;
    stats_.value_loss += d.loss.value;
    stats_.worst_loss += d.loss.worst;
    stats_.losses_above += d.loss.relative > c.loss_threshold ? 1 : 0;
    constexpr bool merging = Voters::kMerging;
    if (merging && d.loss.relative > c.loss_threshold && d.loser >= 0 && d.winner >= 0) {
      voters.mark(core, std::uint32_t(d.loser), std::uint32_t(d.winner), MergeTrigger::loss,
                  d.loss.relative);
    }
    if (!penalty_possible_) {
      return;
    }
    // The spec's reward: every module's, achieved ones included, and the constant terms.
    // Merging also notes the learning module whose reward, against its scale, is lowest.
    double reward = constant_offset_;
    std::int64_t worst = -1;
    double worst_share = 0;
    core.for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const double r = core.module_reward(g, i, next, core.action);
        reward += r;
        if constexpr (merging) {
          const std::size_t k = first + std::size_t(i);
          const double share = scales_[k].reward > 0 ? r / scales_[k].reward : 0.0;
          if (core.states[k].active && share < worst_share) {
            worst_share = share;
            worst = std::int64_t(k);
          }
        } else {
          (void)first;
        }
      }
    });
    if (is_penalty(reward, reward_scale_, c.surprise_threshold)) {
      ++stats_.penalties;
      stats_.surprises += d.foreseen ? 0 : 1;
      // The module whose reward made the penalty takes part whatever its values: the penalty,
      // not its values, is the evidence. One already superseded here is not merged again.
      if (merging && !d.foreseen && worst >= 0 && d.winner >= 0 && worst != d.winner &&
          !voters.superseded(std::size_t(worst), false)) {
        voters.mark(core, std::uint32_t(worst), std::uint32_t(d.winner), MergeTrigger::surprise,
                    reward);
      }
    }
  }

 private:
  // The last choice's judgement, until a transition takes it.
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

 public:
  // The judge's share of an episode's state (ModularAgent::EpisodeContext): the last choice's
  // judgement, which that episode's next transition takes.
  struct Episode {
    Decision decision;
  };
  static Episode fresh_episode() { return {}; }
  void swap_episode(Episode& e) noexcept { std::swap(decision_, e.decision); }

 private:
  // The voting rows' scratch, for n voters at most; it grows only when a merged module is
  // created, which allocates anyway.
  void grow(std::size_t n) {
    if (rows_.size() < n) {
      rows_.resize(n, nullptr);
      voter_scales_.resize(n, ModuleScale{});
      who_.resize(n, 0);
    }
  }

  // From a judged choice: the relevant base modules that lost most and least by it (the loser
  // and the winner, the pair a merge would join). The winner loses least, ties to the one
  // whose value for the choice is largest against its value scale, then the first; under
  // nearest neighbor that is the module that decided. A merged module may win or lose; then
  // nothing is merged (merges join two base modules).
  void find_conflict(const Core<Modules>& core, std::span<const float* const> rows,
                     std::span<const ModuleScale> scales, std::int32_t chosen) {
    const auto at = std::size_t(chosen);
    const auto actions = std::size_t(core.action_count);
    const double relevance = core.config.arbitration.relevance;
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
      return v >= 0 && who_[std::size_t(v)] < core.refs.size() ? std::int64_t(who_[std::size_t(v)])
                                                               : std::int64_t(-1);
    };
    decision_.winner = base(winner);
    decision_.loser = loser != winner && most > 0 ? base(loser) : -1;
  }

  Decision decision_;
  ArbitrationStats stats_;
  std::vector<ModuleScale> scales_;  // per module k
  double reward_scale_ = 0.0;
  double constant_offset_ = 0.0;
  bool penalty_possible_ = false;
  std::vector<const float*> rows_;         // per voter: its row
  std::vector<ModuleScale> voter_scales_;  // its scales
  std::vector<std::uint32_t> who_;         // base module k, or K + merged j
  std::vector<double> scores_;
};

// The statistics compiled out (AgentFeatures::arbitration false): a judge that judges nothing
// and the empty answers of statistics that are off. The agent refuses a configuration that
// turns them on, so none of this is ever asked for more.
struct NoArbitration : NoJudge {
  NoArbitration() = default;
  NoArbitration(const auto&, double) {}
  const ArbitrationStats& stats() const { return stats_; }
  static std::span<const ModuleScale> scales() { return {}; }
  static constexpr double reward_scale() { return 0.0; }
  static constexpr bool penalties_possible() { return false; }

 private:
  ArbitrationStats stats_;
};

}  // namespace rewardc::modular
