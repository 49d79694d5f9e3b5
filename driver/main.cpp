// The `rewardc` command: parses arguments and hands them to a subcommand.
#include <cstdint>
#include <limits>
#include <optional>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "command_line/command_line.hpp"
#include "driver/commands.hpp"
#include "driver/explain_command.hpp"
#include "driver/run_command.hpp"
#include "driver/spec_input.hpp"

namespace {

std::vector<rewardc::analyzer::ConstOverride> parse_defines(const std::vector<std::string>& texts) {
  std::vector<rewardc::analyzer::ConstOverride> result;
  for (const std::string& text : texts) {
    result.push_back(rewardc::driver::parse_define(text));
  }
  return result;
}

// --approximate and --fit-weight, the same on analyze, compile, run and explain.
void add_approximation_options(CLI::App& command, rewardc::driver::AnalysisOptions& analysis) {
  command.add_flag("--approximate", analysis.approximate,
                   "Split groups that are not independent into fitted parts (approximate, never "
                   "proved; docs/approximate.md)");
  command.add_option("--fit-weight", analysis.fit_weights,
                     "With --approximate: weigh the fit by W in the states matching "
                     "W:NAME=VALUE[,NAME=VALUE...] (repeatable)");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rewardc::driver;
  using namespace rewardc::command_line;
  CLI::App app{"rewardc: compiles reinforcement-learning reward specs (.rwd) into modular agents"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rewardc 0.1.0");
  // docs/cli.md lists every integer option with its range.
  const IntegerRange seeds{};  // any 64-bit value
  const IntegerRange max_states{.low = 1, .powers_of_two = true};

  std::vector<std::string> defines;
  CheckOptions check;
  CLI::App* check_command =
      app.add_subcommand("check", "Parse and check a spec; print a one-line summary");
  check_command->add_option("spec", check.spec, "The spec file, or - for stdin")->required();
  check_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");

  EvalOptions eval;
  CLI::App* eval_command = app.add_subcommand(
      "eval", "Evaluate the reward on one observation (unset sensors take their lowest value)");
  eval_command->add_option("spec", eval.spec, "The spec file, or - for stdin")->required();
  eval_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  eval_command->add_option("--set", eval.assignments,
                           "Set a sensor: NAME=VALUE, 'NAME[i]=VALUE'; an array name sets all "
                           "of its elements");
  eval_command->add_option("--prev", eval.previous,
                           "Set a sensor of the observation before the transition, which prev "
                           "and became read: NAME=VALUE (default: the --set observation itself)");
  eval_command->add_option("--action", eval.action, "The action just taken (default: the first)");
  add_choice_option(*eval_command, "--format", eval.format, {"text", "json"}, "Output format");

  AnalyzeOptions analyze;
  CLI::App* analyze_command = app.add_subcommand(
      "analyze", "Decompose the reward into independent modules and report the decomposition");
  analyze_command->add_option("spec", analyze.spec, "The spec file, or - for stdin")->required();
  analyze_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  add_choice_option(*analyze_command, "--format", analyze.format, {"text", "json", "dot"},
                    "Report format");
  analyze_command->add_option("-o,--output", analyze.output,
                              "Write the report to FILE (default: stdout)");
  add_choice_option(*analyze_command, "--arbiter", analyze.analysis.arbiter, rewardc::arbiter_names,
                    "Override the recommended arbiter");
  add_integer_option(*analyze_command, "--max-states", analyze.analysis.max_states, max_states,
                     "Largest module state count allowed (default 2^24)");
  add_integer_option(*analyze_command, "--seed", analyze.analysis.seed, seeds,
                     "Seed of the randomized separability tests and verification (default 0)");
  add_approximation_options(*analyze_command, analyze.analysis);

  RunOptions run;
  CLI::App* run_command = app.add_subcommand(
      "run", "Train the spec's modular agent on a built-in environment; print a learning summary");
  run_command->add_option("spec", run.spec, "The spec file, or - for stdin")->required();
  run_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  run_command->add_option("--env", run.env, "The environment: gridworld, sid, fruit, taxi or key_door")->required();
  add_integer_option(*run_command, "--steps", run.steps, {.low = 1, .high = max_steps},
                     "Training steps, at most 10^9 (default 100000)");
  AgentSettings& agent = run.agent;
  add_choice_option(*run_command, "--arbiter", agent.arbiter, rewardc::arbiter_names,
                    "nearest_neighbor, greatest_mass or min_worst_loss (default: the "
                    "recommended one)")
      ->type_name("TEXT");
  add_choice_option(*run_command, "--learner", agent.learner.kind, rewardc::learner_names,
                    "q, sarsa, global_greedy or mean (default q)")
      ->type_name("TEXT");
  run_command
      ->add_option_function<std::string>(
          "--alpha",
          [&agent](const std::string& text) {
            if (!parse_step_size(text, agent.learner)) {
              throw UsageError{fmt::format("--alpha {}: expected {}", text,
                                           expected_range(rewardc::Setting::alpha))};
            }
          },
          "Step size in (0, 1], or 1/n (default 0.1)")
      ->type_name("TEXT");
  add_real_option(*run_command, "--gamma", agent.learner.gamma, {0, 1},
                  "Discount in [0, 1] (default 0.9)");
  add_real_option(*run_command, "--epsilon", agent.epsilon, {0, 1},
                  "Exploration rate in [0, 1] (default 0.1)");
  add_integer_option(*run_command, "--seed", agent.seed, seeds,
                     "Seed of the environment and the agent (default 0)");
  run_command->add_option("--world", run.world,
                          "fixed: every episode in the world of --seed; random: a new one each "
                          "(default: fixed for gridworld, else random)");
  add_integer_option(*run_command, "--step-cap", run.step_cap,
                     {.low = 0, .high = std::numeric_limits<std::int32_t>::max()},
                     "Episode length cap; 0: the environment's (default)");
  add_integer_option(*run_command, "--eval-episodes", run.eval_episodes,
                     {.low = 0, .high = 1'000'000},
                     "Greedy episodes before and after training (default 10)");
  add_integer_option(*run_command, "--max-states", agent.analysis.max_states, max_states,
                     "Largest module state count allowed (default 2^24)");
  add_approximation_options(*run_command, agent.analysis);
  run_command->add_option("--save", run.save, "Write a checkpoint to FILE at the end");
  run_command->add_option("--load", run.load, "Continue from the checkpoint in FILE");
  run_command->add_option("--format", run.format, "Summary format: text or json");
  run_command->add_option("-o,--output", run.output, "Write the summary to FILE (default: stdout)");
  run_command->add_flag("!--no-progress", run.progress, "No progress line on a terminal");
  run_command->add_flag(
      "--arbitration-stats", agent.arbitration_stats,
      "Measure where the arbiter fails: arbitration loss and reward surprises (docs/merging.md)");
  add_real_option(
      *run_command, "--relevance", agent.relevance, {0, 1},
      "With --arbitration-stats or --merge: a module takes part where a value reaches this "
      "fraction of its value scale, in [0, 1] (default 0.05)");
  add_real_option(
      *run_command, "--loss-threshold", agent.loss_threshold, {0, 1},
      "With --arbitration-stats or --merge: a step's loss counts above this many module value "
      "scales, in [0, 1] (default 0.1)");
  add_real_option(*run_command, "--surprise-threshold", agent.surprise_threshold, {0, 1},
                  "With --arbitration-stats or --merge: a penalty is a reward below minus "
                  "this fraction of "
                  "the reward's scale, in [0, 1] (default 0.1)");
  add_integer_option(
      *run_command, "--warmup", agent.warmup, {.low = 0, .high = max_steps},
      "With --arbitration-stats or --merge: agent steps before anything is counted, at most "
      "10^9 (default 10000)");

  add_choice_option(*run_command, "--merge", agent.merge, merge_mode_names,
                    "off; auto: merge modules where detection finds the arbiter failing, "
                    "growing each merged module along the way it leads; detected: only where "
                    "detection judged (docs/merging.md; default off)");
  add_integer_option(*run_command, "--max-merged-states", agent.max_merged_states,
                     {.low = 1, .high = 4'000'000'000},
                     "With --merge: the merged modules' states in all, at most 4 x 10^9 "
                     "(default 1000000)");
  run_command->add_flag("--relabel", agent.relabel,
                        "Each module that can relabel its static sensor also learns from every "
                        "transition as if that sensor had each of its other values (Hybrid "
                        "Reward Architecture's heads; with --learner q or mean; docs/run.md)");
  add_integer_option(*run_command, "--replay", agent.replay, {.low = 0, .high = 100},
                     "Learn each episode again N times when it ends, each pass from its last "
                     "update to its first, at most 100 (with --learner q or mean, not with "
                     "--merge or --arbitration-stats; docs/run.md; default 0)");
  run_command->add_flag("--preactivate", agent.preactivate,
                        "With --approximate and --merge: start with the residual pairs' merged "
                        "modules active where the residual is not zero (docs/merging.md)");

  ExplainOptions explain;
  CLI::App* explain_command = app.add_subcommand(
      "explain",
      "Show one state of a trained agent: each module's vote and Q-values, the arbiter's "
      "combination and its greedy action");
  explain_command->add_option("spec", explain.spec, "The spec file, or - for stdin")->required();
  explain_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  explain_command
      ->add_option("--load", explain.load, "The checkpoint to explain (rewardc run --save)")
      ->required();
  explain_command->add_option("--set", explain.assignments,
                              "A sensor's value in the state: NAME=VALUE, 'NAME[i]=VALUE'; an "
                              "array name sets all of its elements; every sensor needs one");
  add_choice_option(*explain_command, "--arbiter", explain.arbiter, rewardc::arbiter_names,
                    "The arbiter to combine the modules with (default: the recommended one)");
  add_integer_option(*explain_command, "--max-states", explain.analysis.max_states, max_states,
                     "Largest module state count allowed (default 2^24)");
  add_approximation_options(*explain_command, explain.analysis);
  add_choice_option(*explain_command, "--format", explain.format, {"text", "json"},
                    "Output format");

  CompileOptions compile;
  CLI::App* compile_command = app.add_subcommand(
      "compile", "Generate the C++ header of a modular agent with the decomposition built in");
  compile_command->add_option("spec", compile.spec, "The spec file, or - for stdin")->required();
  compile_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  compile_command->add_option("-o,--output", compile.output, "The header to write, or - for stdout")
      ->required();
  compile_command->add_option("--namespace", compile.name_space,
                              "C++ namespace of the header (default: the task's name)");
  add_choice_option(*compile_command, "--arbiter", compile.analysis.arbiter, rewardc::arbiter_names,
                    "The default configuration's arbiter (default: the recommended)");
  add_choice_option(*compile_command, "--learner", compile.learner, rewardc::learner_names,
                    "The default configuration's learner (default: q)");
  compile_command->add_flag("--relabel", compile.relabel,
                            "The default configuration relabels (rewardc run --relabel; with "
                            "--learner q or mean)");
  add_integer_option(*compile_command, "--replay", compile.replay, {.low = 0, .high = 100},
                     "The default configuration replays each episode N times when it ends "
                     "(rewardc run --replay; with --learner q or mean; default 0)");
  add_integer_option(*compile_command, "--max-states", compile.analysis.max_states, max_states,
                     "Largest module state count allowed (default 2^24)");
  add_integer_option(
      *compile_command, "--seed", compile.analysis.seed, seeds,
      "Seed of the analysis's randomized tests and of the fit's samples (default 0)");
  add_approximation_options(*compile_command, compile.analysis);

  if (std::optional<int> status = parse_command_line(app, argc, argv, "rewardc")) {
    return *status;
  }

  try {
    if (check_command->parsed()) {
      check.defines = parse_defines(defines);
      return run_check(check);
    }
    if (compile_command->parsed()) {
      compile.defines = parse_defines(defines);
      return run_compile(compile);
    }
    if (analyze_command->parsed()) {
      analyze.defines = parse_defines(defines);
      return run_analyze(analyze);
    }
    if (explain_command->parsed()) {
      explain.defines = parse_defines(defines);
      return run_explain(explain);
    }
    if (run_command->parsed()) {
      run.defines = parse_defines(defines);
      return run_run(run);
    }
    eval.defines = parse_defines(defines);
    return run_eval(eval);
  } catch (const UsageError& e) {
    print_usage_error("rewardc", e.message);
    return exit_usage_error;
  }
}
