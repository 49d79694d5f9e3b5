// The dynamic agent as `rewardc run` builds it and loads its checkpoint, with run's errors:
// what run and explain share, so that a checkpoint explained is the agent run trained.
#pragma once

#include <optional>
#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "driver/run_training.hpp"
#include "rewardc/agent_config.hpp"
#include "rewardc/observation_layout.hpp"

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

// Loads `path` into the agent, refusing a checkpoint of another spec, a truncated or corrupted
// file; false after printing the one-line error (`checkpoint 'PATH': ...`).
bool load_agent(Agent& agent, const std::string& path, const analyzer::Model& model,
                const analyzer::Decomposition& decomposition);

}  // namespace rewardc::driver::run_detail
