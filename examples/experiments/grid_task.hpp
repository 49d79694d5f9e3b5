// Figure 1's task: the grid world with its goals fixed for a run and a random start per
// episode, the perfect nearest-neighbor agent, and training to the criterion (docs/experiments.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <rewardc/agent_config.hpp>
#include <rewardc/arbiter.hpp>
#include <rewardc/environment.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/monolithic_agent.hpp>
#include <rewardc/rng.hpp>

namespace rewardc::experiments {

// The grid world of docs/environments.md with one change: the goal cells are given (fixed for
// a whole run) and only the start is drawn at reset. The observation (x, y, visited[i]) does
// not show where the goals are, so a learner can only learn a layout that stays put; the
// runtime's GridWorld draws goals and start from one seed, which is why this wrapper exists.
// Moves, borders, latching, reward (newly visited goals / N) and episode ends are GridWorld's.
class FixedGoalGrid {
 public:
  FixedGoalGrid(std::int32_t size, std::vector<Cell> goals, std::int32_t step_cap)
      : size_(size), step_cap_(step_cap), goals_(std::move(goals)) {
    layout_.push_back(range_slot("x", 0, size - 1));
    layout_.push_back(range_slot("y", 0, size - 1));
    for (std::int32_t i = 0; i < std::int32_t(goals_.size()); ++i) {
      layout_.push_back(bool_slot(element_name("visited", i)));
    }
    goal_at_.assign(std::size_t(size * size), -1);
    for (std::size_t i = 0; i < goals_.size(); ++i) {
      goal_at_[std::size_t(goals_[i].y * size + goals_[i].x)] = std::int32_t(i);
    }
    for (std::int32_t c = 0; c < size * size; ++c) {
      if (goal_at_[std::size_t(c)] < 0) {
        free_.push_back({c % size, c / size});
      }
    }
    observation_.assign(layout_.size(), 0);
  }

  // The start is a uniform cell without a goal, drawn from Rng(seed).
  std::span<const std::int32_t> reset(std::uint64_t seed) {
    Rng rng(seed);
    return reset_at(free_[std::size_t(rng.below(free_.size()))]);
  }
  std::span<const std::int32_t> reset_at(Cell start) {
    position_ = start;
    std::fill(observation_.begin(), observation_.end(), 0);
    observation_[0] = start.x;
    observation_[1] = start.y;
    visited_count_ = 0;
    steps_ = 0;
    return observation_;
  }
  StepResult step(int action) {
    position_ = grid_move(position_, action, size_);
    observation_[0] = position_.x;
    observation_[1] = position_.y;
    ++steps_;
    double reward = 0;
    const std::int32_t goal = goal_at_[std::size_t(position_.y * size_ + position_.x)];
    if (goal >= 0 && observation_[std::size_t(2 + goal)] == 0) {
      observation_[std::size_t(2 + goal)] = 1;
      ++visited_count_;
      reward = 1.0 / double(goals_.size());
    }
    const bool terminated = visited_count_ == std::int32_t(goals_.size());
    return {observation_, reward, terminated, !terminated && steps_ >= step_cap_};
  }

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return int(grid_action_names.size()); }
  std::span<const std::string_view> action_names() const { return grid_action_names; }

  std::span<const Cell> goals() const { return goals_; }
  std::span<const Cell> free_cells() const { return free_; }
  Cell position() const { return position_; }
  std::int32_t size() const { return size_; }
  std::int32_t step_cap() const { return step_cap_; }
  bool visited(std::int32_t goal) const { return observation_[std::size_t(2 + goal)] != 0; }
  std::int32_t visited_count() const { return visited_count_; }
  std::int32_t steps() const { return steps_; }

 private:
  std::int32_t size_;
  std::int32_t step_cap_;
  std::vector<Cell> goals_;
  ObservationLayout layout_;
  std::vector<std::int32_t> goal_at_;
  std::vector<Cell> free_;
  std::vector<std::int32_t> observation_;
  Cell position_;
  std::int32_t visited_count_ = 0;
  std::int32_t steps_ = 0;
};

static_assert(Environment<FixedGoalGrid>);

// What one Figure 1 run needs besides the agent; everything derived from (goals, seed).
struct GridSetup {
  std::int32_t size = 20;
  std::int32_t goals = 1;
  std::uint64_t seed = 1;
  std::int32_t step_cap = 1000;     // training and final-evaluation episodes
  std::int32_t eval_starts = 20;    // the fixed set of evaluation starts
  double criterion = 0.9;           // perfect mean / agent mean must reach this
  std::uint64_t cap = 1'000'000;    // training steps; beyond, the run is censored
  std::uint64_t eval_every = 1000;  // the evaluation grid (docs/experiments.md)
  double eval_growth = 0.05;
};

// The Rng streams of a run; the agent's own is AgentConfig{seed, stream = agent_stream}.
inline constexpr std::uint64_t layout_stream = 1;   // the goal cells and the evaluation starts
inline constexpr std::uint64_t episode_stream = 2;  // training episodes' starts
inline constexpr std::uint64_t tie_stream = 3;      // evaluation ties (fresh each evaluation)
inline constexpr std::uint64_t agent_stream = 4;

// The goal cells of a run: the runtime GridWorld's draw (docs/environments.md) from a seed of
// the layout stream, so that every agent of a (goals, seed) pair sees the same layout.
inline FixedGoalGrid make_grid(const GridSetup& setup) {
  Rng rng(setup.seed, layout_stream);
  GridWorld world({.size = setup.size, .goals = setup.goals, .step_cap = setup.step_cap});
  world.reset(rng.next());
  return FixedGoalGrid(setup.size, {world.goals().begin(), world.goals().end()}, setup.step_cap);
}

inline std::vector<Cell> evaluation_starts(const GridSetup& setup, const FixedGoalGrid& grid) {
  Rng rng(setup.seed, layout_stream);
  rng.next();  // the layout's seed
  std::vector<Cell> starts;
  for (std::int32_t k = 0; k < setup.eval_starts; ++k) {
    starts.push_back(grid.free_cells()[std::size_t(rng.below(grid.free_cells().size()))]);
  }
  return starts;
}

// The perfect nearest-neighbor agent's steps from `start` to the last goal: the
// nearest-neighbor arbiter (argmax_a max_i Q_i) over the exact module values
// Q_i(s, a) = gamma^d(move(s, a), g_i) / N of the unvisited goals (what Q-learning converges to
// for the module "visit goal i": reward 1/N on arrival, discount gamma), ties at random.
inline std::int32_t perfect_steps(FixedGoalGrid& grid, Cell start, double gamma, Rng& ties) {
  grid.reset_at(start);
  const double n = double(grid.goals().size());
  std::array<double, 4> scores{};
  for (;;) {
    for (int a = 0; a < 4; ++a) {
      const Cell next = grid_move(grid.position(), a, grid.size());
      double best = -1;
      for (std::int32_t i = 0; i < std::int32_t(grid.goals().size()); ++i) {
        if (!grid.visited(i)) {
          best = std::max(best,
                          std::pow(gamma, grid_distance(next, grid.goals()[std::size_t(i)])) / n);
        }
      }
      scores[std::size_t(a)] = best;
    }
    const StepResult r = grid.step(argmax_random_tie(std::span<const double>(scores), ties));
    if (r.terminated) {
      return grid.steps();
    }
  }
}

// The agent's greedy episode from `start`: its steps to the last goal, or -1 when `budget`
// steps did not suffice. Learns nothing; ties come from `ties`, not from the agent's stream.
template <class Agent>
std::int32_t greedy_steps(Agent& agent, FixedGoalGrid& grid, Cell start, std::int32_t budget,
                          Rng& ties) {
  std::span<const std::int32_t> obs = grid.reset_at(start);
  for (std::int32_t t = 0; t < budget; ++t) {
    const StepResult r = grid.step(agent.greedy(obs, ties));
    if (r.terminated) {
      return grid.steps();
    }
    obs = r.observation;
  }
  return -1;
}

// What a Figure 1 run found.
struct GridOutcome {
  std::string status;             // reached | censored | unallocatable
  std::uint64_t steps = 0;        // time to criterion, or the cap when censored
  std::uint64_t evaluations = 0;  // criterion evaluations made
  double perfect_mean = 0;        // the perfect agent's mean steps over the starts
  double final_mean = 0;          // the agent's at the end (unfinished episodes count step_cap)
  double final_completed = 0;     // the share of final episodes that visited every goal
  std::string note;               // why a table could not be allocated
};

// The criterion (docs/experiments.md): over the fixed starts, the agent's total greedy steps
// to the last goal are at most the perfect agent's total / criterion, every episode finishing.
// An evaluation stops as soon as the budget is spent: it has failed by then.
template <class Agent>
bool meets_criterion(Agent& agent, FixedGoalGrid& grid, std::span<const Cell> starts,
                     std::int64_t budget, std::uint64_t seed) {
  Rng ties(seed, tie_stream);
  for (const Cell& start : starts) {
    const std::int32_t steps = greedy_steps(agent, grid, start, std::int32_t(budget), ties);
    if (steps < 0) {
      return false;
    }
    budget -= steps;
  }
  return true;
}

// Trains `agent` (a ModularAgent or the MonolithicAgent) on the run's layout until its greedy
// policy meets the criterion or the cap is reached. Evaluated after every eval_every steps,
// and once the run is long, every eval_growth of the steps so far (rounded down to a multiple
// of eval_every): a relative resolution of 5% for a logarithmic number of evaluations.
template <class Agent>
GridOutcome train_to_criterion(Agent& agent, const GridSetup& setup) {
  FixedGoalGrid grid = make_grid(setup);
  FixedGoalGrid eval_grid = grid;
  const std::vector<Cell> starts = evaluation_starts(setup, grid);
  const double gamma = agent.config().learner.gamma;
  GridOutcome outcome;
  {
    Rng ties(setup.seed, tie_stream);
    std::int64_t total = 0;
    for (const Cell& start : starts) {
      total += perfect_steps(eval_grid, start, gamma, ties);
    }
    outcome.perfect_mean = double(total) / double(starts.size());
  }
  const auto budget =
      std::int64_t(std::floor(outcome.perfect_mean * double(starts.size()) / setup.criterion));

  Rng episodes(setup.seed, episode_stream);
  std::span<const std::int32_t> obs = grid.reset(episodes.next());
  std::int32_t action = agent.begin_episode(obs);
  std::uint64_t t = 0;
  std::uint64_t next_eval = setup.eval_every;
  bool reached = false;
  while (t < setup.cap) {
    const StepResult r = grid.step(action);
    ++t;
    if constexpr (std::is_same_v<Agent, MonolithicAgent>) {
      action = agent.observe(r.observation, r.reward, r.terminated);
    } else {
      action = agent.observe(r.observation, r.terminated);
    }
    if (r.terminated || r.truncated) {
      action = agent.begin_episode(grid.reset(episodes.next()));
    }
    if (t == next_eval) {
      ++outcome.evaluations;
      if (meets_criterion(agent, eval_grid, starts, budget, setup.seed)) {
        reached = true;
        break;
      }
      const std::uint64_t grown =
          std::uint64_t(double(t) * setup.eval_growth) / setup.eval_every * setup.eval_every;
      next_eval = t + std::max(setup.eval_every, grown);
    }
  }
  outcome.status = reached ? "reached" : "censored";
  outcome.steps = t;

  Rng ties(setup.seed, tie_stream);
  std::int64_t total = 0;
  std::int32_t completed = 0;
  for (const Cell& start : starts) {
    const std::int32_t steps = greedy_steps(agent, eval_grid, start, setup.step_cap, ties);
    total += steps < 0 ? setup.step_cap : steps;
    completed += steps < 0 ? 0 : 1;
  }
  outcome.final_mean = double(total) / double(starts.size());
  outcome.final_completed = double(completed) / double(starts.size());
  return outcome;
}

// The modular agents of Figure 1 by N: the generated ones (grid_generated.cpp.in, one per
// compiled N) and the dynamic one for any N (grid_dynamic.cpp).
GridOutcome train_generated_grid(std::int32_t goals, const GridSetup& setup, AgentConfig config);
bool has_generated_grid(std::int32_t goals);
GridOutcome train_dynamic_grid(const GridSetup& setup, AgentConfig config);

}  // namespace rewardc::experiments
