// How a checkpoint's agent was trained (checkpoint format version 4; 5 adds replay): the
// settings beside the spec that give its values their meaning, so that whoever loads it can say
// how it differs.
#pragma once

#include <array>
#include <charconv>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "rewardc/agent_config.hpp"

namespace rewardc {

// Merging as the front ends name it: off, auto (merged modules grow along the transitions
// they decide) or detected (only where detection marks).
enum class MergeRecord : std::uint8_t { off, grow, detected };
inline constexpr std::array<std::string_view, 3> merge_record_names = {"off", "auto", "detected"};

struct TrainingRecord {
  ArbiterKind arbiter = ArbiterKind::greatest_mass;
  LearnerConfig learner;
  ExplorationConfig exploration;
  MergeRecord merge = MergeRecord::off;
  bool relabel = false;
  // Replay's passes (AgentConfig::replay). A version 4 file does not hold it and reads as 0: no
  // front end could replay when version 4 was current.
  std::int32_t replay = 0;
  // What an AgentConfig does not hold: whether the decomposition was the approximate one, and
  // a fingerprint of the spec's reward alone. Nothing when the writer did not know (an agent
  // saved with the three-argument save_checkpoint).
  std::optional<bool> approximate;
  std::optional<std::uint64_t> reward_fingerprint;
};

// What the agent's configuration says; the front ends add approximate and the reward.
inline TrainingRecord training_record(const AgentConfig& config) {
  TrainingRecord r;
  r.arbiter = config.arbiter;
  r.learner = config.learner;
  r.exploration = config.exploration;
  r.merge = !config.merge.enabled ? MergeRecord::off
            : config.merge.grow   ? MergeRecord::grow
                                  : MergeRecord::detected;
  r.relabel = config.relabel;
  r.replay = config.replay;
  return r;
}

namespace training_record_detail {

// The shortest text that reads back as `v`, as the command line would take it.
inline std::string number(double v) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v);
  return error == std::errc{} ? std::string(buffer, end) : std::string("?");
}

inline std::string step_size(const LearnerConfig& l) {
  return l.step_size == StepSizeKind::inverse_visits ? std::string("1/n") : number(l.alpha);
}

inline std::string schedule(const Schedule& s) {
  switch (s.kind) {
    case ScheduleKind::constant:
      return number(s.start);
    case ScheduleKind::linear:
      return number(s.start) + " to " + number(s.end) + " over " + std::to_string(s.steps) +
             " steps";
    case ScheduleKind::exponential:
      return number(s.start) + " decaying by " + number(s.decay) + " a step to " + number(s.end);
  }
  return "?";
}

inline bool same(const Schedule& a, const Schedule& b) {
  return a.kind == b.kind && a.start == b.start && a.end == b.end &&
         (a.kind != ScheduleKind::linear || a.steps == b.steps) &&
         (a.kind != ScheduleKind::exponential || a.decay == b.decay);
}

// Epsilon's value or schedule (`0.1`, `1 to 0.1 over 1000 steps`), or Boltzmann's temperature.
inline std::string exploration_text(const ExplorationConfig& e) {
  return e.kind == ExplorationKind::boltzmann ? "Boltzmann temperature " + schedule(e.parameter)
                                              : schedule(e.parameter);
}

inline std::string on_off(bool on) {
  return on ? "on" : "off";
}

}  // namespace training_record_detail

// One setting in which a checkpoint's training and an agent differ: `setting` as a user
// names it (`gamma`, `arbiter`), each side's value as text (`0.9`, `nearest_neighbor`).
struct TrainingDifference {
  std::string setting;
  std::string recorded;
  std::string current;
};

// The settings in which `recorded` (a checkpoint's) and `current` (an agent's) differ, in the
// record's order; a side that did not record approximate or the reward is not compared there.
// The reward comes as setting "reward" with the two fingerprints in hexadecimal.
inline std::vector<TrainingDifference> training_differences(const TrainingRecord& recorded,
                                                            const TrainingRecord& current) {
  using namespace training_record_detail;
  std::vector<TrainingDifference> out;
  auto differ = [&](bool differs, std::string setting, std::string a, std::string b) {
    if (differs) {
      out.push_back({std::move(setting), std::move(a), std::move(b)});
    }
  };
  const LearnerConfig& a = recorded.learner;
  const LearnerConfig& b = current.learner;
  differ(a.kind != b.kind, "learner", std::string(learner_name(a.kind)),
         std::string(learner_name(b.kind)));
  differ(recorded.arbiter != current.arbiter, "arbiter",
         std::string(arbiter_name(recorded.arbiter)), std::string(arbiter_name(current.arbiter)));
  differ(
      a.step_size != b.step_size || (a.step_size == StepSizeKind::constant && a.alpha != b.alpha),
      "alpha", step_size(a), step_size(b));
  differ(a.gamma != b.gamma, "gamma", number(a.gamma), number(b.gamma));
  const ExplorationConfig& x = recorded.exploration;
  const ExplorationConfig& y = current.exploration;
  const bool both_epsilon =
      x.kind == ExplorationKind::epsilon_greedy && y.kind == ExplorationKind::epsilon_greedy;
  differ(x.kind != y.kind || !same(x.parameter, y.parameter),
         both_epsilon ? "epsilon" : "exploration", exploration_text(x), exploration_text(y));
  differ(recorded.merge != current.merge, "merge",
         std::string(merge_record_names[std::size_t(recorded.merge)]),
         std::string(merge_record_names[std::size_t(current.merge)]));
  differ(recorded.relabel != current.relabel, "relabel", on_off(recorded.relabel),
         on_off(current.relabel));
  differ(recorded.replay != current.replay, "replay", std::to_string(recorded.replay),
         std::to_string(current.replay));
  if (recorded.approximate && current.approximate) {
    differ(*recorded.approximate != *current.approximate, "approximate",
           on_off(*recorded.approximate), on_off(*current.approximate));
  }
  if (recorded.reward_fingerprint && current.reward_fingerprint) {
    auto hex = [](std::uint64_t v) {
      char buffer[17];
      const auto [end, error] = std::to_chars(buffer, buffer + sizeof buffer, v, 16);
      return "0x" + std::string(buffer, error == std::errc{} ? end : buffer);
    };
    differ(*recorded.reward_fingerprint != *current.reward_fingerprint, "reward",
           hex(*recorded.reward_fingerprint), hex(*current.reward_fingerprint));
  }
  return out;
}

}  // namespace rewardc
