// `rewardc run`: the orchestration of a run, from the spec and the checked options through the
// training loop and its checkpoints to the learning summary's document.
#include "driver/run_command.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "driver/output_file.hpp"
#include "driver/run_agent.hpp"
#include "driver/run_environment.hpp"
#include "driver/run_options.hpp"
#include "driver/run_preactivation.hpp"
#include "driver/run_progress.hpp"
#include "driver/run_summary.hpp"
#include "driver/run_training.hpp"
#include "driver/spec_input.hpp"
#include "grammar/diagnostics.hpp"
#include "rewardc/checkpoint.hpp"

namespace rewardc::driver {

using run_detail::achievement_groups;
using run_detail::AchievementGroup;
using run_detail::action_mismatch;
using run_detail::Agent;
using run_detail::build_agent;
using run_detail::build_environment;
using run_detail::BuiltEnvironment;
using run_detail::check_options;
using run_detail::EpisodeLog;
using run_detail::evaluate;
using run_detail::Json;
using run_detail::load_agent;
using run_detail::preactivate_agent;
using run_detail::Progress;
using run_detail::Seeding;
using run_detail::text_summary;
using run_detail::TrainingTail;

namespace {

// At most this many parts in the learning curve: tenths of the episodes.
constexpr std::int64_t curve_parts = 10;

// What the arbitration statistics measured (docs/merging.md, "Detection"); the means are null
// when no step was measured.
Json arbitration_json(const Agent& agent, const AgentConfig& config) {
  const ArbitrationStats& s = agent.arbitration_stats();
  const ArbitrationStatsConfig& c = config.arbitration;
  auto mean = [&](double sum) {
    return s.greedy_steps == 0 ? Json() : Json(sum / static_cast<double>(s.greedy_steps));
  };
  Json j;
  j["relevance"] = c.relevance;
  j["loss_threshold"] = c.loss_threshold;
  j["surprise_threshold"] = c.surprise_threshold;
  j["warmup"] = c.warmup;
  j["reward_scale"] = agent.reward_scale();
  Json scales = Json::array();
  for (const ModuleScale& m : agent.module_scales()) {
    scales.push_back(m.value);
  }
  j["value_scales"] = scales;
  j["steps"] = s.steps;
  j["greedy_steps"] = s.greedy_steps;
  j["losses_above_threshold"] = s.losses_above;
  j["losses_above_threshold_share"] = mean(static_cast<double>(s.losses_above));
  j["mean_loss"] = mean(s.relative_loss);
  j["mean_value_loss"] = mean(s.value_loss);
  j["mean_worst_module_loss"] = mean(s.worst_loss);
  j["penalties_possible"] = agent.penalties_possible();
  j["penalties"] = s.penalties;
  j["surprises"] = s.surprises;
  j["surprises_share"] = mean(static_cast<double>(s.surprises));
  return j;
}

// The merged modules (docs/merging.md): each one's constituents by name and module number, when
// it was created and by what, its marked states, and what the bound refused.
Json merging_json(Agent& agent, const AgentConfig& config,
                  const analyzer::Decomposition& decomposition, std::size_t loaded) {
  Json j;
  j["mode"] = config.merge.grow ? "auto" : "detected";
  j["max_merged_states"] = config.merge.max_merged_states;
  Json list = Json::array();
  std::uint64_t marks = 0;
  auto name_of = [&](std::uint32_t k) {
    const ModuleRef& ref = agent.module(k);
    const auto index = agent.modules().module_index(ref.group, ref.member);
    return decomposition.modules[static_cast<std::size_t>(index)].name;
  };
  for (const MergedModule& m : agent.merged_modules()) {
    Json e;
    e["modules"] = Json::array({m.first, m.second});
    e["names"] = Json::array({name_of(m.first), name_of(m.second)});
    e["created_step"] = m.created_step;
    // The first `loaded` came with the checkpoint; a step count cannot tell, since
    // pre-activation creates merged modules at the step the run starts from.
    e["created_before_this_run"] = list.size() < loaded;
    e["trigger"] = merge_trigger_name(m.trigger);
    e["discrepancy"] = m.discrepancy;
    e["active_states"] = m.marks;
    e["loss_marks"] = m.loss_marks;
    e["surprise_marks"] = m.surprise_marks;
    e["growth_marks"] = m.growth_marks;
    e["residual_marks"] = m.residual_marks;
    marks += m.marks;
    list.push_back(e);
  }
  j["merged"] = list;
  j["active_states"] = marks;
  j["table_bytes"] = agent.merged_table().bytes();
  j["refused_marks"] = agent.merge_stats().refused_marks;
  j["first_refused_step"] = agent.merge_stats().refused_marks == 0
                                ? Json()
                                : Json(agent.merge_stats().first_refused_step);
  j["merged_decision_steps"] = agent.merge_stats().decided_steps;
  return j;
}

// What an approximate agent's rewards cost against the spec's (null for the exact analysis):
// the summary never presents it as the proved decomposition.
Json approximation_json(const analyzer::Decomposition& d) {
  if (!d.approximation.enabled) {
    return Json();
  }
  Json a;
  std::int64_t applied = 0;
  std::int64_t fitted_modules = 0;
  double max_abs = 0;
  for (const analyzer::ApproximateSplit& split : d.approximation.splits) {
    if (!split.applied) {
      continue;
    }
    ++applied;
    for (const analyzer::FittedPart& part : split.parts) {
      fitted_modules += part.module >= 0 ? 1 : 0;
    }
    max_abs = std::max(max_abs, split.residual.max_abs);
  }
  a["splits_applied"] = applied;
  a["fitted_modules"] = fitted_modules;
  a["largest_residual"] = max_abs;
  return a;
}

// Ctrl-C during a run: the handler only records it; training stops between two steps, and the
// run saves and reports what it learned (docs/run.md, "Stopping a run").
volatile std::sig_atomic_t interrupt_requested = 0;

extern "C" void request_interrupt(int) {
  interrupt_requested = 1;
}

// Installs the handler for the run's lifetime and restores the previous one after, so that a
// second Ctrl-C while the summary is written still stops the process.
class InterruptGuard {
 public:
  InterruptGuard() {
    interrupt_requested = 0;
    struct sigaction action {};
    action.sa_handler = request_interrupt;
    sigemptyset(&action.sa_mask);
    installed_ = ::sigaction(SIGINT, &action, &previous_) == 0;
  }
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  ~InterruptGuard() { release(); }
  void release() {
    if (installed_) {
      ::sigaction(SIGINT, &previous_, nullptr);
      installed_ = false;
    }
  }
  static bool requested() { return interrupt_requested != 0; }

 private:
  struct sigaction previous_ {};
  bool installed_ = false;
};

}  // namespace

int run_run(const RunOptions& options) {
  InterruptGuard interrupt;
  const bool fixed_world = check_options(options);
  const AgentSettings& settings = options.agent;
  check_output_is_not_input(options.output, {options.spec, options.load});
  if (options.save == "-") {
    throw UsageError{
        "--save -: a checkpoint is binary and goes to a file, never to stdout; "
        "name a file"};
  }
  // --save may name the --load checkpoint: training continues and replaces it, atomically.
  check_output_is_not_input(options.save, {options.spec}, "--save");
  check_outputs_differ(options.save, "--save", options.output, "-o");
  std::optional<Analyzed> analyzed = analyze_spec(options.spec, options.defines, settings.analysis);
  if (!analyzed) {
    return exit_spec_error;
  }
  // The fitted model's reward is the spec's, so the spec reward the summary reports is the
  // real one also when the modules approximate it.
  const analyzer::Model& model = analyzed->agent_model();
  const analyzer::Decomposition* decomposition = &analyzed->decomposition;
  // A run that cannot write its results at the end should not start.
  for (const auto& [option, path] : {std::pair<std::string, std::string>{"--save", options.save},
                                     {"-o", options.output == "-" ? "" : options.output}}) {
    if (path.empty()) {
      continue;
    }
    if (const std::optional<std::string> why = write_refusal(path)) {
      print_error(fmt::format("{} {}: {}", option, path, *why));
      return exit_spec_error;
    }
  }

  std::optional<BuiltEnvironment> built;
  try {
    built.emplace(build_environment(options, model));
  } catch (const std::invalid_argument& e) {
    print_error(fmt::format("--env {}: {}", options.env, e.what()));
    return exit_spec_error;
  }
  AnyEnvironment& env = built->env;

  if (const std::optional<SettingError> error = check_settings(settings, *decomposition)) {
    print_error(setting_message(*error, settings, command_line_spelling));
    return exit_spec_error;
  }
  const AgentConfig config = agent_config(settings, decomposition->recommended);
  std::optional<Agent> agent =
      build_agent(model, *decomposition, env.layout(), config, options.spec, options.env);
  if (!agent) {
    return exit_spec_error;
  }
  if (auto why = action_mismatch(model, env)) {
    print_error(fmt::format("--env {}: the environment does not match the agent's spec: {}",
                            options.env, *why));
    return exit_spec_error;
  }
  const std::uint64_t fingerprint = analyzer::fingerprint(model, *decomposition);
  const TrainingRecord record = run_detail::training_record(config, *analyzed);
  if (!options.load.empty() && !load_agent(*agent, options.load, *analyzed, record)) {
    return exit_spec_error;
  }
  const std::uint64_t steps_before = agent->steps();
  const std::size_t merged_loaded = agent->merged_modules().size();
  // Before the first evaluation, so that it judges the agent that trains. A continued run
  // pre-activates again: states its checkpoint holds already are kept as they are.
  Json preactivation;
  if (settings.preactivate) {
    try {
      preactivation = preactivate_agent(*agent, *decomposition);
    } catch (const std::invalid_argument& e) {
      print_error(fmt::format("--preactivate: {}", e.what()));
      return exit_spec_error;
    }
  }
  const std::vector<AchievementGroup> groups = achievement_groups(*agent, *decomposition);
  const Seeding seeding{fixed_world, settings.seed};

  analyzer::Evaluator spec_reward(model);
  Json evaluation;
  if (options.eval_episodes > 0) {
    evaluation["episodes"] = options.eval_episodes;
    evaluation["before"] =
        evaluate(*agent, env, spec_reward, groups, options.eval_episodes, seeding);
  }

  EpisodeLog history(groups);
  std::int64_t length = 0;
  TrainingTail tail;
  try {
    Progress progress(options.progress);
    if (!InterruptGuard::requested()) {
      tail = run_detail::train(*agent, env, spec_reward, seeding, options.steps, history, &progress,
                               &InterruptGuard::requested);
    } else {
      tail.interrupted = true;
    }
    length = tail.unfinished_steps;
    // The last episode, unfinished or truncated, ends with training (as rewardc.train ends
    // it): a replaying agent learns it again before it is evaluated and saved, since the
    // checkpoint does not carry its log. Without replay this changes nothing.
    agent->abandon_episode();
  } catch (const std::logic_error& e) {
    // The environment broke a promise of the spec (its end, a static sensor): nothing is
    // saved or written, since what was learned is not what the spec describes.
    print_error(fmt::format("{}: {}: nothing was saved", options.spec, e.what()));
    return exit_spec_error;
  }

  // Interrupted: no evaluation after (the user asked to stop), the checkpoint and the summary
  // of what was trained so far.
  interrupt.release();
  if (options.eval_episodes > 0 && !tail.interrupted) {
    evaluation["after"] =
        evaluate(*agent, env, spec_reward, groups, options.eval_episodes, seeding);
  }
  if (!options.save.empty()) {
    try {
      save_checkpoint(*agent, options.save, fingerprint, record);
    } catch (const CheckpointError& e) {
      print_error(e.what());
      return exit_spec_error;
    }
  }
  if (tail.interrupted) {
    std::cerr << fmt::format(
        "rewardc: interrupted at step {} of {}{}; the summary covers the steps trained\n",
        tail.steps, options.steps,
        options.save.empty() ? std::string("; nothing saved (no --save)")
                             : fmt::format("; checkpoint '{}' saved at agent step {}", options.save,
                                           agent->steps()));
  }

  Json j;
  j["task"] = model.task;
  j["environment"] = built->config;
  j["environment_description"] = built->description;
  j["environment_reward"] = built->reward;
  j["seed"] = settings.seed;
  j["world"] = fixed_world ? "fixed" : "random";
  Json agent_json;
  agent_json["modules"] = agent->module_count();
  agent_json["groups"] = agent->tables().size();
  std::uint64_t entries = 0;
  for (const QTable& t : agent->tables()) {
    entries += static_cast<std::uint64_t>(t.rows()) * static_cast<std::uint64_t>(t.actions());
  }
  agent_json["table_entries"] = entries;
  agent_json["arbiter"] = arbiter_name(config.arbiter);
  agent_json["arbiter_recommended"] = config.arbiter == decomposition->recommended;
  agent_json["learner"] = learner_name(config.learner.kind);
  agent_json["relabel"] = config.relabel;
  agent_json["replay"] = config.replay;
  if (config.learner.step_size == StepSizeKind::inverse_visits) {
    agent_json["alpha"] = "1/n";
  } else {
    agent_json["alpha"] = config.learner.alpha;
  }
  agent_json["gamma"] = config.learner.gamma;
  agent_json["epsilon"] = settings.epsilon;
  // A string: JSON readers keep integers exact only up to 2^53. Decimal, as the checkpoint
  // errors print it.
  agent_json["fingerprint"] = std::to_string(fingerprint);
  j["agent"] = agent_json;
  j["approximation"] = approximation_json(*decomposition);
  j["loaded"] = options.load.empty() ? Json() : Json(options.load);

  Json training;
  training["steps"] = tail.interrupted ? tail.steps : options.steps;
  // Ctrl-C: the steps asked for, of which `steps` were trained.
  training["interrupted"] = tail.interrupted ? Json(options.steps) : Json();
  training["agent_steps_before"] = steps_before;
  training["agent_steps"] = agent->steps();
  const std::int64_t episodes = history.size();
  training["episodes"] = episodes;
  training["unfinished_steps"] = length;
  Json curve = Json::array();
  const std::int64_t parts = std::min(curve_parts, episodes);
  for (std::int64_t p = 0; p < parts; ++p) {
    curve.push_back(history.stats(p * episodes / parts, (p + 1) * episodes / parts));
  }
  training["all"] = history.stats(0, episodes);
  training["curve"] = curve;
  j["training"] = training;

  Json achievements = Json::array();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    Json a;
    a["name"] = groups[g].name;
    a["modules"] = groups[g].slots.size();
    if (episodes > 0) {
      a["goals_reached"] = training["all"]["goals_reached"][g];
      a["last_tenth_goals_reached"] = curve.back()["goals_reached"][g];
    } else {
      a["goals_reached"] = nullptr;
      a["last_tenth_goals_reached"] = nullptr;
    }
    achievements.push_back(a);
  }
  j["achievements"] = achievements;
  j["arbitration"] = config.arbitration.enabled ? arbitration_json(*agent, config) : Json();
  j["merging"] =
      config.merge.enabled ? merging_json(*agent, config, *decomposition, merged_loaded) : Json();
  if (config.merge.enabled) {
    j["merging"]["preactivation"] = preactivation;
  }
  j["evaluation"] = evaluation;
  j["saved"] = options.save.empty() ? Json() : Json(options.save);

  std::string text;
  if (options.format == "json") {
    Json out = j;
    out.erase("environment_description");
    out.erase("environment_reward");
    text = out.dump(2) + "\n";
  } else {
    text = text_summary(j);
  }
  if (!write_output(options.output, text)) {
    return exit_spec_error;
  }
  // 128 + SIGINT, as a shell reports a command Ctrl-C stopped.
  return tail.interrupted ? 130 : exit_ok;
}

}  // namespace rewardc::driver
