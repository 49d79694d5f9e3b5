// The dynamic agent as `rewardc run` builds it and loads its checkpoint, with run's errors:
// what run and explain share, so that a checkpoint explained is the agent run trained.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "driver/run_training.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/agent_config.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/training_record.hpp"

namespace rewardc::driver::run_detail {

// The agent checked against an environment's layout, from settings already checked (with
// check_settings, against the decomposition too). Nothing, after printing the one-line error,
// when it cannot be built: a layout that does not match is `--env NAME: ...` (with `env_name`),
// anything else the agent refuses is the spec's (`SPEC: ...`).
std::optional<Agent> build_agent(const analyzer::Model& model,
                                 const analyzer::Decomposition& decomposition,
                                 const ObservationLayout& environment_layout,
                                 const AgentConfig& config, const std::string& spec_path,
                                 const std::string& env_name);

// What a checkpoint of this agent records of its training: its configuration, whether the
// decomposition is the approximate one, and the fingerprint of the spec's own reward.
TrainingRecord training_record(const AgentConfig& config, const Analyzed& analyzed);

// How a front end names the approximate decomposition in a hint: `--approximate` and
// `without --approximate`, or Python's `approximate=True` and `approximate=False`.
struct ApproximateSpelling {
  std::string_view on;
  std::string_view off;
};
inline constexpr ApproximateSpelling command_line_approximate{"with --approximate",
                                                              "without --approximate"};

// Loads `path` into the agent, or the CheckpointError's message: a checkpoint of another spec
// (with a hint naming `approximate` when the file records the other decomposition), a
// truncated or corrupted file.
struct LoadOutcome {
  std::optional<CheckpointInfo> info;  // nothing when refused
  std::string error;
};
LoadOutcome load_checkpoint_into(Agent& agent, const std::string& path, const Analyzed& analyzed,
                                 const ApproximateSpelling& spelling);

// One warning per way the checkpoint's recorded training differs from `current` (`checkpoint
// 'ck' was trained with gamma 0.9, this run uses 0.95`, `who` being "this run"), or one that
// it recorded none (versions 1 to 3).
std::vector<std::string> training_warnings(const std::string& path, const CheckpointInfo& info,
                                           const TrainingRecord& current, std::string_view who,
                                           const ApproximateSpelling& spelling);

// run's load: the agent loaded, or false after printing the one-line error (`checkpoint
// 'PATH': ...`); each training warning printed (`rewardc: warning: ...`).
bool load_agent(Agent& agent, const std::string& path, const Analyzed& analyzed,
                const TrainingRecord& current);

}  // namespace rewardc::driver::run_detail
