// What a run learns from and is judged by: the record of finished episodes, with goals reached
// per achievement group, and the greedy evaluation before and after training.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "driver/run_environment.hpp"
#include "driver/run_summary.hpp"
#include "rewardc/environment.hpp"
#include "rewardc/modular_agent.hpp"

namespace rewardc::driver::run_detail {

using Agent = ModularAgent<analyzer::DynamicModules>;

// The agent's RNG stream and the greedy evaluation's tie-breaking stream; the environment's
// randomness comes from its reset seeds (Seeding), never from these.
inline constexpr std::uint64_t agent_stream = 1;
inline constexpr std::uint64_t evaluation_stream = 2;

// The achievement modules of one group (a family or a lone module): the latched slots whose
// becoming true is the module's goal.
struct AchievementGroup {
  std::string name;
  std::vector<std::int32_t> slots;
};

std::vector<AchievementGroup> achievement_groups(Agent& agent,
                                                 const analyzer::Decomposition& decomposition);

// What an episode earned: the spec's reward summed over its transitions, as `rewardc eval`
// computes it on each transition's new observation (what the agent learns from), and the
// environment's own reward summed (its measure of the task: goals reached, fruits eaten).
struct EpisodeReturns {
  double spec = 0;
  double environment = 0;
};

// Finished episodes, with per achievement group the number of goals reached.
class EpisodeLog {
 public:
  explicit EpisodeLog(const std::vector<AchievementGroup>& groups) : groups_(&groups) {}

  void add(EpisodeReturns returns, std::int64_t length, bool terminated, Observation last) {
    returns_.push_back(returns.spec);
    environment_returns_.push_back(returns.environment);
    lengths_.push_back(length);
    terminated_.push_back(terminated ? 1 : 0);
    for (const AchievementGroup& g : *groups_) {
      std::int64_t reached = 0;
      for (std::int32_t slot : g.slots) {
        reached += last[static_cast<std::size_t>(slot)] != 0 ? 1 : 0;
      }
      reached_.push_back(reached);
    }
  }

  std::int64_t size() const { return static_cast<std::int64_t>(returns_.size()); }
  // Per episode, in order: the spec's return, the environment's, the length, and whether it
  // terminated (else the step cap truncated it).
  const std::vector<double>& spec_returns() const { return returns_; }
  const std::vector<double>& environment_returns() const { return environment_returns_; }
  const std::vector<std::int64_t>& lengths() const { return lengths_; }
  const std::vector<std::uint8_t>& terminated() const { return terminated_; }

  // The mean spec return, or environment return, of the last `count` episodes (0 before any).
  double mean_recent_return(std::int64_t count) const { return mean_recent(returns_, count); }
  double mean_recent_environment_return(std::int64_t count) const {
    return mean_recent(environment_returns_, count);
  }

  // The statistics of episodes [begin, end), in episode order so that sums are reproducible.
  Json stats(std::int64_t begin, std::int64_t end) const {
    const auto n = static_cast<double>(end - begin);
    double total_return = 0;
    double total_environment_return = 0;
    double total_length = 0;
    double terminated = 0;
    std::vector<double> reached(groups_->size(), 0.0);
    for (std::int64_t e = begin; e < end; ++e) {
      const auto i = static_cast<std::size_t>(e);
      total_return += returns_[i];
      total_environment_return += environment_returns_[i];
      total_length += static_cast<double>(lengths_[i]);
      terminated += terminated_[i];
      for (std::size_t g = 0; g < groups_->size(); ++g) {
        reached[g] += static_cast<double>(reached_[i * groups_->size() + g]);
      }
    }
    Json out;
    out["first_episode"] = begin + 1;
    out["episodes"] = end - begin;
    out["mean_spec_return"] = n > 0 ? total_return / n : 0.0;
    out["mean_environment_return"] = n > 0 ? total_environment_return / n : 0.0;
    out["mean_length"] = n > 0 ? total_length / n : 0.0;
    out["terminated_rate"] = n > 0 ? terminated / n : 0.0;
    Json achievements = Json::array();
    for (std::size_t g = 0; g < groups_->size(); ++g) {
      achievements.push_back(n > 0 ? reached[g] / n : 0.0);
    }
    out["goals_reached"] = achievements;  // per achievement group, the mean per episode
    return out;
  }

 private:
  double mean_recent(const std::vector<double>& returns, std::int64_t count) const {
    const std::int64_t begin = std::max<std::int64_t>(0, size() - count);
    double sum = 0;
    for (std::int64_t e = begin; e < size(); ++e) {
      sum += returns[static_cast<std::size_t>(e)];
    }
    return size() > begin ? sum / static_cast<double>(size() - begin) : 0.0;
  }

  const std::vector<AchievementGroup>* groups_;
  std::vector<double> returns_;  // the spec's
  std::vector<double> environment_returns_;
  std::vector<std::int64_t> lengths_;
  std::vector<std::uint8_t> terminated_;
  std::vector<std::int64_t> reached_;  // episode-major, one per group
};

// What a call of train() leaves behind: the steps of the episode it did not finish, and
// the steps it made when `interrupted` stopped it early.
struct TrainingTail {
  std::int64_t unfinished_steps = 0;
  std::int64_t steps = 0;
  bool interrupted = false;
};

// Asked every `interrupt_interval` steps whether to stop (the Python module's Ctrl-C).
inline constexpr std::int64_t interrupt_interval = 1 << 16;

class Progress;

// `steps` training steps as `rewardc run` takes them, from a new episode: each episode reset
// with the seeding's training seed at the agent's step count, the spec's reward and the
// environment's summed per episode into `history`; an episode the steps end inside is left
// unfinished (counted in the result). What `rewardc run` and the Python module's batch
// training share, so that the two train bit for bit alike.
// `interrupted`, when given, is asked every interrupt_interval steps; true stops the training
// there, between two steps.
TrainingTail train(Agent& agent, AnyEnvironment& env, analyzer::Evaluator& spec_reward,
                   const Seeding& seeding, std::int64_t steps, EpisodeLog& history,
                   Progress* progress, const std::function<bool()>& interrupted = {});

// Greedy episodes, learning nothing and leaving the agent's RNG alone:
// ties are broken by a stream of their own, restarted for every evaluation, so that the
// evaluations before and after training meet the same episodes with the same tie stream.
Json evaluate(Agent& agent, AnyEnvironment& env, analyzer::Evaluator& spec_reward,
              const std::vector<AchievementGroup>& groups, std::int64_t count,
              const Seeding& seeding);

}  // namespace rewardc::driver::run_detail
