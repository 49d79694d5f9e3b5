// The agent's settings: the one check names the refused setting and rule by identifier, each
// front end words it with its own names, and the command line parses its words into the
// runtime's enumerations through their one name table.
#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_line/command_line.hpp"
#include "driver/agent_settings.hpp"
#include "driver/run_options.hpp"

using rewardc::ArbiterKind;
using rewardc::LearnerKind;
using rewardc::Setting;
using rewardc::SettingError;
using rewardc::SettingRule;
using rewardc::StepSizeKind;
using rewardc::driver::AgentSettings;
using rewardc::driver::check_settings;
using rewardc::driver::command_line_spelling;
using rewardc::driver::MergeMode;
using rewardc::driver::setting_message;

namespace {

struct Refusal {
  std::string what;
  std::function<void(AgentSettings&)> change;
  Setting setting;
  SettingRule rule;
};

std::string message(const std::function<void(AgentSettings&)>& change) {
  AgentSettings s;
  change(s);
  const std::optional<SettingError> error = check_settings(s);
  return error ? setting_message(*error, s, command_line_spelling) : "accepted";
}

// A spelling unlike either front end's, to show the sentences take their names from it.
std::string bracketed(Setting s) {
  return "<" + std::string(rewardc::setting_name(s)) + ">";
}
std::string bracketed_given(Setting s, std::string_view value, bool text) {
  return bracketed(s) + (text ? "=" : ":") + std::string(value);
}
const rewardc::driver::Spelling bracket_spelling{bracketed, bracketed_given};

rewardc::analyzer::Decomposition modules(std::size_t count) {
  rewardc::analyzer::Decomposition d;
  d.modules.resize(count);
  return d;
}

}  // namespace

TEST_CASE("settings: the check names the setting it refuses and the rule, by identifier") {
  const double nan = std::nan("");
  const std::vector<Refusal> refusals = {
      {"alpha 0", [](AgentSettings& s) { s.learner.alpha = 0; }, Setting::alpha,
       SettingRule::out_of_range},
      {"alpha 1.5", [](AgentSettings& s) { s.learner.alpha = 1.5; }, Setting::alpha,
       SettingRule::out_of_range},
      {"gamma 1.5", [](AgentSettings& s) { s.learner.gamma = 1.5; }, Setting::gamma,
       SettingRule::out_of_range},
      {"epsilon -0.1", [](AgentSettings& s) { s.epsilon = -0.1; }, Setting::epsilon,
       SettingRule::out_of_range},
      {"relevance 2", [](AgentSettings& s) { s.relevance = 2; }, Setting::relevance,
       SettingRule::out_of_range},
      {"loss threshold nan", [nan](AgentSettings& s) { s.loss_threshold = nan; },
       Setting::loss_threshold, SettingRule::out_of_range},
      {"surprise threshold 1.01", [](AgentSettings& s) { s.surprise_threshold = 1.01; },
       Setting::surprise_threshold, SettingRule::out_of_range},
      {"max merged states 0",
       [](AgentSettings& s) {
         s.merge = MergeMode::grow;
         s.max_merged_states = 0;
       },
       Setting::max_merged_states, SettingRule::out_of_range},
      {"max merged states past the bound",
       [](AgentSettings& s) {
         s.merge = MergeMode::grow;
         s.max_merged_states = 4'000'000'001;
       },
       Setting::max_merged_states, SettingRule::out_of_range},
      {"relevance alone", [](AgentSettings& s) { s.relevance = 0.5; }, Setting::relevance,
       SettingRule::needs_detection},
      {"loss threshold alone", [](AgentSettings& s) { s.loss_threshold = 0.5; },
       Setting::loss_threshold, SettingRule::needs_detection},
      {"surprise threshold alone", [](AgentSettings& s) { s.surprise_threshold = 0.5; },
       Setting::surprise_threshold, SettingRule::needs_detection},
      {"warmup alone", [](AgentSettings& s) { s.warmup = 5; }, Setting::warmup,
       SettingRule::needs_detection},
      {"max merged states without merging", [](AgentSettings& s) { s.max_merged_states = 5; },
       Setting::max_merged_states, SettingRule::needs_merge},
      {"preactivate without merging",
       [](AgentSettings& s) {
         s.preactivate = true;
         s.analysis.approximate = true;
       },
       Setting::preactivate, SettingRule::needs_merge},
      {"preactivate without approximate",
       [](AgentSettings& s) {
         s.preactivate = true;
         s.merge = MergeMode::detected;
       },
       Setting::preactivate, SettingRule::needs_approximate},
      {"relabel with sarsa",
       [](AgentSettings& s) {
         s.relabel = true;
         s.learner.kind = LearnerKind::sarsa;
       },
       Setting::relabel, SettingRule::needs_q_or_mean},
      {"relabel with global greedy",
       [](AgentSettings& s) {
         s.relabel = true;
         s.learner.kind = LearnerKind::global_greedy;
       },
       Setting::relabel, SettingRule::needs_q_or_mean},
      {"relabel with merging",
       [](AgentSettings& s) {
         s.relabel = true;
         s.merge = MergeMode::grow;
       },
       Setting::relabel, SettingRule::excludes_merge},
      {"statistics with gamma 1",
       [](AgentSettings& s) {
         s.arbitration_stats = true;
         s.learner.gamma = 1;
       },
       Setting::arbitration_stats, SettingRule::needs_gamma_below_one},
      {"merging with gamma 1",
       [](AgentSettings& s) {
         s.merge = MergeMode::detected;
         s.learner.gamma = 1;
       },
       Setting::arbitration_stats, SettingRule::needs_gamma_below_one},
  };
  for (const Refusal& r : refusals) {
    INFO(r.what);
    AgentSettings s;
    r.change(s);
    const std::optional<SettingError> error = check_settings(s);
    REQUIRE(error);
    CHECK(error->setting == r.setting);
    CHECK(error->rule == r.rule);
  }
  // What the rules allow.
  for (const auto& change : std::vector<std::function<void(AgentSettings&)>>{
           [](AgentSettings&) {},
           [](AgentSettings& s) {
             s.learner.step_size = StepSizeKind::inverse_visits;
             s.learner.alpha = 0;  // unused with 1 / visits
           },
           [](AgentSettings& s) {
             s.arbitration_stats = true;
             s.relevance = 0.5;
             s.warmup = 0;
           },
           [](AgentSettings& s) {
             s.merge = MergeMode::grow;
             s.loss_threshold = 1;
             s.max_merged_states = 4'000'000'000;
           },
           [](AgentSettings& s) {
             s.merge = MergeMode::detected;
             s.preactivate = true;
             s.analysis.approximate = true;
           },
           [](AgentSettings& s) {
             s.relabel = true;
             s.learner.kind = LearnerKind::mean;
           },
           [](AgentSettings& s) { s.learner.gamma = 1; },
       }) {
    CHECK(message(change) == "accepted");
  }
}

TEST_CASE("settings: the rules about the decomposition name merge and relabel") {
  AgentSettings merging;
  merging.merge = MergeMode::grow;
  std::optional<SettingError> one = check_settings(merging, modules(1));
  REQUIRE(one);
  CHECK(one->setting == Setting::merge);
  CHECK(one->rule == SettingRule::needs_two_modules);
  CHECK(setting_message(*one, merging, command_line_spelling) ==
        "--merge auto: merging needs at least two modules; this agent has 1");
  CHECK_FALSE(check_settings(merging, modules(2)));

  AgentSettings relabel;
  relabel.relabel = true;
  std::optional<SettingError> nothing = check_settings(relabel, modules(2));
  REQUIRE(nothing);
  CHECK(nothing->setting == Setting::relabel);
  CHECK(nothing->rule == SettingRule::needs_relabelling_module);
  CHECK(setting_message(*nothing, relabel, command_line_spelling)
            .starts_with("--relabel: no module sees a static sensor"));
  rewardc::analyzer::Decomposition refusing = modules(2);
  refusing.modules[0].name = "goal";
  refusing.modules[0].relabel_refusal = "its reward reads the static sensor twice";
  CHECK(setting_message(*check_settings(relabel, refusing), relabel, command_line_spelling) ==
        "--relabel: no module can relabel its static sensor (goal: its reward reads the static "
        "sensor twice)");
  rewardc::analyzer::Decomposition relabelling = modules(2);
  relabelling.modules[1].relabel_slot = 0;
  CHECK_FALSE(check_settings(relabel, relabelling));
}

TEST_CASE("settings: each front end's names go into the sentences, never rewritten text") {
  auto both = [](const std::function<void(AgentSettings&)>& change) {
    AgentSettings s;
    change(s);
    const SettingError error = *check_settings(s);
    return std::pair{setting_message(error, s, command_line_spelling),
                     setting_message(error, s, bracket_spelling)};
  };
  CHECK(both([](AgentSettings& s) { s.learner.alpha = 2; }) ==
        std::pair<std::string, std::string>{
            "--alpha 2: expected a step size in (0, 1], or 1/n for 1 / visits",
            "<alpha>:2: expected a step size in (0, 1], or 1/n for 1 / visits"});
  CHECK(both([](AgentSettings& s) { s.warmup = 3; }) ==
        std::pair<std::string, std::string>{"--warmup requires --arbitration-stats or --merge",
                                            "<warmup> requires <arbitration_stats> or <merge>"});
  CHECK(
      both([](AgentSettings& s) { s.max_merged_states = 3; }) ==
      std::pair<std::string, std::string>{"--max-merged-states requires --merge auto or detected",
                                          "<max_merged_states> requires <merge> auto or detected"});
  CHECK(both([](AgentSettings& s) {
          s.merge = MergeMode::grow;
          s.preactivate = true;
        }).second ==
        "<preactivate> requires <approximate>: only an approximate decomposition has residual "
        "pairs to pre-activate");
  CHECK(both([](AgentSettings& s) {
          s.relabel = true;
          s.learner.kind = LearnerKind::sarsa;
        }).second ==
        "<relabel> needs <learner> q or mean, not sarsa: a relabelled transition is another "
        "state's, and sarsa bootstraps on the action the agent chooses in the real one");
  CHECK(both([](AgentSettings& s) {
          s.relabel = true;
          s.merge = MergeMode::detected;
        }).second == "<relabel> and <merge>: merged modules are not relabelled; use one");
  CHECK(both([](AgentSettings& s) {
          s.merge = MergeMode::detected;
          s.learner.gamma = 1;
        }) == std::pair<std::string, std::string>{
                  "--merge detected needs a --gamma below 1, not 1: it judges a module's values "
                  "against max |r| / (1 - gamma)",
                  "<merge>=detected needs a <gamma> below 1, not 1: it judges a module's values "
                  "against max |r| / (1 - gamma)"});
  CHECK(both([](AgentSettings& s) {
          s.arbitration_stats = true;
          s.learner.gamma = 1;
        }).first.starts_with("--arbitration-stats needs a --gamma below 1, not 1"));
  // The runtime's own rule, which a front end never reaches (merging turns the statistics on),
  // still has its words.
  AgentSettings s;
  CHECK(setting_message({Setting::merge, SettingRule::needs_statistics, {}}, s, bracket_spelling) ==
        "<merge> needs <arbitration_stats>: merging judges by the statistics' thresholds");
}

TEST_CASE("settings: the agent's configuration from the settings") {
  AgentSettings s;
  s.merge = MergeMode::detected;
  s.relevance = 0.25;
  s.seed = 7;
  rewardc::AgentConfig c = rewardc::driver::agent_config(s, ArbiterKind::min_worst_loss);
  CHECK(c.arbiter == ArbiterKind::min_worst_loss);
  CHECK(c.arbitration.enabled);  // merging measures
  CHECK(c.arbitration.relevance == 0.25);
  CHECK(c.arbitration.loss_threshold == rewardc::ArbitrationStatsConfig{}.loss_threshold);
  CHECK(c.merge.enabled);
  CHECK_FALSE(c.merge.grow);
  CHECK(c.seed == 7);
  s.arbiter = ArbiterKind::nearest_neighbor;
  CHECK(rewardc::driver::agent_config(s, ArbiterKind::min_worst_loss).arbiter ==
        ArbiterKind::nearest_neighbor);

  rewardc::LearnerConfig learner;
  CHECK(rewardc::driver::parse_step_size("1/n", learner));
  CHECK(learner.step_size == StepSizeKind::inverse_visits);
  CHECK(rewardc::driver::parse_step_size("0.5", learner));
  CHECK(learner.step_size == StepSizeKind::constant);
  CHECK(learner.alpha == 0.5);
  CHECK_FALSE(rewardc::driver::parse_step_size("fast", learner));
  CHECK_FALSE(rewardc::driver::parse_step_size("", learner));
  CHECK(learner.alpha == 0.5);  // left alone
}

TEST_CASE("settings: the command line parses names into the enumerations by their one table") {
  struct Parsed {
    LearnerKind learner = LearnerKind::q_learning;
    std::optional<ArbiterKind> arbiter;
    MergeMode merge = MergeMode::off;
  };
  auto parse = [](std::vector<std::string> words, Parsed& out) -> std::optional<std::string> {
    CLI::App app;
    rewardc::command_line::add_choice_option(app, "--learner", out.learner, rewardc::learner_names,
                                             "");
    rewardc::command_line::add_choice_option(app, "--arbiter", out.arbiter, rewardc::arbiter_names,
                                             "");
    rewardc::command_line::add_choice_option(app, "--merge", out.merge,
                                             rewardc::driver::merge_mode_names, "");
    std::vector<const char*> argv{"test"};
    for (const std::string& w : words) {
      argv.push_back(w.c_str());
    }
    try {
      app.parse(static_cast<int>(argv.size()), argv.data());
    } catch (const rewardc::command_line::UsageError& e) {
      return e.message;
    }
    return std::nullopt;
  };
  Parsed p;
  CHECK_FALSE(
      parse({"--learner", "global_greedy", "--arbiter", "min_worst_loss", "--merge", "auto"}, p));
  CHECK(p.learner == LearnerKind::global_greedy);
  CHECK(p.arbiter == ArbiterKind::min_worst_loss);
  CHECK(p.merge == MergeMode::grow);
  Parsed q;
  CHECK(parse({"--learner", "sarso"}, q) ==
        "--learner sarso: expected q, sarsa, global_greedy or mean; did you mean 'sarsa'?");
  CHECK(parse({"--arbiter", "max"}, q) ==
        "--arbiter max: expected nearest_neighbor, greatest_mass or min_worst_loss");
  CHECK_FALSE(q.arbiter);
  for (std::size_t k = 0; k < rewardc::learner_names.size(); ++k) {
    CHECK(rewardc::parse_learner(rewardc::learner_names[k]) == LearnerKind(k));
    CHECK(rewardc::learner_name(LearnerKind(k)) == rewardc::learner_names[k]);
  }
  CHECK_FALSE(rewardc::parse_learner("td"));
}
