// The agent's settings as values, and the one check of them, whichever front end gave them:
// `rewardc run` parses its command line into AgentSettings and Python its keyword arguments,
// and each words the check's typed errors with its own names for the settings.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "analyzer/decompose/decomposition.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/agent_config.hpp"

namespace rewardc::driver {

// Merging (docs/merging.md): off; auto, where detection marks a state and along the way a
// merged module leads (the runtime's grow); detected, only where detection marks.
enum class MergeMode : std::uint8_t { off, grow, detected };
inline constexpr std::array<std::string_view, 3> merge_mode_names = {"off", "auto", "detected"};

struct AgentSettings {
  std::optional<ArbiterKind> arbiter;  // nothing: the decomposition's recommendation
  LearnerConfig learner;               // kind, gamma and step size (alpha, or 1 / visits)
  double epsilon = 0.1;                // epsilon-greedy exploration, constant
  std::uint64_t seed = 0;              // the agent's (and run's environment's)
  bool arbitration_stats = false;
  // Detection's thresholds and warm-up; nothing: the runtime's defaults. Given, they need the
  // statistics or merging.
  std::optional<double> relevance;
  std::optional<double> loss_threshold;
  std::optional<double> surprise_threshold;
  std::optional<std::uint64_t> warmup;
  MergeMode merge = MergeMode::off;
  std::optional<std::uint64_t> max_merged_states;  // nothing: the runtime's default
  bool relabel = false;
  // Replay's passes over each episode's updates when it ends (AgentConfig::replay), 0 .. 100.
  std::int32_t replay = 0;
  bool preactivate = false;  // with merging and an approximate decomposition
  // The decomposition the agent learns on. Its arbiter stays the recommendation (the agent's
  // own is `arbiter` above), and its seed that of the analysis's randomized tests.
  AnalysisOptions analysis;
};

// `alpha` as text into `learner`'s step size: a number (any, the check judges its range) or 1/n
// for 1 / visits; false, leaving it alone, when the text is neither.
bool parse_step_size(std::string_view text, LearnerConfig& learner);

// The agent's configuration from checked settings, the arbiter the recommendation's unless one
// was chosen, on the agent's own stream of the seed.
AgentConfig agent_config(const AgentSettings& settings, ArbiterKind recommended);

// The one check of the settings: the first refused (ranges, settings that need another, then
// the agent's own rules, AgentConfig::conflict), or nothing.
std::optional<SettingError> check_settings(const AgentSettings& settings);
// The rules about the decomposition the agent is built on: merging needs two modules,
// relabelling a module that can relabel.
std::optional<SettingError> check_settings(const AgentSettings& settings,
                                           const analyzer::Decomposition& decomposition);

// How a front end names a setting (`--max-merged-states`, `max_merged_states`) and one with
// the value it was given (`--merge auto`, `merge='auto'`; `text` for a word, not a number).
struct Spelling {
  std::string (*name)(Setting setting);
  std::string (*given)(Setting setting, std::string_view value, bool text);
};

// What the setting's range is, as an error completes "expected ...".
std::string_view expected_range(Setting setting);

// A check's error in the words of the front end that `spelling` spells.
std::string setting_message(const SettingError& error, const AgentSettings& settings,
                            const Spelling& spelling);

}  // namespace rewardc::driver
