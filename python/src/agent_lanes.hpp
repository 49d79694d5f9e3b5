// Training one agent on K built-in environments in lockstep, one lane (episode context) per
// environment, entirely in C++: what rewardc.Agent._train_vector runs (and _train_lanes, its
// test entry point over a list of environments). No Python object is touched here, so the
// caller releases the GIL around it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/value_memo.hpp"
#include "driver/run_progress.hpp"
#include "driver/run_training.hpp"
#include "rewardc/environment.hpp"
#include "rewardc/rng.hpp"

namespace rewardc::python {

// The reset seed of lane `lane`'s episode number `episode` (0 for the first) in a lockstep
// training call that began at agent step `start_steps`: `seed` itself in a fixed world (every
// episode the same world, as `rewardc run --world fixed`), else a SplitMix64 chain over
// (seed, start_steps, lane, episode), so that lanes, episodes and successive calls all meet
// different worlds and the same call twice meets the same ones.
inline std::uint64_t lane_seed(std::uint64_t seed, bool fixed_world, std::uint64_t start_steps,
                               std::uint64_t lane, std::uint64_t episode) {
  if (fixed_world) {
    return seed;
  }
  std::uint64_t h = SplitMix64(seed).next();
  h = SplitMix64(h ^ start_steps).next();
  h = SplitMix64(h ^ lane).next();
  return SplitMix64(h ^ episode).next();
}

// `steps` transitions over the lanes 0 .. K-1 of `agent`, lane k on envs[k], in rounds as a
// vectorized loop over the batch forms takes them: every lane's action in lane order, then every
// environment's step and its lane's update in lane order (the last round has only the lanes
// `steps` leaves it, so the agent's step count grows by exactly `steps`). Each lane begins an
// episode in its environment reset with lane_seed, and the next one as soon as one ends. Lane 0 is
// the episode in the agent, lane k > 0 waits in contexts[k - 1] (at least K - 1 contexts, not in an
// episode: every lane starts afresh, and every lane's unfinished episode is abandoned at the end,
// as `rewardc run` does). Finished episodes go to `history` in the order they finish; the result's
// unfinished_steps is the unfinished episodes' steps summed over the lanes. `interrupted` as
// driver::run_detail::train asks it.
inline driver::run_detail::TrainingTail train_lanes(
    driver::run_detail::Agent& agent,
    std::vector<driver::run_detail::Agent::EpisodeContext>& contexts,
    std::span<AnyEnvironment* const> envs, analyzer::Evaluator& spec_reward,
    const driver::run_detail::Seeding& seeding, std::int64_t steps,
    driver::run_detail::EpisodeLog& history, driver::run_detail::Progress* progress,
    const std::function<bool()>& interrupted = {}) {
  using driver::run_detail::EpisodeReturns;
  struct Lane {
    EpisodeReturns returns;
    std::int64_t length = 0;
    std::uint64_t episodes = 0;
    analyzer::PreviousObservation before;
    // Per lane: the lanes' worlds differ, and each lane's reward slots seldom change a step.
    analyzer::ValueMemo spec_memo;
  };
  const std::size_t k_count = envs.size();
  const std::uint64_t start = agent.steps();
  const analyzer::Model& model = spec_reward.model();
  std::vector<Lane> lanes(k_count,
                          Lane{{},
                               0,
                               0,
                               analyzer::PreviousObservation(model),
                               analyzer::ValueMemo(analyzer::read_set(model, model.reward))});
  // Lane `here` is in the agent and lane k waits in contexts[holder[k]]: one swap a step brings
  // the next lane in and leaves the last in the context it came from.
  std::size_t here = 0;
  std::vector<std::size_t> holder(k_count, 0);
  for (std::size_t k = 1; k < k_count; ++k) {
    holder[k] = k - 1;
  }
  auto bring = [&](std::size_t k) {
    if (k != here) {
      agent.swap_episode(contexts[holder[k]]);
      holder[here] = holder[k];
      here = k;
    }
  };
  // Lane 0 back in the agent and lane k in contexts[k - 1], as they came, also when a step
  // throws: the caller gives each context back to its lane.
  auto restore = [&] {
    bring(0);
    for (std::size_t k = 1; k < k_count; ++k) {
      while (holder[k] != k - 1) {
        const std::size_t other = holder[k];
        std::swap(contexts[other], contexts[k - 1]);
        // The lane that was in contexts[k - 1] is now in contexts[other].
        for (std::size_t j = 1; j < k_count; ++j) {
          if (j != k && holder[j] == k - 1) {
            holder[j] = other;
            break;
          }
        }
        holder[k] = k - 1;
      }
    }
  };
  std::vector<std::int32_t> actions(k_count, 0);
  std::int64_t step = 0;
  bool stopped = false;
  try {
    while (step < steps && !stopped) {
      const auto rows = static_cast<std::size_t>(
          std::min<std::int64_t>(static_cast<std::int64_t>(k_count), steps - step));
      if (interrupted &&
          step / driver::run_detail::interrupt_interval !=
              (step + static_cast<std::int64_t>(rows)) / driver::run_detail::interrupt_interval &&
          interrupted()) {
        stopped = true;
        break;
      }
      if (progress != nullptr) {
        progress->update(step, steps, history);
      }
      // A round as a vectorized loop writes it with the batch forms: every lane's action (a new
      // episode's first where one begins), then every environment's step and the lane's update.
      // A lane in an episode already has its action (its last observe's): only a lane that
      // begins one is swapped in here.
      for (std::size_t k = 0; k < rows; ++k) {
        Lane& lane = lanes[k];
        if (lane.length == 0) {
          bring(k);
          const Observation first =
              envs[k]->reset(lane_seed(seeding.seed, seeding.fixed_world, start, k, lane.episodes));
          lane.before.keep(first);
          actions[k] = agent.begin_episode(first);
        }
      }
      for (std::size_t k = 0; k < rows; ++k) {
        Lane& lane = lanes[k];
        const std::int32_t action = actions[k];
        const StepResult r = envs[k]->step(action);
        bring(k);
        lane.returns.spec += lane.spec_memo.get(r.observation, lane.before.get(), action, [&] {
          return spec_reward.reward(r.observation, action, lane.before.get());
        });
        lane.before.keep(r.observation);
        lane.returns.environment += r.reward;
        ++lane.length;
        // A truncated episode is observed as not terminated: it bootstraps (modular_agent.hpp).
        actions[k] = agent.observe(r.observation, r.terminated);
        if (r.terminated || r.truncated) {
          history.add(lane.returns, lane.length, r.terminated, r.observation);
          lane.returns = EpisodeReturns{};
          lane.length = 0;
          ++lane.episodes;
        }
      }
      step += static_cast<std::int64_t>(rows);
    }
  } catch (...) {
    restore();
    throw;
  }
  std::int64_t unfinished = 0;
  for (std::size_t k = 0; k < k_count; ++k) {
    unfinished += lanes[k].length;
    // Abandoned: a context left in an episode would begin the next call in the middle of one.
    bring(k);
    agent.abandon_episode();
  }
  restore();
  return {unfinished, step, stopped};
}

}  // namespace rewardc::python
