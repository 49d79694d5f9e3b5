// Figure 1's task: the grid world with its goals fixed for a run and a random start per
// episode, the perfect arbiter agents, and training to the criterion (docs/experiments.md).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include <rewardc/agent_config.hpp>
#include <rewardc/arbiter.hpp>
#include <rewardc/environment.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/monolithic_agent.hpp>
#include <rewardc/rng.hpp>

#include "figure1_criterion.hpp"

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
  double criterion = 0.9;           // reference mean / agent mean must reach this
  std::uint64_t cap = 1'000'000;    // training steps; beyond, the run is censored
  std::uint64_t eval_every = 1000;  // the evaluation grid (docs/experiments.md)
  double eval_growth = 0.05;
  std::int32_t hold = 3;  // consecutive passing evaluations that meet the criterion
  bool online = false;    // also the criterion with the epsilon-greedy policy
  // The agent's arbiter for its perfect agent (exact module values); none for the monolithic.
  bool modular = true;
  // The reward is paid once, when the last goal is reached (the paper's equation 6), not 1/N
  // per goal: the discounted optimum of a single table is then the shortest tour itself.
  bool reward_at_end = false;
  // Learning curves: at each of these training steps (ascending), the greedy policy from the
  // fixed starts, each episode capped at step_cap. With run_to_cap the run trains to its cap
  // even once every criterion held, so that every curve spans the same budget.
  std::vector<std::uint64_t> curve_at;
  bool run_to_cap = false;
};

// The Rng streams of a run; the agent's own is AgentConfig{seed, stream = agent_stream}.
inline constexpr std::uint64_t layout_stream = 1;   // the goal cells and the evaluation starts
inline constexpr std::uint64_t episode_stream = 2;  // training episodes' starts
inline constexpr std::uint64_t tie_stream = 3;      // evaluation ties (fresh each evaluation)
inline constexpr std::uint64_t agent_stream = 4;
inline constexpr std::uint64_t online_stream = 5;  // the online evaluation's exploration

// The layout's seed: from the layout stream of the run's seed, mixed with N, so that each N
// has a layout of its own (no nesting: seed s at 10 goals does not contain its 5 goals).
inline std::uint64_t layout_seed(const GridSetup& setup) {
  Rng rng(setup.seed, layout_stream);
  return SplitMix64(rng.next() ^ (std::uint64_t(setup.goals) * 0x9e3779b97f4a7c15ULL)).next();
}

// The goal cells of a run: the runtime GridWorld's draw (docs/environments.md) from the
// layout's seed, so that every agent of a (goals, seed) pair sees the same layout.
inline FixedGoalGrid make_grid(const GridSetup& setup) {
  GridWorld world({.size = setup.size, .goals = setup.goals, .step_cap = setup.step_cap});
  world.reset(layout_seed(setup));
  return FixedGoalGrid(setup.size, {world.goals().begin(), world.goals().end()}, setup.step_cap);
}

// The fixed evaluation starts, uniform over the cells without a goal, from stream 1 of the
// layout's seed.
inline std::vector<Cell> evaluation_starts(const GridSetup& setup, const FixedGoalGrid& grid) {
  Rng rng(layout_seed(setup), 1);
  std::vector<Cell> starts;
  for (std::int32_t k = 0; k < setup.eval_starts; ++k) {
    starts.push_back(grid.free_cells()[std::size_t(rng.below(grid.free_cells().size()))]);
  }
  return starts;
}

// The perfect agent of an arbiter: the arbiter over the exact module values
// Q_i(s, a) = gamma^d(move(s, a), g_i) / N of the unvisited goals (what each module's
// Q-learning converges to, up to a common factor: reward on arrival, discount gamma), ties at
// random: nearest neighbor takes their maximum, greatest mass their sum. Its steps from `start`
// to the last goal, or -1 when `limit` steps did not suffice (greatest mass can be trapped).
// This is where a modular agent converges, not the reference: that is the shortest tour.
inline std::int32_t perfect_arbiter_steps(FixedGoalGrid& grid, Cell start, ArbiterKind arbiter,
                                          double gamma, std::int32_t limit, Rng& ties) {
  grid.reset_at(start);
  const double n = double(grid.goals().size());
  std::array<double, 4> scores{};
  for (std::int32_t t = 0; t < limit; ++t) {
    for (int a = 0; a < 4; ++a) {
      const Cell next = grid_move(grid.position(), a, grid.size());
      double score = arbiter == ArbiterKind::greatest_mass ? 0.0 : -1.0;
      for (std::int32_t i = 0; i < std::int32_t(grid.goals().size()); ++i) {
        if (!grid.visited(i)) {
          const double q = std::pow(gamma, grid_distance(next, grid.goals()[std::size_t(i)])) / n;
          score = arbiter == ArbiterKind::greatest_mass ? score + q : std::max(score, q);
        }
      }
      scores[std::size_t(a)] = score;
    }
    const StepResult r = grid.step(argmax_random_tie(std::span<const double>(scores), ties));
    if (r.terminated) {
      return grid.steps();
    }
  }
  return -1;
}

// The agent's episode from `start`: its steps to the last goal, or -1 when `budget` steps did
// not suffice. Greedy (ties from `ties`, not from the agent's stream) unless `epsilon` > 0:
// then epsilon-greedy as in training (a uniform action with probability epsilon), its draws
// from `ties` too. Learns nothing.
template <class Agent>
std::int32_t policy_steps(Agent& agent, FixedGoalGrid& grid, Cell start, std::int64_t budget,
                          Rng& ties, double epsilon = 0) {
  std::span<const std::int32_t> obs = grid.reset_at(start);
  for (std::int64_t t = 0; t < budget; ++t) {
    std::int32_t action = 0;
    if (epsilon > 0 && ties.uniform() < epsilon) {
      action = std::int32_t(ties.below(std::uint64_t(grid.action_count())));
    } else {
      action = agent.greedy(obs, ties);
    }
    const StepResult r = grid.step(action);
    if (r.terminated) {
      return grid.steps();
    }
    obs = r.observation;
  }
  return -1;
}

// What a Figure 1 run found. "nn" is the criterion against the perfect nearest-neighbor
// agent, one reference for every agent on a layout (the paper's, the figure's headline); the
// plain one is against the shortest tour; "own" against the agent's own perfect agent;
// "online" the shortest-tour criterion with the epsilon-greedy policy. Each: reached |
// censored, or n/a | off.
struct GridOutcome {
  std::string status;             // reached | censored | unallocatable
  std::uint64_t steps = 0;        // time to criterion (the onset of a held pass), or the cap
  std::uint64_t first_pass = 0;   // the first evaluation that passed at all (0: none)
  std::uint64_t evaluations = 0;  // criterion evaluations made
  std::uint64_t trained = 0;      // training steps when the run stopped
  double reference_mean = 0;      // the reference tour's mean steps over the starts
  bool reference_exact = true;    // exact shortest tours (else the heuristic's bound)
  double reference_lower = 0;     // the spanning-tree lower bound's mean
  // The perfect agent's (unfinished episodes count step_cap): the arbiter over the exact
  // module values, or for the monolithic agent the discounted-optimal walk.
  double arbiter_mean = 0;
  double arbiter_completed = 0;    // the share of its episodes that visited every goal
  bool arbiter_meets = false;      // it meets the reference criterion
  std::string own_status = "n/a";  // n/a: the perfect agent does not finish every episode
  std::uint64_t own_steps = 0;
  std::string online_status = "off";
  std::uint64_t online_steps = 0;
  // The perfect nearest-neighbor agent's mean steps over the starts (nearest_neighbor_walk,
  // ties from a fresh tie stream: the same for every agent of a (goals, seed) pair), and
  // whether the agent's own perfect agent meets the criterion against it.
  double nn_reference_mean = 0;
  bool nn_meets = false;
  std::string nn_status = "censored";
  std::uint64_t nn_steps = 0;
  double final_mean = 0;       // the agent's at the end (unfinished episodes count step_cap)
  double final_completed = 0;  // the share of final episodes that visited every goal
  std::string note;            // why a table could not be allocated
  // GridSetup::curve_at's points: the greedy policy's mean steps (unfinished episodes count
  // step_cap) and the share of its episodes that visited every goal.
  struct CurvePoint {
    std::uint64_t steps = 0;
    double mean_steps = 0;
    double completed = 0;
  };
  std::vector<CurvePoint> curve;
};

// Trains `agent` (a ModularAgent or the MonolithicAgent) on the run's layout until every
// criterion it tracks holds or the cap is reached. The criterion: over the fixed starts, the
// agent's total steps to the last goal at most floor(reference total / criterion), every
// episode finishing; met once `hold` consecutive evaluations pass (HeldPass). Evaluated after
// every eval_every steps, and once the run is long, every eval_growth of the steps so far
// (rounded down to a multiple of eval_every): a relative resolution of 5% for a logarithmic
// number of evaluations. The evaluations draw from streams of their own, so what is tracked
// never changes the training.
template <class Agent>
GridOutcome train_to_criterion(Agent& agent, const GridSetup& setup) {
  FixedGoalGrid grid = make_grid(setup);
  FixedGoalGrid eval_grid = grid;
  const std::vector<Cell> starts = evaluation_starts(setup, grid);
  const double gamma = agent.config().learner.gamma;
  const double count = double(starts.size());
  GridOutcome outcome;
  std::int64_t reference_total = 0;
  std::int64_t lower_total = 0;
  for (const Cell& start : starts) {
    reference_total += reference_tour(start, grid.goals());
    lower_total += tour_lower_bound(start, grid.goals());
  }
  outcome.reference_mean = double(reference_total) / count;
  outcome.reference_lower = double(lower_total) / count;
  outcome.reference_exact = grid.goals().size() <= exact_tour_max_goals;
  const auto budget_of = [&](std::int64_t total) {
    return std::int64_t(std::floor(double(total) / setup.criterion));
  };
  const std::int64_t budget = budget_of(reference_total);
  // The paper's reference: the perfect nearest-neighbor agent. Its walk is never shorter than
  // the shortest tour, so its budget is at least `budget`: a pass against the tour is a pass
  // against it, and tracking it never keeps a run going longer.
  std::int64_t nn_total = 0;
  {
    Rng ties(setup.seed, tie_stream);
    for (const Cell& start : starts) {
      const std::int32_t steps =
          nearest_neighbor_walk(start, grid.goals(), grid.size(), setup.step_cap, ties);
      nn_total += steps < 0 ? setup.step_cap : steps;
    }
  }
  outcome.nn_reference_mean = double(nn_total) / count;
  const std::int64_t nn_budget = budget_of(nn_total);
  std::int64_t own_budget = -1;  // none
  if (!setup.modular && grid.goals().size() <= 20) {
    // The monolithic agent's perfect agent: the discounted-optimal walk (its exact values).
    // Paid only at the last goal, the discounted optimum is the shortest tour.
    std::int64_t total = 0;
    if (setup.reward_at_end) {
      total = reference_total;
    } else {
      for (const Cell& start : starts) {
        total += discounted_optimal_tour(start, grid.goals(), gamma);
      }
    }
    outcome.arbiter_mean = double(total) / count;
    outcome.arbiter_completed = 1;
    outcome.arbiter_meets = total <= budget;
    outcome.nn_meets = total <= nn_budget;
    own_budget = budget_of(total);
    outcome.own_status = "censored";
  }
  if (setup.modular) {
    Rng ties(setup.seed, tie_stream);
    std::int64_t total = 0;
    std::int32_t completed = 0;
    for (const Cell& start : starts) {
      const std::int32_t steps = perfect_arbiter_steps(eval_grid, start, agent.config().arbiter,
                                                       gamma, setup.step_cap, ties);
      total += steps < 0 ? setup.step_cap : steps;
      completed += steps < 0 ? 0 : 1;
    }
    outcome.arbiter_mean = double(total) / count;
    outcome.arbiter_completed = double(completed) / count;
    const bool all = completed == std::int32_t(starts.size());
    outcome.arbiter_meets = all && total <= budget;
    outcome.nn_meets = all && total <= nn_budget;
    if (all) {
      own_budget = budget_of(total);
      outcome.own_status = "censored";
    }
  }
  const double epsilon = agent.config().exploration.parameter.start;
  if (setup.online) {
    outcome.online_status = "censored";
  }
  HeldPass tour(setup.hold);
  HeldPass own(setup.hold);
  HeldPass online(setup.hold);
  HeldPass nn(setup.hold);
  const auto done = [&] {
    return tour.met() && nn.met() && (own_budget < 0 || own.met()) &&
           (!setup.online || online.met());
  };

  // The greedy policy from every start, each episode capped at step_cap: (mean steps,
  // completed share), unfinished episodes counted at the cap. Ties from a fresh stream.
  const auto greedy_mean = [&] {
    Rng ties(setup.seed, tie_stream);
    std::int64_t total = 0;
    std::int32_t completed = 0;
    for (const Cell& start : starts) {
      const std::int32_t steps = policy_steps(agent, eval_grid, start, setup.step_cap, ties);
      total += steps < 0 ? setup.step_cap : steps;
      completed += steps < 0 ? 0 : 1;
    }
    return std::pair<double, double>{double(total) / count, double(completed) / count};
  };
  std::size_t next_curve = 0;

  Rng episodes(setup.seed, episode_stream);
  std::span<const std::int32_t> obs = grid.reset(episodes.next());
  std::int32_t action = agent.begin_episode(obs);
  std::uint64_t t = 0;
  std::uint64_t next_eval = setup.eval_every;
  while (t < setup.cap && (setup.run_to_cap || !done())) {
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
    while (next_curve < setup.curve_at.size() && setup.curve_at[next_curve] <= t) {
      if (setup.curve_at[next_curve] == t) {
        const auto [mean, completed] = greedy_mean();
        outcome.curve.push_back({t, mean, completed});
      }
      ++next_curve;
    }
    // Once every criterion held, a run kept going for its curve evaluates nothing more.
    if (t == next_eval && done()) {
      next_eval = 0;
    }
    if (t == next_eval) {
      ++outcome.evaluations;
      // One greedy pass judges every budget still open: it stops once the largest of them is
      // spent (a criterion that held records nothing more, so its budget needs no steps).
      std::int64_t most = -1;
      most = tour.met() ? most : std::max(most, budget);
      most = nn.met() ? most : std::max(most, nn_budget);
      most = own_budget < 0 || own.met() ? most : std::max(most, own_budget);
      Rng ties(setup.seed, tie_stream);
      std::int64_t left = most;
      for (const Cell& start : most < 0 ? std::span<const Cell>() : std::span<const Cell>(starts)) {
        const std::int32_t steps = policy_steps(agent, eval_grid, start, left, ties);
        if (steps < 0) {
          left = -1;
          break;
        }
        left -= steps;
      }
      const std::int64_t used = left < 0 ? most + 1 : most - left;
      tour.record(t, used <= budget);
      nn.record(t, used <= nn_budget);
      if (own_budget >= 0) {
        own.record(t, used <= own_budget);
      }
      if (setup.online && !online.met()) {
        Rng draws(setup.seed, online_stream);
        std::int64_t online_left = budget;
        for (const Cell& start : starts) {
          const std::int32_t steps =
              policy_steps(agent, eval_grid, start, online_left, draws, epsilon);
          if (steps < 0) {
            online_left = -1;
            break;
          }
          online_left -= steps;
        }
        online.record(t, online_left >= 0);
      }
      const std::uint64_t grown =
          std::uint64_t(double(t) * setup.eval_growth) / setup.eval_every * setup.eval_every;
      next_eval = t + std::max(setup.eval_every, grown);
    }
  }
  outcome.trained = t;
  outcome.status = tour.met() ? "reached" : "censored";
  outcome.steps = tour.met() ? tour.time() : setup.cap;
  outcome.first_pass = tour.first_pass();
  outcome.nn_status = nn.met() ? "reached" : "censored";
  outcome.nn_steps = nn.met() ? nn.time() : setup.cap;
  if (own_budget >= 0) {
    outcome.own_status = own.met() ? "reached" : "censored";
    outcome.own_steps = own.met() ? own.time() : setup.cap;
  }
  if (setup.online) {
    outcome.online_status = online.met() ? "reached" : "censored";
    outcome.online_steps = online.met() ? online.time() : setup.cap;
  }

  std::tie(outcome.final_mean, outcome.final_completed) = greedy_mean();
  return outcome;
}

// The modular agents of Figure 1 by N: the generated ones (grid_generated.cpp.in, one per
// compiled N) and the dynamic one for any N (grid_dynamic.cpp).
GridOutcome train_generated_grid(std::int32_t goals, const GridSetup& setup, AgentConfig config);
bool has_generated_grid(std::int32_t goals);
GridOutcome train_dynamic_grid(const GridSetup& setup, AgentConfig config);

}  // namespace rewardc::experiments
