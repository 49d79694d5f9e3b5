// The agent's settings checked once for every front end: each rule is written here or in
// AgentConfig::conflict, and the sentences once, with the front end's names put in.
#include "driver/agent_settings.hpp"

#include <algorithm>
#include <charconv>
#include <system_error>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "driver/run_training.hpp"

namespace rewardc::driver {

namespace {

bool fraction(double value) {
  return value >= 0 && value <= 1;
}

bool fraction(const std::optional<double>& value) {
  return !value || fraction(*value);
}

// Why relabelling would relabel nothing with this decomposition: no module sees a static
// sensor, or each module that does has a reason not to (analyzer::Module::relabel_refusal);
// nothing when some module relabels.
std::optional<std::string> relabel_refusal(const analyzer::Decomposition& decomposition) {
  std::vector<std::string> reasons;
  std::vector<std::int32_t> families;
  for (const analyzer::Module& m : decomposition.modules) {
    if (m.relabel_slot >= 0) {
      return std::nullopt;
    }
    if (m.relabel_refusal.empty()) {
      continue;
    }
    // A family's members refuse for one reason: said once, under the family's name.
    if (m.family >= 0) {
      if (std::find(families.begin(), families.end(), m.family) != families.end()) {
        continue;
      }
      families.push_back(m.family);
    }
    const std::string& name =
        m.family >= 0 ? decomposition.families[static_cast<std::size_t>(m.family)].name : m.name;
    reasons.push_back(fmt::format("{}: {}{}", name, m.relabel_refusal,
                                  m.family >= 0 ? ", and likewise for the other members" : ""));
  }
  if (reasons.empty()) {
    return std::string(
        "no module sees a static sensor, so there is nothing to relabel (a sensor constant "
        "within an episode is declared 'static': docs/language.md)");
  }
  return fmt::format("no module can relabel its static sensor ({})", fmt::join(reasons, "; "));
}

// The value a setting was given, as its error shows it; `text` when it is a word.
std::pair<std::string, bool> value_of(Setting setting, const AgentSettings& s) {
  switch (setting) {
    case Setting::alpha:
      return {fmt::format("{}", s.learner.alpha), false};
    case Setting::gamma:
      return {fmt::format("{}", s.learner.gamma), false};
    case Setting::epsilon:
      return {fmt::format("{}", s.epsilon), false};
    case Setting::relevance:
      return {fmt::format("{}", s.relevance.value_or(0)), false};
    case Setting::loss_threshold:
      return {fmt::format("{}", s.loss_threshold.value_or(0)), false};
    case Setting::surprise_threshold:
      return {fmt::format("{}", s.surprise_threshold.value_or(0)), false};
    case Setting::max_merged_states:
      return {fmt::format("{}", s.max_merged_states.value_or(0)), false};
    case Setting::merge:
      return {std::string(merge_mode_names[static_cast<std::size_t>(s.merge)]), true};
    case Setting::replay:
      return {fmt::format("{}", s.replay), false};
    default:
      return {std::string(), false};
  }
}

}  // namespace

bool parse_step_size(std::string_view text, LearnerConfig& learner) {
  if (text == "1/n") {
    learner.step_size = StepSizeKind::inverse_visits;
    return true;
  }
  double alpha = 0;
  const char* end = text.data() + text.size();
  auto [at, error] = std::from_chars(text.data(), end, alpha);
  if (text.empty() || error != std::errc{} || at != end) {
    return false;
  }
  learner.step_size = StepSizeKind::constant;
  learner.alpha = alpha;
  return true;
}

AgentConfig agent_config(const AgentSettings& settings, ArbiterKind recommended) {
  AgentConfig config;
  config.arbiter = settings.arbiter.value_or(recommended);
  config.learner = settings.learner;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(settings.epsilon));
  config.seed = settings.seed;
  config.stream = run_detail::agent_stream;
  const bool merging = settings.merge != MergeMode::off;
  ArbitrationStatsConfig& a = config.arbitration;
  a.enabled = settings.arbitration_stats || merging;  // merging judges by the statistics
  a.relevance = settings.relevance.value_or(a.relevance);
  a.loss_threshold = settings.loss_threshold.value_or(a.loss_threshold);
  a.surprise_threshold = settings.surprise_threshold.value_or(a.surprise_threshold);
  a.warmup = settings.warmup.value_or(a.warmup);
  config.merge.enabled = merging;
  config.merge.grow = settings.merge == MergeMode::grow;
  config.merge.max_merged_states =
      settings.max_merged_states.value_or(config.merge.max_merged_states);
  config.relabel = settings.relabel;
  config.replay = settings.replay;
  return config;
}

std::optional<SettingError> check_settings(const AgentSettings& s) {
  auto refuse = [](Setting setting, SettingRule rule) {
    return std::optional<SettingError>(SettingError{setting, rule, {}});
  };
  if (s.learner.step_size == StepSizeKind::constant &&
      !(s.learner.alpha > 0 && s.learner.alpha <= 1)) {
    return refuse(Setting::alpha, SettingRule::out_of_range);
  }
  for (const auto& [setting, ok] :
       {std::pair{Setting::gamma, fraction(s.learner.gamma)},
        {Setting::epsilon, fraction(s.epsilon)},
        {Setting::relevance, fraction(s.relevance)},
        {Setting::loss_threshold, fraction(s.loss_threshold)},
        {Setting::surprise_threshold, fraction(s.surprise_threshold)}}) {
    if (!ok) {
      return refuse(setting, SettingRule::out_of_range);
    }
  }
  if (s.max_merged_states &&
      !(*s.max_merged_states >= 1 && *s.max_merged_states <= 4'000'000'000)) {
    return refuse(Setting::max_merged_states, SettingRule::out_of_range);
  }
  // The runtime's bound (AgentConfig::validate): the command line refuses more as it parses,
  // Python's keyword here.
  if (!(s.replay >= 0 && s.replay <= 100)) {
    return refuse(Setting::replay, SettingRule::out_of_range);
  }
  const bool merging = s.merge != MergeMode::off;
  if (!s.arbitration_stats && !merging) {
    for (const auto& [setting, given] :
         {std::pair{Setting::relevance, s.relevance.has_value()},
          {Setting::loss_threshold, s.loss_threshold.has_value()},
          {Setting::surprise_threshold, s.surprise_threshold.has_value()},
          {Setting::warmup, s.warmup.has_value()}}) {
      if (given) {
        return refuse(setting, SettingRule::needs_detection);
      }
    }
  }
  if (!merging && s.max_merged_states) {
    return refuse(Setting::max_merged_states, SettingRule::needs_merge);
  }
  // Pre-activation starts merged modules the approximate decomposition's residual names, so it
  // needs both.
  if (s.preactivate && !merging) {
    return refuse(Setting::preactivate, SettingRule::needs_merge);
  }
  if (s.preactivate && !s.analysis.approximate) {
    return refuse(Setting::preactivate, SettingRule::needs_approximate);
  }
  return agent_config(s, ArbiterKind{}).conflict();
}

std::optional<SettingError> check_settings(const AgentSettings& settings,
                                           const analyzer::Decomposition& decomposition) {
  if (settings.merge != MergeMode::off && decomposition.modules.size() < 2) {
    return SettingError{Setting::merge, SettingRule::needs_two_modules,
                        fmt::format("merging needs at least two modules; this agent has {}",
                                    decomposition.modules.size())};
  }
  if (settings.relabel) {
    if (std::optional<std::string> why = relabel_refusal(decomposition)) {
      return SettingError{Setting::relabel, SettingRule::needs_relabelling_module, *why};
    }
  }
  return std::nullopt;
}

std::string_view expected_range(Setting setting) {
  switch (setting) {
    case Setting::alpha:
      return "a step size in (0, 1], or 1/n for 1 / visits";
    case Setting::max_merged_states:
      return "at least 1 and at most 4000000000";
    case Setting::replay:
      return "an integer in 0 .. 100";
    default:
      return "a number in [0, 1]";
  }
}

std::string setting_message(const SettingError& error, const AgentSettings& settings,
                            const Spelling& spelling) {
  const std::string name = spelling.name(error.setting);
  auto given = [&](Setting setting) {
    const auto [value, text] = value_of(setting, settings);
    return spelling.given(setting, value, text);
  };
  const std::string_view learner = learner_name(settings.learner.kind);
  switch (error.rule) {
    case SettingRule::out_of_range:
      return fmt::format("{}: expected {}", given(error.setting), expected_range(error.setting));
    case SettingRule::needs_detection:
      return fmt::format("{} requires {} or {}", name, spelling.name(Setting::arbitration_stats),
                         spelling.name(Setting::merge));
    case SettingRule::needs_merge:
      return fmt::format("{} requires {} auto or detected", name, spelling.name(Setting::merge));
    case SettingRule::needs_approximate:
      return fmt::format(
          "{} requires {}: only an approximate decomposition has residual pairs to pre-activate",
          name, spelling.name(Setting::approximate));
    case SettingRule::needs_statistics:
      return fmt::format("{} needs {}: merging judges by the statistics' thresholds", name,
                         spelling.name(Setting::arbitration_stats));
    case SettingRule::needs_q_or_mean:
      if (error.setting == Setting::replay) {
        return fmt::format(
            "{} needs {} q or mean, not {}: {} bootstraps on the action the agent chose when it "
            "learned, which a replayed update does not have",
            name, spelling.name(Setting::learner), learner, learner);
      }
      return fmt::format(
          "{} needs {} q or mean, not {}: a relabelled transition is another state's, and {} "
          "bootstraps on the action the agent chooses in the real one",
          name, spelling.name(Setting::learner), learner, learner);
    case SettingRule::excludes_merge:
      if (error.setting == Setting::replay) {
        return fmt::format("{} and {}: merged modules are not replayed; use one", name,
                           spelling.name(Setting::merge));
      }
      return fmt::format("{} and {}: merged modules are not relabelled; use one", name,
                         spelling.name(Setting::merge));
    case SettingRule::needs_gamma_below_one:
      return fmt::format(
          "{} needs a {} below 1, not {}: it judges a module's values against max |r| / (1 - "
          "gamma)",
          settings.arbitration_stats ? spelling.name(Setting::arbitration_stats)
                                     : given(Setting::merge),
          spelling.name(Setting::gamma), settings.learner.gamma);
    case SettingRule::needs_two_modules:
      return fmt::format("{}: {}", given(error.setting), error.detail);
    case SettingRule::needs_relabelling_module:
      return fmt::format("{}: {}", name, error.detail);
    case SettingRule::excludes_statistics:
      return fmt::format(
          "{} and {}: the statistics judge the steps as they are taken, and a replayed update is "
          "none; use one",
          name, spelling.name(Setting::arbitration_stats));
  }
  return name;
}

}  // namespace rewardc::driver
