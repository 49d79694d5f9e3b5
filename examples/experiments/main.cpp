// rewardc_experiments: the paper's experiments (docs/experiments.md) as subcommands figure1,
// figure3, fruit, fruit-hra and approximate; each writes one result file per run and then its CSVs
// into --out.
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>

#include <optional>
#include <type_traits>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "command_line/command_line.hpp"
#include "command_line/usage_error.hpp"
#include "experiments.hpp"

namespace rewardc::experiments {

AgentConfig base_config(const SweepOptions& options, std::uint64_t seed, std::uint64_t stream) {
  AgentConfig config;
  config.learner.gamma = options.gamma;
  config.learner.step_size = StepSizeKind::constant;
  config.learner.alpha = options.alpha;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(options.epsilon));
  config.initial_q = 0.0f;
  config.seed = seed;
  config.stream = stream;
  return config;
}

}  // namespace rewardc::experiments

namespace {

using namespace rewardc::experiments;
using rewardc::command_line::add_integer_option;
using rewardc::command_line::add_real_option;
using rewardc::command_line::IntegerRange;

// A count option of docs/experiments.md, its default shown by --help.
template <class T>
void add_count(CLI::App* command, const std::string& name, T& target, IntegerRange range,
               const std::string& description) {
  if constexpr (std::is_integral_v<T>) {
    add_integer_option(*command, name, target, range, description)
        ->default_str(std::to_string(target));
  } else {
    add_integer_option(*command, name, target, range, description)
        ->default_str(fmt::format("[{}]", fmt::join(target, ",")));
  }
}

// `learning`: the --alpha and --epsilon every agent shares (fruit-hra tunes them instead).
void add_sweep_options(CLI::App* command, SweepOptions& sweep, std::string& shard,
                       bool learning = true) {
  add_count(command, "--seeds", sweep.seeds, {1, 100'000}, "Seeds per configuration: 1 .. N");
  command->add_option("--out", sweep.out, "Output directory: runs/ and the CSVs")
      ->capture_default_str();
  add_count(command, "--jobs", sweep.jobs, {1, 1024},
            "Threads (results are the same for any number)");
  command->add_option("--shard", shard,
                      "K/N: run only the runs whose index i has i % N == K (0 <= K < N)");
  command->add_flag("!--no-progress", sweep.progress, "No progress line on a terminal");
  add_real_option(*command, "--gamma", sweep.gamma, {0, 1}, "Discount of every learner")
      ->default_str(exact(sweep.gamma));
  if (learning) {
    add_real_option(*command, "--alpha", sweep.alpha, {0, 1}, "Step size of every learner")
        ->default_str(exact(sweep.alpha));
    add_real_option(*command, "--epsilon", sweep.epsilon, {0, 1},
                    "Exploration: epsilon-greedy, constant")
        ->default_str(exact(sweep.epsilon));
  }
}

}  // namespace

int main(int argc, char** argv) {
  using rewardc::command_line::max_steps;
  CLI::App app{
      "The paper's experiments with rewardc-generated agents (docs/experiments.md). Each run "
      "writes OUT/runs/<experiment>/<run>.csv atomically; finished runs are skipped, so a "
      "killed sweep resumes, and --shard splits one across machines. The CSVs are written by "
      "the command that finds every run done."};
  app.require_subcommand(1);

  Figure1Options f1;
  std::string f1_shard;
  CLI::App* f1_command = app.add_subcommand(
      "figure1", "Figure 1: training steps to the criterion against the number of goals");
  add_sweep_options(f1_command, f1.sweep, f1_shard);
  add_count(f1_command, "--goals", f1.goals, {1, 399}, "Numbers of goals");
  f1_command
      ->add_option("--agents", f1.agents, "Agents: mono_q nn_q gm_q nn_sarsa gm_sarsa nn_gg gm_gg")
      ->capture_default_str();
  add_count(f1_command, "--mono-max-goals", f1.mono_max_goals, {0, 399},
            "The monolithic agent runs up to this many goals");
  add_count(f1_command, "--cap", f1.cap, {1, max_steps}, "Training step cap of the modular agents");
  add_count(f1_command, "--mono-cap", f1.mono_cap, {1, max_steps},
            "Training step cap of the monolithic agent");
  add_count(f1_command, "--eval-starts", f1.eval_starts, {1, 10'000},
            "Fixed evaluation starts per run");
  rewardc::command_line::add_choice_option(*f1_command, "--implementation", f1.implementation,
                                           {"auto", "generated", "dynamic"},
                                           "Modular agents: auto (generated where compiled, else "
                                           "dynamic), generated or dynamic")
      ->default_str(f1.implementation);
  add_count(f1_command, "--hold", f1.hold, {1, 1000},
            "Consecutive passing evaluations that meet the criterion (the pass must hold)");
  f1_command->add_flag("--online", f1.online,
                       "Also the criterion with the epsilon-greedy policy (the online reading)");
  f1_command->add_flag("--grid", f1.grid,
                       "Choose each agent's alpha and epsilon on the selection seeds over the "
                       "grid, then run the figure at each agent's best");
  rewardc::command_line::add_real_list_option(*f1_command, "--grid-alphas", f1.grid_alphas, {0, 1},
                                              "--grid: step sizes")
      ->default_str(fmt::format("[{}]", fmt::join(f1.grid_alphas, ",")));
  rewardc::command_line::add_real_list_option(*f1_command, "--grid-epsilons", f1.grid_epsilons,
                                              {0, 1}, "--grid: exploration rates")
      ->default_str(fmt::format("[{}]", fmt::join(f1.grid_epsilons, ",")));
  add_count(f1_command, "--selection-goals", f1.selection_goals, {1, 399},
            "--grid: numbers of goals the settings are chosen on");
  add_count(f1_command, "--selection-seeds", f1.selection_seeds, {1, 100'000},
            "--grid: selection seeds (1000001 .., apart from the plotted seeds)");

  Figure3Options f3;
  std::string f3_shard;
  CLI::App* f3_command = app.add_subcommand(
      "figure3", "Figure 3: SID, nearest neighbor against greatest mass (obstacles; lights)");
  add_sweep_options(f3_command, f3.sweep, f3_shard);
  add_count(f3_command, "--steps", f3.steps, {1, max_steps}, "Training steps per run");
  add_count(f3_command, "--points", f3.points, {1, 100'000}, "Points of each learning curve");
  add_count(f3_command, "--horizon", f3.horizon, {1, max_steps},
            "The paper's horizon: the early steps with points of their own");
  add_count(f3_command, "--horizon-points", f3.horizon_points, {0, 100'000},
            "Points up to --horizon, besides --points (0: none)");
  rewardc::command_line::add_choice_option(
      *f3_command, "--rules", f3.rules, {"passing", "literal", "both"},
      "SID's rules: passing (examples/sid_passing.rwd), literal (the paper's reward, "
      "examples/sid.rwd) or both (default both)");
  rewardc::command_line::add_choice_option(
      *f3_command, "--merge", f3.merge, {"off", "auto"},
      "auto: each arbiter also with module merging, the curves ARBITER+merging (default off)");

  FruitOptions fr;
  std::string fr_shard;
  CLI::App* fr_command = app.add_subcommand(
      "fruit", "Fruit collection mini: fruits eaten per episode against training episodes");
  add_sweep_options(fr_command, fr.sweep, fr_shard);
  add_count(fr_command, "--episodes", fr.episodes, {1, 1'000'000}, "Training episodes per run");
  add_count(fr_command, "--eval-every", fr.eval_every, {1, 1'000'000},
            "Training episodes between evaluations");
  rewardc::command_line::add_choice_option(
      *fr_command, "--merge", fr.merge, {"off", "auto"},
      "auto: each arbiter with Q-learning also with module merging, the agents "
      "ARBITER_q+merging (default off)");
  add_count(fr_command, "--eval-episodes", fr.eval_episodes, {1, 1'000'000},
            "Greedy episodes per evaluation");

  FruitHraOptions hra;
  std::string hra_shard;
  CLI::App* hra_command = app.add_subcommand(
      "fruit-hra",
      "Fruit collection under HRA's protocol: each agent tuned on selection seeds, then steps "
      "per greedy episode against the optimal tour");
  add_sweep_options(hra_command, hra.sweep, hra_shard, false);
  add_count(hra_command, "--episodes", hra.episodes, {1, 1'000'000}, "Training episodes per run");
  add_count(hra_command, "--eval-episodes", hra.eval_episodes, {1, 1'000'000},
            "Greedy episodes per evaluation (before each training episode and after the last)");
  add_count(hra_command, "--last", hra.last, {1, 1'000'000},
            "Evaluations averaged for a run's result");
  add_count(hra_command, "--fruits", hra.fruits, {1, 10}, "Fruits placed per episode");
  add_count(hra_command, "--step-cap", hra.step_cap, {1, 1'000'000}, "Episode length cap");
  rewardc::command_line::add_choice_option(
      *hra_command, "--training", hra.training, {"hra", "seeded"},
      "The reported runs' training layouts: hra (HRA's own stream, the same on every seed) or "
      "seeded (drawn per seed); default hra")
      ->default_str(hra.training);
  add_count(hra_command, "--fresh-layouts", hra.fresh_layouts, {0, 100'000},
            "Fresh layouts every agent and seed is evaluated on after training (0: none)");
  add_count(hra_command, "--selection-seeds", hra.selection_seeds, {1, 100'000},
            "Seeds each agent's best setting is chosen on (100001 ..)");
  rewardc::command_line::add_real_list_option(*hra_command, "--alphas", hra.alphas, {0, 1},
                                              "Step sizes of the grid, in (0, 1]")
      ->default_str(fmt::format("[{}]", fmt::join(hra.alphas, ",")));
  rewardc::command_line::add_real_list_option(*hra_command, "--epsilons", hra.epsilons, {0, 1},
                                              "Exploration rates of the grid")
      ->default_str(fmt::format("[{}]", fmt::join(hra.epsilons, ",")));
  ApproximateOptions ap;
  std::string ap_shard;
  CLI::App* ap_command = app.add_subcommand(
      "approximate",
      "The approximate decomposition: equation 6's grid world to Figure 1's criterion (exact, "
      "approximate, approximate + merging, beside equation 7), and SID with one coupled term");
  add_sweep_options(ap_command, ap.sweep, ap_shard);
  rewardc::command_line::add_choice_option(*ap_command, "--part", ap.part, {"grid", "sid", "both"},
                                           "Which experiment: grid, sid or both (default both)")
      ->default_str(ap.part);
  add_count(ap_command, "--goals", ap.goals, {1, 20}, "The grid world's number of goals");
  add_count(ap_command, "--cap", ap.cap, {1, max_steps},
            "The grid world's training steps, the same for every agent");
  add_count(ap_command, "--curve-points", ap.curve_points, {1, 1000},
            "Points of each grid learning curve, log-spaced up to --cap");
  add_count(ap_command, "--eval-starts", ap.eval_starts, {1, 10'000},
            "Fixed evaluation starts per grid run");
  add_count(ap_command, "--hold", ap.hold, {1, 1000},
            "Consecutive passing evaluations that meet the criterion");
  add_count(ap_command, "--sid-steps", ap.sid_steps, {10, max_steps}, "SID's training steps");
  add_count(ap_command, "--sid-points", ap.sid_points, {1, 100'000},
            "Points of each SID learning curve");
  add_real_option(*ap_command, "--sid-alpha", ap.sid_alpha, {0, 1}, "SID's step size")
      ->default_str(exact(ap.sid_alpha));
  add_real_option(*ap_command, "--sid-epsilon", ap.sid_epsilon, {0, 1}, "SID's exploration")
      ->default_str(exact(ap.sid_epsilon));
  if (std::optional<int> status =
          rewardc::command_line::parse_command_line(app, argc, argv, "rewardc_experiments")) {
    return *status;
  }

  const auto start = std::chrono::steady_clock::now();
  try {
    // A shard narrows the sweep before the experiment runs; each command owns its options.
    const auto run = [](const std::string& shard, auto& options, auto experiment) {
      if (!shard.empty()) {
        parse_shard(shard, options.sweep);
      }
      experiment(options);
    };
    if (f1_command->parsed()) {
      run(f1_shard, f1, figure1);
    } else if (f3_command->parsed()) {
      run(f3_shard, f3, figure3);
    } else if (ap_command->parsed()) {
      run(ap_shard, ap, approximate);
    } else if (hra_command->parsed()) {
      run(hra_shard, hra, fruit_hra);
    } else {
      run(fr_shard, fr, fruit);
    }
  } catch (const std::invalid_argument& e) {
    rewardc::command_line::print_usage_error("rewardc_experiments", e.what());
    return rewardc::command_line::exit_usage_error;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rewardc_experiments: error: %s\n", e.what());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "rewardc_experiments: %.1f s\n", seconds);
  return 0;
}
