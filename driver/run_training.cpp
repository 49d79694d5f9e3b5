// Grouping the agent's achievement modules and running the greedy evaluation, the parts of the
// training's bookkeeping that need the agent and the environment.
#include "driver/run_training.hpp"

#include "analyzer/model/value_memo.hpp"
#include "driver/run_progress.hpp"

#include <optional>
#include <utility>

#include <fmt/format.h>

namespace rewardc::driver::run_detail {

std::vector<AchievementGroup> achievement_groups(Agent& agent,
                                                 const analyzer::Decomposition& decomposition) {
  std::vector<AchievementGroup> groups;
  // What makes one line: a family, the fitted parts of one approximate split (they are no
  // family, but one group of terms), or a lone module.
  auto key_of = [&](const analyzer::Module& m) -> std::pair<int, std::int64_t> {
    if (m.family >= 0) {
      return {0, m.family};
    }
    for (const analyzer::Piece& p : m.pieces) {
      const std::int32_t split = decomposition.terms[static_cast<std::size_t>(p.term)].fitted_split;
      if (split >= 0) {
        return {1, split};
      }
    }
    return {2, &m - decomposition.modules.data()};
  };
  std::optional<std::pair<int, std::int64_t>> current;
  for (std::size_t k = 0; k < agent.module_count(); ++k) {
    const ModuleRef& ref = agent.module(k);
    if (ref.achievement_slot < 0) {
      continue;
    }
    const analyzer::Module& m =
        decomposition
            .modules[static_cast<std::size_t>(agent.modules().module_index(ref.group, ref.member))];
    const auto key = key_of(m);
    if (key != current) {
      current = key;
      const std::string name =
          key.first == 0 ? decomposition.families[static_cast<std::size_t>(m.family)].name
          : key.first == 1
              ? fmt::format(
                    "group '{}', fitted",
                    decomposition.approximation.splits[static_cast<std::size_t>(key.second)].group)
              : m.name;
      groups.push_back({name, {}});
    }
    groups.back().slots.push_back(ref.achievement_slot);
  }
  return groups;
}

TrainingTail train(Agent& agent, AnyEnvironment& env, analyzer::Evaluator& spec_reward,
                   const Seeding& seeding, std::int64_t steps, EpisodeLog& history,
                   Progress* progress, const std::function<bool()>& interrupted) {
  EpisodeReturns returns;
  std::int64_t length = 0;
  // The observation before each transition, kept only when the reward reads it (prev).
  analyzer::PreviousObservation before(spec_reward.model());
  // Most steps read the same reward slots as the step before (latched flags, a fixed world).
  analyzer::ValueMemo memo(analyzer::read_set(spec_reward.model(), spec_reward.model().reward));
  for (std::int64_t step = 0; step < steps; ++step) {
    if (interrupted && step % interrupt_interval == interrupt_interval - 1 && interrupted()) {
      return {length, step, true};
    }
    if (progress != nullptr) {
      progress->update(step, steps, history);
    }
    if (length == 0) {
      const Observation first = env.reset(seeding.training(agent.steps()));
      before.keep(first);
      agent.begin_episode(first);
    }
    const std::int32_t action = agent.act();
    const StepResult r = env.step(action);
    returns.spec += memo.get(r.observation, before.get(), action, [&] {
      return spec_reward.reward(r.observation, action, before.get());
    });
    before.keep(r.observation);
    returns.environment += r.reward;
    ++length;
    // A truncated episode is observed as not terminated: it bootstraps (modular_agent.hpp).
    agent.observe(r.observation, r.terminated);
    if (r.terminated || r.truncated) {
      history.add(returns, length, r.terminated, r.observation);
      returns = EpisodeReturns{};
      length = 0;
    }
  }
  return {length, steps, false};
}

Json evaluate(Agent& agent, AnyEnvironment& env, analyzer::Evaluator& spec_reward,
              const std::vector<AchievementGroup>& groups, std::int64_t count,
              const Seeding& seeding) {
  Rng tie_breaker(seeding.seed, evaluation_stream);
  EpisodeLog log(groups);
  for (std::int64_t e = 0; e < count; ++e) {
    Observation obs = env.reset(seeding.evaluation(e));
    EpisodeReturns returns;
    std::int64_t length = 0;
    analyzer::PreviousObservation before(spec_reward.model());
    before.keep(obs);
    while (true) {
      const std::int32_t action = agent.greedy(obs, tie_breaker);
      const StepResult r = env.step(action);
      returns.spec += spec_reward.reward(r.observation, action, before.get());
      before.keep(r.observation);
      returns.environment += r.reward;
      ++length;
      obs = r.observation;
      if (r.terminated || r.truncated) {
        log.add(returns, length, r.terminated, obs);
        break;
      }
    }
  }
  Json out = log.stats(0, count);
  out.erase("first_episode");
  return out;
}

}  // namespace rewardc::driver::run_detail
