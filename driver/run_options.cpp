// Checking `rewardc run`'s options alone, so that a mistyped choice is reported with its
// alternatives before any spec is read.
#include "driver/run_options.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "command_line/command_line.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::driver::run_detail {

using command_line::unknown_choice;
using command_line::UsageError;

std::optional<std::string> relabel_learner_error(const std::string& learner) {
  if (learner == "q" || learner == "mean") {
    return std::nullopt;
  }
  return fmt::format(
      "--relabel needs --learner q or mean, not {}: a relabelled transition is another state's, "
      "and {} bootstraps on the action the agent chooses in the real one",
      learner, learner);
}

Settings check_options(const RunOptions& options) {
  Settings settings;
  const auto environments = environment_names();
  if (std::find(environments.begin(), environments.end(), options.env) == environments.end()) {
    throw UsageError{unknown_choice("--env", options.env, environments)};
  }
  if (options.world.empty()) {
    settings.fixed_world = options.env == "gridworld";
  } else if (options.world == "fixed" || options.world == "random") {
    settings.fixed_world = options.world == "fixed";
  } else {
    static constexpr std::string_view names[] = {"fixed", "random"};
    throw UsageError{unknown_choice("--world", options.world, names)};
  }
  if (!options.arbiter.empty()) {
    settings.arbiter = parse_arbiter(options.arbiter);
    if (!settings.arbiter) {
      static constexpr std::string_view names[] = {"nearest_neighbor", "greatest_mass",
                                                   "min_worst_loss"};
      throw UsageError{unknown_choice("--arbiter", options.arbiter, names)};
    }
  }
  if (auto kind = parse_learner(options.learner)) {
    settings.learner.kind = *kind;
  } else {
    static constexpr std::string_view names[] = {"q", "sarsa", "global_greedy", "mean"};
    throw UsageError{unknown_choice("--learner", options.learner, names)};
  }
  if (options.alpha == "1/n") {
    settings.learner.step_size = StepSizeKind::inverse_visits;
  } else {
    double alpha = 0;
    const char* end = options.alpha.data() + options.alpha.size();
    auto [at, error] = std::from_chars(options.alpha.data(), end, alpha);
    if (options.alpha.empty() || error != std::errc{} || at != end || !(alpha > 0 && alpha <= 1)) {
      throw UsageError{fmt::format(
          "--alpha {}: expected a step size in (0, 1], or 1/n for 1 / visits", options.alpha)};
    }
    settings.learner.alpha = alpha;
  }
  settings.learner.gamma = options.gamma;  // --gamma, --epsilon and the counts: checked as parsed
  // The thresholds' ranges are checked as they are parsed; what needs them together, here.
  if (options.merge != "off" && options.merge != "auto" && options.merge != "detected") {
    static constexpr std::string_view names[] = {"off", "auto", "detected"};
    throw UsageError{unknown_choice("--merge", options.merge, names)};
  }
  const bool merging = options.merge != "off";
  if (!options.arbitration_stats && !merging && !options.detection_options_given.empty()) {
    throw UsageError{fmt::format("{} requires --arbitration-stats or --merge",
                                 options.detection_options_given.front())};
  }
  if (!merging && options.max_merged_states) {
    throw UsageError{"--max-merged-states requires --merge auto or detected"};
  }
  // Pre-activation starts merged modules the approximate decomposition's residual names, so it
  // needs both.
  if (options.preactivate && !merging) {
    throw UsageError{"--preactivate requires --merge auto or detected"};
  }
  if (options.preactivate && !options.approximate) {
    throw UsageError{
        "--preactivate requires --approximate: only an approximate decomposition has residual "
        "pairs to pre-activate"};
  }
  settings.preactivate = options.preactivate;
  if (options.relabel) {
    if (auto why = relabel_learner_error(options.learner)) {
      throw UsageError{*why};
    }
  }
  if (options.relabel && merging) {
    throw UsageError{"--relabel and --merge: merged modules are not relabelled; use one"};
  }
  settings.relabel = options.relabel;
  settings.merge.enabled = merging;
  settings.merge.grow = options.merge == "auto";
  if (options.max_merged_states) {
    settings.merge.max_merged_states = *options.max_merged_states;
  }
  settings.arbitration.enabled = options.arbitration_stats || merging;
  settings.arbitration.relevance = options.relevance;
  settings.arbitration.loss_threshold = options.loss_threshold;
  settings.arbitration.surprise_threshold = options.surprise_threshold;
  settings.arbitration.warmup = static_cast<std::uint64_t>(options.warmup);
  if (settings.arbitration.enabled && !(options.gamma < 1)) {
    throw UsageError{fmt::format(
        "{} needs a --gamma below 1, not {}: it judges a module's values against max |r| / (1 - "
        "gamma)",
        options.arbitration_stats ? "--arbitration-stats" : "--merge " + options.merge,
        options.gamma)};
  }
  if (options.format != "text" && options.format != "json") {
    static constexpr std::string_view names[] = {"text", "json"};
    throw UsageError{unknown_choice("--format", options.format, names)};
  }
  return settings;
}

}  // namespace rewardc::driver::run_detail
