// Fitting a built-in environment to the spec and seeding its episodes, so that agent and
// environment agree and a run's randomness is reproducible.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "analyzer/model/model.hpp"
#include "driver/run_options.hpp"
#include "driver/run_summary.hpp"
#include "rewardc/environment.hpp"
#include "rewardc/rng.hpp"

namespace rewardc::driver::run_detail {

struct BuiltEnvironment {
  AnyEnvironment env;
  Json config;              // the configuration, for the JSON summary
  std::string description;  // and for the text one
  std::string reward;       // what the environment's own reward pays, for the text summary
};

// The named environment, configured to fit the spec where it can be: the grid world takes
// its size from x's domain (else the const SIZE) and its goal count from the `visited` slots
// (else the const N). Throws std::invalid_argument for a configuration it cannot lay out.
BuiltEnvironment build_environment(const RunOptions& options, const analyzer::Model& model);

// Why the environment's actions cannot be the spec's, naming the first that differs.
std::optional<std::string> action_mismatch(const analyzer::Model& model, const AnyEnvironment& env);

// Where the episodes' randomness comes from. In a fixed world every episode resets with the
// run's seed. In a random one, the training episode that begins at agent step t resets with a
// mix of the seed and t: new for every episode, and for a run continued from a checkpoint
// (its steps go on counting); the greedy evaluation uses seeds 0 .. K-1, the same for every
// run, so that runs compare. Neither is related to the agent's own stream.
struct Seeding {
  bool fixed_world = false;
  std::uint64_t seed = 0;

  std::uint64_t training(std::uint64_t step) const {
    if (fixed_world) {
      return seed;
    }
    SplitMix64 mix(seed ^ (step * 0xd1b54a32d192ed03ULL));
    return mix.next();
  }
  std::uint64_t evaluation(std::int64_t episode) const {
    return fixed_world ? seed : static_cast<std::uint64_t>(episode);
  }
};

}  // namespace rewardc::driver::run_detail
