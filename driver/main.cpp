// The `rewardc` command: parses arguments and hands them to a subcommand.
#include <iostream>

#include <CLI/CLI.hpp>

#include "driver/commands.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  using namespace rewardc::driver;
  CLI::App app{"rewardc: compiles reinforcement-learning reward specs (.rwd) into modular agents"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "rewardc 0.1.0");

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
  eval_command->add_option("--action", eval.action, "The action just taken (default: the first)");
  eval_command->add_option("--format", eval.format, "Output format")
      ->check(CLI::IsMember({"text", "json"}));

  AnalyzeOptions analyze;
  CLI::App* analyze_command = app.add_subcommand(
      "analyze", "Decompose the reward into independent modules and report the decomposition");
  analyze_command->add_option("spec", analyze.spec, "The spec file, or - for stdin")->required();
  analyze_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  analyze_command->add_option("--format", analyze.format, "Report format")
      ->check(CLI::IsMember({"text", "json", "dot"}));
  analyze_command->add_option("-o,--output", analyze.output,
                              "Write the report to FILE (default: stdout)");
  analyze_command->add_option("--arbiter", analyze.arbiter, "Override the recommended arbiter")
      ->check(CLI::IsMember({"nearest_neighbor", "greatest_mass", "min_worst_loss"}));
  analyze_command->add_option("--max-states", analyze.max_states,
                              "Largest module state count allowed (default 2^24)");
  analyze_command->add_option("--seed", analyze.seed,
                              "Seed of the randomized separability tests and verification");

  RunOptions run;
  CLI::App* run_command = app.add_subcommand(
      "run", "Train the spec's modular agent on a built-in environment; print a learning summary");
  run_command->add_option("spec", run.spec, "The spec file, or - for stdin")->required();
  run_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  run_command->add_option("--env", run.env, "The environment: gridworld, sid or fruit")->required();
  run_command->add_option("--steps", run.steps, "Training steps (default 100000)");
  run_command->add_option("--arbiter", run.arbiter,
                          "nearest_neighbor, greatest_mass or min_worst_loss (default: the "
                          "recommended one)");
  run_command->add_option("--learner", run.learner, "q, sarsa or global_greedy (default q)");
  run_command->add_option("--alpha", run.alpha, "Step size in (0, 1], or 1/n (default 0.1)");
  run_command->add_option("--gamma", run.gamma, "Discount in [0, 1] (default 0.9)");
  run_command->add_option("--epsilon", run.epsilon, "Exploration rate in [0, 1] (default 0.1)");
  run_command->add_option("--seed", run.seed, "Seed of the environment and the agent (default 0)")
      ->check(CLI::NonNegativeNumber);
  run_command->add_option("--world", run.world,
                          "fixed: every episode in the world of --seed; random: a new one each "
                          "(default: fixed for gridworld, else random)");
  run_command->add_option("--step-cap", run.step_cap,
                          "Episode length cap (default: the environment's)");
  run_command->add_option("--eval-episodes", run.eval_episodes,
                          "Greedy episodes before and after training (default 10)");
  run_command->add_option("--max-states", run.max_states,
                          "Largest module state count allowed (default 2^24)");
  run_command->add_option("--save", run.save, "Write a checkpoint to FILE at the end");
  run_command->add_option("--load", run.load, "Continue from the checkpoint in FILE");
  run_command->add_option("--format", run.format, "Summary format: text or json");
  run_command->add_option("-o,--output", run.output, "Write the summary to FILE (default: stdout)");
  run_command->add_flag("!--no-progress", run.progress, "No progress line on a terminal");

  CompileOptions compile;
  CLI::App* compile_command = app.add_subcommand(
      "compile", "Generate the C++ header of a modular agent with the decomposition built in");
  compile_command->add_option("spec", compile.spec, "The spec file, or - for stdin")->required();
  compile_command->add_option("-D,--define", defines, "Override a const: -D NAME=VALUE");
  compile_command->add_option("-o,--output", compile.output, "The header to write, or - for stdout")
      ->required();
  compile_command->add_option("--namespace", compile.name_space,
                              "C++ namespace of the header (default: the task's name)");
  compile_command
      ->add_option("--arbiter", compile.arbiter,
                   "The default configuration's arbiter (default: the recommended)")
      ->check(CLI::IsMember({"nearest_neighbor", "greatest_mass", "min_worst_loss"}));
  compile_command
      ->add_option("--learner", compile.learner, "The default configuration's learner (default: q)")
      ->check(CLI::IsMember({"q", "sarsa", "global_greedy"}));
  compile_command->add_option("--max-states", compile.max_states,
                              "Largest module state count allowed (default 2^24)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // help goes to stdout with status 0
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return exit_usage_error;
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
    if (run_command->parsed()) {
      run.defines = parse_defines(defines);
      return run_run(run);
    }
    eval.defines = parse_defines(defines);
    return run_eval(eval);
  } catch (const UsageError& e) {
    std::cerr << "rewardc: error: " << e.message << "\n";
    return exit_usage_error;
  }
}
