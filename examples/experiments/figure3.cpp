// Figure 3: simple driving (SID), nearest neighbor against greatest mass. The average
// cumulative reward per step over training, in the world with road and obstacles (no lights)
// and in the lights-only world; the agent is the one rewardc_add_agent() generated from
// examples/sid.rwd.
#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/sid.hpp>

#include "experiments.hpp"
#include "sid_agent.hpp"

namespace rewardc::experiments {

namespace {

constexpr std::uint64_t sid_agent_stream = 4;
constexpr std::uint64_t sid_episode_stream = 2;

struct World {
  std::string name;
  SidConfig config;
};

std::vector<World> worlds() {
  SidConfig obstacles;
  obstacles.lights = false;
  SidConfig lights;
  lights.obstacles = false;
  return {{"obstacles", obstacles}, {"lights", lights}};
}

constexpr const char* run_header = "world,arbiter,seed,steps,average_reward_per_step\n";

// One run: trains the agent for options.steps steps; at every options.steps / points steps
// the cumulative reward so far divided by the steps so far (exploration included, as the
// paper plots it).
std::string run_one(const World& world, ArbiterKind arbiter, bool merging, std::uint64_t seed,
                    const Figure3Options& options) {
  SidWorld env(world.config);
  AgentConfig config = base_config(options.sweep, seed, sid_agent_stream);
  config.arbiter = arbiter;
  // Merging with the runtime's defaults, as `rewardc run --merge auto` (docs/merging.md).
  config.arbitration.enabled = merging;
  config.merge.enabled = merging;
  const std::string curve = merging ? fmt::format("{}+merging", arbiter_name(arbiter))
                                    : std::string(arbiter_name(arbiter));
  sid_agent::Agent agent(sid_agent::Modules{}, env.layout(), config);
  Rng episodes(seed, sid_episode_stream);
  std::int32_t action = agent.begin_episode(env.reset(episodes.next()));
  const std::uint64_t every = std::max<std::uint64_t>(1, options.steps / options.points);
  double total = 0;
  std::string text = run_header;
  for (std::uint64_t t = 1; t <= options.steps; ++t) {
    const StepResult r = env.step(action);
    total += r.reward;
    action = agent.observe(r.observation, r.terminated);
    if (r.terminated || r.truncated) {
      action = agent.begin_episode(env.reset(episodes.next()));
    }
    if (t % every == 0 || t == options.steps) {
      text += fmt::format("{},{},{},{},{}\n", world.name, curve, seed, t, exact(total / double(t)));
    }
  }
  return text;
}

}  // namespace

void figure3(const Figure3Options& options) {
  if (options.steps == 0 || options.points == 0) {
    throw std::invalid_argument("--steps and --points must be positive");
  }
  if (options.merge != "off" && options.merge != "auto") {
    throw std::invalid_argument("--merge must be off or auto");
  }
  std::vector<bool> merge_settings{false};
  if (options.merge == "auto") {
    merge_settings.push_back(true);
  }
  std::vector<Run> runs;
  for (const World& world : worlds()) {
    for (bool merging : merge_settings) {
      for (ArbiterKind arbiter : {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass}) {
        for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
          runs.push_back({fmt::format("{}_{}{}_s{:03}", world.name, arbiter_name(arbiter),
                                      merging ? "_merging" : "", s),
                          [world, arbiter, merging, s, &options] {
                            return run_one(world, arbiter, merging, std::uint64_t(s), options);
                          }});
        }
      }
    }
  }
  const std::string settings =
      fmt::format("{} steps={} points={}{}", options.sweep.learning_settings(), options.steps,
                  options.points, options.merge == "auto" ? " merge=auto" : "");
  auto contents = run_sweep("figure3", runs, options.sweep, settings);
  if (!contents) {
    return;
  }
  // One point per (world, arbiter, steps): the average reward per step over the seeds.
  write_curve_csvs("figure3", run_header, *contents, {0, 1, 3}, 4, "world,arbiter,steps",
                   options.sweep);
}

}  // namespace rewardc::experiments
