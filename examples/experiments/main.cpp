// rewardc_experiments: the paper's experiments (docs/experiments.md) as subcommands figure1,
// figure3 and fruit; each writes one result file per run and then its CSVs into --out.
#include <chrono>
#include <cstdio>
#include <exception>
#include <string>

#include <CLI/CLI.hpp>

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

void add_sweep_options(CLI::App* command, SweepOptions& sweep, std::string& shard) {
  command->add_option("--seeds", sweep.seeds, "Seeds per configuration: 1 .. N")
      ->capture_default_str()
      ->check(CLI::Range(1, 100000));
  command->add_option("--out", sweep.out, "Output directory: runs/ and the CSVs")
      ->capture_default_str();
  command->add_option("--jobs", sweep.jobs, "Threads (results are the same for any number)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  command->add_option("--shard", shard,
                      "K/N: run only the runs whose index i has i % N == K (0 <= K < N)");
  command->add_flag("!--no-progress", sweep.progress, "No progress line on a terminal");
  command->add_option("--alpha", sweep.alpha, "Step size of every learner")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  command->add_option("--gamma", sweep.gamma, "Discount of every learner")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
  command->add_option("--epsilon", sweep.epsilon, "Exploration: epsilon-greedy, constant")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0));
}

}  // namespace

int main(int argc, char** argv) {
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
  f1_command->add_option("--goals", f1.goals, "Numbers of goals")->capture_default_str();
  f1_command
      ->add_option("--agents", f1.agents, "Agents: mono_q nn_q gm_q nn_sarsa gm_sarsa nn_gg gm_gg")
      ->capture_default_str();
  f1_command
      ->add_option("--mono-max-goals", f1.mono_max_goals,
                   "The monolithic agent runs up to this many goals")
      ->capture_default_str();
  f1_command->add_option("--cap", f1.cap, "Training step cap of the modular agents")
      ->capture_default_str();
  f1_command->add_option("--mono-cap", f1.mono_cap, "Training step cap of the monolithic agent")
      ->capture_default_str();
  f1_command->add_option("--eval-starts", f1.eval_starts, "Fixed evaluation starts per run")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  f1_command
      ->add_option("--implementation", f1.implementation,
                   "Modular agents: auto (generated where compiled, else dynamic), "
                   "generated or dynamic")
      ->capture_default_str();

  Figure3Options f3;
  std::string f3_shard;
  CLI::App* f3_command = app.add_subcommand(
      "figure3", "Figure 3: SID, nearest neighbor against greatest mass (obstacles; lights)");
  add_sweep_options(f3_command, f3.sweep, f3_shard);
  f3_command->add_option("--steps", f3.steps, "Training steps per run")->capture_default_str();
  f3_command->add_option("--points", f3.points, "Points of each learning curve")
      ->capture_default_str();

  FruitOptions fr;
  std::string fr_shard;
  CLI::App* fr_command = app.add_subcommand(
      "fruit", "Fruit collection mini: fruits eaten per episode against training episodes");
  add_sweep_options(fr_command, fr.sweep, fr_shard);
  fr_command->add_option("--episodes", fr.episodes, "Training episodes per run")
      ->capture_default_str();
  fr_command->add_option("--eval-every", fr.eval_every, "Training episodes between evaluations")
      ->capture_default_str();
  fr_command->add_option("--eval-episodes", fr.eval_episodes, "Greedy episodes per evaluation")
      ->capture_default_str();

  CLI11_PARSE(app, argc, argv);

  const auto start = std::chrono::steady_clock::now();
  try {
    if (f1_command->parsed()) {
      if (!f1_shard.empty()) {
        parse_shard(f1_shard, f1.sweep);
      }
      figure1(f1);
    } else if (f3_command->parsed()) {
      if (!f3_shard.empty()) {
        parse_shard(f3_shard, f3.sweep);
      }
      figure3(f3);
    } else {
      if (!fr_shard.empty()) {
        parse_shard(fr_shard, fr.sweep);
      }
      fruit(fr);
    }
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "rewardc_experiments: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rewardc_experiments: error: %s\n", e.what());
    return 1;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "rewardc_experiments: %.1f s\n", seconds);
  return 0;
}
