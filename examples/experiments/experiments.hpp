// The three experiments of docs/experiments.md, each a sweep over (configuration, seed) that
// writes one result file per run and, once all are there, its CSVs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <rewardc/agent_config.hpp>

#include "sweep.hpp"

namespace rewardc::experiments {

// The learning settings every agent of every experiment shares (docs/experiments.md).
AgentConfig base_config(const SweepOptions& options, std::uint64_t seed, std::uint64_t stream);

// One of the agents an experiment compares, by the name its results carry.
struct AgentKind {
  std::string name;
  bool monolithic = false;
  ArbiterKind arbiter = ArbiterKind::nearest_neighbor;
  LearnerKind learner = LearnerKind::q_learning;
  bool merging = false;  // module merging, as `rewardc run --merge auto` (docs/merging.md)
};

struct Figure1Options {
  SweepOptions sweep;
  std::vector<std::int32_t> goals = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 20, 30, 40, 50};
  std::vector<std::string> agents = {"mono_q",   "nn_q",  "gm_q", "nn_sarsa",
                                     "gm_sarsa", "nn_gg", "gm_gg"};
  std::int32_t mono_max_goals = 50;     // beyond, the monolithic agent is not run at all
  std::uint64_t cap = 2'000'000;        // modular agents' step cap
  std::uint64_t mono_cap = 50'000'000;  // the monolithic agent's
  std::int32_t eval_starts = 20;
  std::string implementation = "auto";  // auto | generated | dynamic (modular agents)
  std::int32_t hold = 3;                // consecutive passing evaluations (the pass must hold)
  bool online = false;                  // also the criterion with the epsilon-greedy policy
  // --grid: choose each agent's alpha and epsilon on the selection seeds first (the sweep
  // figure1_grid), then run the figure's seeds at each agent's best setting.
  bool grid = false;
  std::vector<double> grid_alphas = {0.1, 0.5, 1};
  std::vector<double> grid_epsilons = {0.05, 0.1, 0.3};
  std::vector<std::int32_t> selection_goals = {3, 10, 40};
  std::int32_t selection_seeds = 10;  // seeds figure1_selection_seed_base + 1 .. + selection_seeds
};
// The selection seeds start above every plotted seed a sweep may use (--seeds is at most
// 100,000), so no layout is both used to choose a setting and plotted.
inline constexpr std::uint64_t figure1_selection_seed_base = 1'000'000;
void figure1(const Figure1Options& options);

struct Figure3Options {
  SweepOptions sweep = {.seeds = 20};
  std::uint64_t steps = 200'000;
  std::uint64_t points = 100;  // of each learning curve, evenly over the steps
  // Besides: horizon_points points evenly up to horizon (the paper's axis, about 2,500 steps);
  // 0: none.
  std::uint64_t horizon = 2'500;
  std::uint64_t horizon_points = 50;
  std::string rules = "both";  // passing | literal | both (docs/environments.md)
  // auto: each arbiter also with merging (docs/merging.md), as "ARBITER+merging" curves.
  std::string merge = "off";
};
void figure3(const Figure3Options& options);

struct FruitOptions {
  SweepOptions sweep;
  std::uint64_t episodes = 5000;
  std::uint64_t eval_every = 250;  // training episodes between greedy evaluations
  std::int32_t eval_episodes = 50;
  // auto: each arbiter with Q-learning also with merging, the agents ARBITER_q+merging.
  std::string merge = "off";
};
void fruit(const FruitOptions& options);

// Fruit collection under Hybrid Reward Architecture's protocol, every agent at its best
// setting of a grid chosen on separate selection seeds (docs/experiments.md).
struct FruitHraOptions {
  SweepOptions sweep = [] {
    SweepOptions s;
    s.seeds = 20;
    s.gamma = 0.99;  // HRA's
    return s;
  }();
  std::uint64_t episodes = 200;      // training episodes
  std::int32_t eval_episodes = 5;    // greedy episodes per evaluation, before each and after
  std::int32_t last = 10;            // evaluations averaged for a run's result
  std::int32_t fruits = 5;           // fruits placed per episode
  std::int32_t step_cap = 300;       // episode length
  std::int32_t selection_seeds = 5;  // seeds the best setting is chosen on
  std::vector<double> alphas = {0.1, 0.5, 1};
  std::vector<double> epsilons = {0.05, 0.1, 0.3, 1};
  // The reported runs' training layouts: hra, the resets of HRA's own stream between its
  // evaluations, the same on every seed (as HRA's code trains); seeded, drawn per seed.
  std::string training = "hra";
  // Fresh layouts from HRA's generator (seeded fruit_hra_fresh_seed), every agent and seed
  // evaluated on them once after training; 0: none.
  std::int32_t fresh_layouts = 500;
};
void fruit_hra(const FruitHraOptions& options);

// The approximate decomposition (docs/approximate.md): equation 6's grid world to Figure 1's
// criterion, and SID with one coupled term by the spec's reward (docs/experiments.md).
struct ApproximateOptions {
  // The grid world's learning settings: nearest neighbor with Q-learning's best in Figure 1's
  // grid (alpha 1, epsilon 0.3), shared by every grid agent.
  SweepOptions sweep = [] {
    SweepOptions s;
    s.alpha = 1;
    s.epsilon = 0.3;
    return s;
  }();
  std::string part = "both";  // grid | sid | both
  std::int32_t goals = 10;
  std::uint64_t cap = 2'000'000;  // the grid's step budget, the same for every agent
  std::int32_t curve_points = 30;
  std::int32_t eval_starts = 20;
  std::int32_t hold = 3;
  std::uint64_t sid_steps = 2'000'000;
  std::uint64_t sid_points = 100;
  double sid_alpha = 0.5;  // Figure 3's settings
  double sid_epsilon = 0.1;
};
void approximate(const ApproximateOptions& options);

}  // namespace rewardc::experiments
