// Shared by the environment tests: a spec's Model, the layout it implies, and random actions.
#pragma once

#include <catch2/catch.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <rewardc/gridworld.hpp>
#include <rewardc/observation_layout.hpp>

#include "analyzer/model/model.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/run_command.hpp"

namespace rewardc::testing {

// The grid worlds' actions as the ints an environment's step takes.
namespace grid_moves {
constexpr int up = static_cast<int>(GridAction::up);
constexpr int down = static_cast<int>(GridAction::down);
constexpr int left = static_cast<int>(GridAction::left);
constexpr int right = static_cast<int>(GridAction::right);
}  // namespace grid_moves

// The first move of a shortest path from `from` to `to` on the grid worlds' board.
inline int toward(Cell from, Cell to) {
  if (from.x < to.x) {
    return static_cast<int>(GridAction::right);
  }
  if (from.x > to.x) {
    return static_cast<int>(GridAction::left);
  }
  return static_cast<int>(from.y < to.y ? GridAction::up : GridAction::down);
}

inline analyzer::Model load_example(const std::string& path,
                                    const std::vector<analyzer::ConstOverride>& overrides = {}) {
  FrontEndResult result = run_front_end(read_source_file(path), path, overrides);
  INFO(result.diagnostics);
  REQUIRE(result.model);
  return std::move(*result.model);
}

// The layout an agent built from the spec expects: its slots' names and domains.
inline ObservationLayout layout_of(const analyzer::Model& model) {
  ObservationLayout layout;
  for (const analyzer::Slot& slot : model.slots) {
    layout.push_back({slot.name, slot.domain.size(), slot.domain.low});
  }
  return layout;
}

inline std::vector<std::string> action_names_of(const analyzer::Model& model) {
  std::vector<std::string> names;
  for (const analyzer::Action& action : model.actions) {
    names.push_back(action.name);
  }
  return names;
}

template <class Env>
void require_matches_spec(const Env& env, const analyzer::Model& model) {
  auto mismatch = layout_mismatch(layout_of(model), env.layout());
  INFO(mismatch.value_or(""));
  CHECK_FALSE(mismatch);
  std::vector<std::string> names(env.action_names().begin(), env.action_names().end());
  CHECK(names == action_names_of(model));
  CHECK(env.action_count() == static_cast<int>(model.actions.size()));
}

// Every value of an observation lies inside its slot's domain.
inline bool within_layout(std::span<const std::int32_t> observation,
                          const ObservationLayout& layout) {
  if (observation.size() != layout.size()) {
    return false;
  }
  for (std::size_t i = 0; i < layout.size(); ++i) {
    if (observation[i] < layout[i].lowest ||
        observation[i] >= layout[i].lowest + layout[i].values) {
      return false;
    }
  }
  return true;
}

// One recorded episode: the first observation, then per step the action, observation, reward
// and ends.
struct Trajectory {
  std::vector<std::vector<std::int32_t>> observations;
  std::vector<int> actions;
  std::vector<double> rewards;
  std::vector<bool> terminated;
  std::vector<bool> truncated;
  friend bool operator==(const Trajectory&, const Trajectory&) = default;
};

// Runs one episode from `seed` with uniformly random actions drawn from `action_seed`.
template <class Env, class Rng>
Trajectory random_episode(Env& env, std::uint64_t seed, Rng action_rng, int max_steps = 100000) {
  Trajectory t;
  auto first = env.reset(seed);
  t.observations.emplace_back(first.begin(), first.end());
  for (int i = 0; i < max_steps; ++i) {
    const int action =
        static_cast<int>(action_rng.below(static_cast<std::uint64_t>(env.action_count())));
    auto step = env.step(action);
    t.actions.push_back(action);
    t.observations.emplace_back(step.observation.begin(), step.observation.end());
    t.rewards.push_back(step.reward);
    t.terminated.push_back(step.terminated);
    t.truncated.push_back(step.truncated);
    if (step.terminated || step.truncated) {
      break;
    }
  }
  return t;
}

}  // namespace rewardc::testing
