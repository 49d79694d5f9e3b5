// The settings an agent is built with: arbiter, learner, exploration, seed, and the modular
// agent's arbitration statistics and merging, with the rules that tie them together, broken
// ones named by setting and rule. Shared by the modular and the monolithic agent so that
// experiments compare like with like.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "rewardc/arbiter.hpp"
#include "rewardc/arbitration_stats.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/merging.hpp"

namespace rewardc {

// Every setting an agent is given, by this API, `rewardc run` or Python, so that a check names
// the one it refuses by identifier and each front end spells it its own way (`--merge`,
// `merge=`). The last ones are not AgentConfig's but the front ends', which choose the
// decomposition (approximate) and pre-activation together with the agent.
enum class Setting : std::uint8_t {
  arbiter,
  learner,
  alpha,
  gamma,
  epsilon,
  seed,
  arbitration_stats,
  relevance,
  loss_threshold,
  surprise_threshold,
  warmup,
  merge,
  max_merged_states,
  relabel,
  approximate,
  preactivate,
  replay,
};

// Each setting's name, in enum order: the field's, and Python's keyword argument.
inline constexpr std::array<std::string_view, 17> setting_names = {"arbiter",
                                                                   "learner",
                                                                   "alpha",
                                                                   "gamma",
                                                                   "epsilon",
                                                                   "seed",
                                                                   "arbitration_stats",
                                                                   "relevance",
                                                                   "loss_threshold",
                                                                   "surprise_threshold",
                                                                   "warmup",
                                                                   "merge",
                                                                   "max_merged_states",
                                                                   "relabel",
                                                                   "approximate",
                                                                   "preactivate",
                                                                   "replay"};

constexpr std::string_view setting_name(Setting setting) {
  return setting_names[std::size_t(setting)];
}

// Why a setting is refused. AgentConfig::conflict() finds the rules marked "agent"; the front
// ends check the others, which need what an AgentConfig does not hold (whether an option was
// given at all, the decomposition).
enum class SettingRule : std::uint8_t {
  out_of_range,              // its value is outside the setting's range
  needs_detection,           // a detection threshold without arbitration_stats or merge
  needs_merge,               // means something only when merging
  needs_approximate,         // pre-activation: only an approximate split has residual pairs
  needs_statistics,          // agent: merging judges by the statistics' thresholds
  needs_q_or_mean,           // agent: relabelling with a learner that follows the real choice
  excludes_merge,            // agent: relabelling with merging (merged modules are not)
  needs_gamma_below_one,     // agent: the statistics' scales are max |r| / (1 - gamma)
  needs_two_modules,         // merging an agent of one module
  needs_relabelling_module,  // relabelling where no module can relabel
  excludes_statistics,       // agent: replay with the arbitration statistics (not judged again)
};

// The first setting a check refuses, and by which rule; `detail` is the analysis's reason for
// the rules about the decomposition (needs_two_modules, needs_relabelling_module).
struct SettingError {
  Setting setting;
  SettingRule rule;
  std::string detail;
};

struct AgentConfig {
  ArbiterKind arbiter = ArbiterKind::greatest_mass;
  LearnerConfig learner;
  ExplorationConfig exploration;
  std::uint64_t seed = 0;
  std::uint64_t stream = 0;  // Rng(seed, stream): one stream per run of a sweep
  float initial_q = 0.0f;
  ArbitrationStatsConfig arbitration;  // the modular agent's only
  MergeConfig merge;                   // the same; merging judges by the statistics' thresholds
  // The modular agent's only: learn also from each transition relabelled, with each module's
  // static relabel slot set to every other value of its domain (ModularAgent's class comment).
  bool relabel = false;
  // The modular agent's only: when an episode ends, learn again from its updates this many
  // times, each pass from the last update to the first (ModularAgent's class comment). 0: off.
  std::int32_t replay = 0;
  // The updates one episode's replay holds (allocated once, per episode context); a longer
  // episode is replayed in chunks of this many, each as it fills.
  std::int64_t replay_capacity = 1 << 16;
  static constexpr std::int64_t max_replay_capacity = std::int64_t(1) << 24;

  // The first rule that ties the settings together and is broken, if one is: the one place
  // these rules are written (the front ends' checks call it).
  std::optional<SettingError> conflict() const {
    if (merge.enabled && !arbitration.enabled) {
      return SettingError{Setting::merge, SettingRule::needs_statistics, {}};
    }
    if (relabel && learner.kind != LearnerKind::q_learning && learner.kind != LearnerKind::mean) {
      return SettingError{Setting::relabel, SettingRule::needs_q_or_mean, {}};
    }
    if (relabel && merge.enabled) {
      return SettingError{Setting::relabel, SettingRule::excludes_merge, {}};
    }
    if (replay != 0 && learner.kind != LearnerKind::q_learning &&
        learner.kind != LearnerKind::mean) {
      return SettingError{Setting::replay, SettingRule::needs_q_or_mean, {}};
    }
    if (replay != 0 && merge.enabled) {
      return SettingError{Setting::replay, SettingRule::excludes_merge, {}};
    }
    if (replay != 0 && arbitration.enabled) {
      return SettingError{Setting::replay, SettingRule::excludes_statistics, {}};
    }
    if (arbitration.enabled && !(learner.gamma < 1.0)) {
      return SettingError{Setting::arbitration_stats, SettingRule::needs_gamma_below_one, {}};
    }
    return std::nullopt;
  }

  void validate() const {
    learner.validate();
    if (replay < 0 || replay > 100) {
      throw std::invalid_argument("replay must be in 0 .. 100 passes, not " +
                                  std::to_string(replay));
    }
    // Each update kept is 32 bytes, allocated per episode context when the agent is built: the
    // bound keeps that a size that can be allocated (512 MiB), and a larger one an error that
    // says so rather than std::bad_alloc.
    if (replay != 0 && (replay_capacity < 1 || replay_capacity > max_replay_capacity)) {
      throw std::invalid_argument(
          "replay_capacity must be in 1 .. 2^24 updates (32 bytes each, per episode context), "
          "not " +
          std::to_string(replay_capacity));
    }
    exploration.validate();
    arbitration.validate();
    merge.validate();
    if (const std::optional<SettingError> error = conflict()) {
      throw std::invalid_argument(conflict_message(*error));
    }
  }

 private:
  // A conflict in this API's terms (the fields'), for validate().
  std::string conflict_message(const SettingError& error) const {
    switch (error.rule) {
      case SettingRule::needs_statistics:
        return "merging needs the arbitration statistics: their judgements and thresholds "
               "decide which states to merge (set arbitration.enabled too)";
      case SettingRule::needs_q_or_mean:
        if (error.setting == Setting::replay) {
          return "replay needs the q or the mean learner, not " +
                 std::string(learner_name(learner.kind)) +
                 ": its target bootstraps on the agent's choice when the update was made, which "
                 "replay does not keep";
        }
        return "relabelling needs the q or the mean learner, not " +
               std::string(learner_name(learner.kind)) +
               ": its target bootstraps on the agent's choice in the real next state, which is "
               "not the relabelled transition's";
      case SettingRule::excludes_merge:
        if (error.setting == Setting::replay) {
          return "replay with merging on: merged modules are not replayed (turn one of them off)";
        }
        return "relabelling with merging on: merged modules are not relabelled (turn one of "
               "them off)";
      case SettingRule::excludes_statistics:
        return "replay with the arbitration statistics on: the statistics judge the steps as "
               "they are taken, and a replayed update is none (turn one of them off)";
      default:
        return "the arbitration statistics need a gamma below 1: they judge a module's values "
               "against max |r| / (1 - gamma), which gamma 1 leaves unbounded";
    }
  }
};

}  // namespace rewardc
