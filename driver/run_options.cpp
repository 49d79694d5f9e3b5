// Checking `rewardc run`'s options alone, so that a mistyped choice is reported with its
// alternatives before any spec is read.
#include "driver/run_options.hpp"

#include <algorithm>
#include <charconv>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "driver/spec_input.hpp"
#include "grammar/diagnostics.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::driver::run_detail {

namespace {

std::string join_names(std::span<const std::string_view> names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    text += names[i];
  }
  return text;
}

std::string unknown_choice(const std::string& option, const std::string& value,
                           std::span<const std::string_view> names) {
  std::vector<std::string> candidates(names.begin(), names.end());
  return fmt::format("{} {}: expected {}{}", option, value, join_names(names),
                     grammar::did_you_mean(value, candidates));
}

}  // namespace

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
  if (options.steps <= 0) {
    throw UsageError{
        fmt::format("--steps {}: expected a positive number of training steps", options.steps)};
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
    static constexpr std::string_view names[] = {"q", "sarsa", "global_greedy"};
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
  if (!(options.gamma >= 0 && options.gamma <= 1)) {
    throw UsageError{fmt::format("--gamma {}: expected a discount in [0, 1]", options.gamma)};
  }
  settings.learner.gamma = options.gamma;
  if (!(options.epsilon >= 0 && options.epsilon <= 1)) {
    throw UsageError{
        fmt::format("--epsilon {}: expected a probability in [0, 1]", options.epsilon)};
  }
  if (options.step_cap < 0 || options.step_cap > std::numeric_limits<std::int32_t>::max()) {
    throw UsageError{
        fmt::format("--step-cap {}: expected a positive episode length, or 0 for the environment's",
                    options.step_cap)};
  }
  if (options.eval_episodes < 0 || options.eval_episodes > 1'000'000) {
    throw UsageError{
        fmt::format("--eval-episodes {}: expected 0 .. 1000000", options.eval_episodes)};
  }
  if (options.format != "text" && options.format != "json") {
    static constexpr std::string_view names[] = {"text", "json"};
    throw UsageError{unknown_choice("--format", options.format, names)};
  }
  return settings;
}

}  // namespace rewardc::driver::run_detail
