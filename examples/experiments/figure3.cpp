// Figure 3: simple driving (SID), nearest neighbor against greatest mass. The average
// cumulative reward per step over training, in the world with road and obstacles (no lights)
// and in the lights-only world, under the passing rules (examples/sid_passing.rwd) and the
// paper's literal reward (examples/sid.rwd); each agent is the one rewardc_add_agent()
// generated from its rules' spec. Besides the reward, each run counts how the car drives:
// the steps that advance it (and the forward moves among them, and the rows advanced), the
// steps that do not, the steps that end in a light's row, the lights met on red, the steps
// that end on an obstacle or off the road, the jumps. Two scripted drivers give the reference
// lines.
#include <algorithm>
#include <cmath>
#include <map>
#include <span>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/sid.hpp>

#include "experiments.hpp"
#include "sid_agent.hpp"
#include "sid_passing_agent.hpp"
#include "statistics.hpp"

namespace rewardc::experiments {

namespace {

constexpr std::uint64_t sid_agent_stream = 4;
constexpr std::uint64_t sid_episode_stream = 2;

struct World {
  std::string name;   // obstacles | lights
  std::string rules;  // passing | literal
  SidConfig config;
};

std::vector<World> worlds(const std::string& rules) {
  std::vector<World> list;
  for (const char* name : {"passing", "literal"}) {
    if (rules != "both" && rules != name) {
      continue;
    }
    const SidRules kind = std::string(name) == "passing" ? SidRules::passing : SidRules::literal;
    SidConfig obstacles;
    obstacles.rules = kind;
    obstacles.lights = false;
    SidConfig lights;
    lights.rules = kind;
    lights.obstacles = false;
    list.push_back({"obstacles", name, obstacles});
    list.push_back({"lights", name, lights});
  }
  return list;
}

// The value columns start at column 5.
constexpr const char* run_header =
    "world,rules,arbiter,seed,steps,average_reward_per_step,window_reward_per_step,still_share,"
    "light_row_share,red_share,obstacle_share,sidewalk_share,jump_share,advance_share,"
    "forward_share,rows_per_step\n";
constexpr std::size_t first_value_column = 5;
constexpr std::size_t value_columns = 11;

bool advances(std::int32_t action) {
  return action == static_cast<std::int32_t>(SidAction::forward) ||
         action == static_cast<std::int32_t>(SidAction::jump_left) ||
         action == static_cast<std::int32_t>(SidAction::jump_right);
}

// The rows an action advances the car, as SidWorld::step moves it: forward one, a jump two,
// except that under the passing rules a jump cannot carry the car over a light's row
// (`light_before`: the rows to the next light before the step, -1 without lights).
std::int32_t rows_advanced(std::int32_t action, const World& world, std::int32_t light_before) {
  if (!advances(action)) {
    return 0;
  }
  const std::int32_t rows = action == static_cast<std::int32_t>(SidAction::forward) ? 1 : 2;
  if (world.config.rules == SidRules::passing && light_before > 0) {
    return std::min(rows, light_before);
  }
  return rows;
}

// What a run counts, cumulative from its first step.
struct Counts {
  double reward = 0;
  std::uint64_t still = 0;      // steps whose action did not advance the car (stay, turns)
  std::uint64_t light_row = 0;  // steps that ended in a light's row (light_dist = 0)
  std::uint64_t lights = 0;     // lights the car left behind (passed, or jumped over)
  std::uint64_t red = 0;        // of those, the ones it arrived at on red
  std::uint64_t obstacle = 0;   // steps that ended on an obstacle
  std::uint64_t sidewalk = 0;   // steps that ended off the road
  std::uint64_t jumps = 0;      // steps whose action was a jump
  std::uint64_t forward = 0;    // steps whose action was forward
  std::uint64_t rows = 0;       // rows advanced
};

// Whether the curve has a point at step t: every `every` steps, and every `horizon_every` steps
// up to the horizon (the paper's axis), and the last step.
bool is_point(std::uint64_t t, const Figure3Options& options) {
  const std::uint64_t every = std::max<std::uint64_t>(1, options.steps / options.points);
  const std::uint64_t horizon_every = std::max<std::uint64_t>(
      1, options.horizon / std::max<std::uint64_t>(1, options.horizon_points));
  return t % every == 0 || t == options.steps ||
         (options.horizon_points > 0 && t <= options.horizon && t % horizon_every == 0);
}

// One run of `steps` steps: `begin(observation)` gives the first action of each episode,
// `next(observation, terminated)` each later one. At each point the cumulative reward so far
// divided by the steps so far (exploration included, as the paper plots it), the reward per
// step since the previous point, and the shares of Counts.
template <class Begin, class Next>
std::string drive(const World& world, const std::string& curve, std::uint64_t seed,
                  const Figure3Options& options, SidWorld& env, Begin begin, Next next) {
  Rng episodes(seed, sid_episode_stream);
  std::int32_t action = begin(env.reset(episodes.next()));
  Counts counts;
  double window_reward = 0;
  std::uint64_t window_start = 0;
  std::string text = run_header;
  for (std::uint64_t t = 1; t <= options.steps; ++t) {
    const std::int32_t light_before = env.light_distance();
    const StepResult r = env.step(action);
    counts.reward += r.reward;
    window_reward += r.reward;
    counts.still += advances(action) ? 0 : 1;
    const bool in_light_row = r.observation[19] == 0 && r.observation[18] != 0;
    counts.light_row += in_light_row ? 1 : 0;
    counts.obstacle += r.observation[12] != 0 ? 1 : 0;  // obst[0][0]
    counts.sidewalk += r.observation[3] == 0 ? 1 : 0;   // road[0][0]
    counts.jumps +=
        advances(action) && action != static_cast<std::int32_t>(SidAction::forward) ? 1 : 0;
    counts.forward += action == static_cast<std::int32_t>(SidAction::forward) ? 1 : 0;
    const std::int32_t rows = rows_advanced(action, world, light_before);
    counts.rows += std::uint64_t(rows);
    // Where the world shows how far the car went (the light came closer), it must agree.
    if (light_before >= 0 && env.light_distance() <= light_before &&
        light_before - env.light_distance() != rows) {
      throw std::logic_error("figure3: rows_advanced disagrees with SidWorld::step");
    }
    if (in_light_row && advances(action) && light_before > 0 &&
        static_cast<SidLight>(r.observation[18]) == SidLight::red) {
      ++counts.red;  // arrived in the row on red (the light is counted when left behind)
    }
    if (light_before >= 0 && env.light_distance() > light_before) {
      ++counts.lights;  // the light was passed: a new one was placed beyond it
    }
    action = next(r.observation, r.terminated);
    if (r.terminated || r.truncated) {
      action = begin(env.reset(episodes.next()));
    }
    if (is_point(t, options)) {
      const double steps = double(t);
      text += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", world.name, world.rules, curve, seed,
          t, exact(counts.reward / steps), exact(window_reward / double(t - window_start)),
          exact(double(counts.still) / steps), exact(double(counts.light_row) / steps),
          counts.lights == 0 ? std::string("nan")
                             : exact(double(counts.red) / double(counts.lights)),
          exact(double(counts.obstacle) / steps), exact(double(counts.sidewalk) / steps),
          exact(double(counts.jumps) / steps), exact(1 - double(counts.still) / steps),
          exact(double(counts.forward) / steps), exact(double(counts.rows) / steps));
      window_reward = 0;
      window_start = t;
    }
  }
  return text;
}

// A learning run: the agent generated from the rules' spec.
template <class Agent, class Modules>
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
  Agent agent(Modules{}, env.layout(), config);
  return drive(
      world, curve, seed, options, env,
      [&](std::span<const std::int32_t> observation) { return agent.begin_episode(observation); },
      [&](std::span<const std::int32_t> observation, bool terminated) {
        return agent.observe(observation, terminated);
      });
}

// The scripted references (no learning, no exploration): always_forward drives straight on;
// stop_on_red drives straight on but stays one row before a light while it shows red.
std::string run_reference(const World& world, const std::string& policy, std::uint64_t seed,
                          const Figure3Options& options) {
  SidWorld env(world.config);
  const auto choose = [&] {
    const bool wait =
        policy == "stop_on_red" && env.light_distance() == 1 && env.light_color() == SidLight::red;
    return static_cast<std::int32_t>(wait ? SidAction::stay : SidAction::forward);
  };
  return drive(
      world, policy, seed, options, env, [&](std::span<const std::int32_t>) { return choose(); },
      [&](std::span<const std::int32_t>, bool) { return choose(); });
}

// OUT/figure3_runs.csv (every run's rows) and OUT/figure3.csv: per (world, rules, arbiter,
// steps) the mean of the average reward per step over the seeds with its 95% percentile
// bootstrap interval, its quartiles, and the means (with intervals for the reward per step
// since the previous point) of the other columns; OUT/figure3_paired.csv: greatest mass minus
// nearest neighbor seed by seed, with its interval and the seeds where greatest mass is ahead,
// and the same difference for the reward per step since the previous point.
void write_csvs(const std::vector<std::string>& contents, const SweepOptions& options) {
  std::string all = run_header;
  std::vector<std::string> keys;
  std::vector<std::array<std::vector<double>, value_columns>> values;
  std::map<std::string, std::size_t> index;
  for (const std::string& text : contents) {
    all += text.substr(text.find('\n') + 1);
    for (const auto& row : parse_csv(text, true)) {
      const std::string key =
          fmt::format("{},{},{},{}", row.at(0), row.at(1), row.at(2), row.at(4));
      auto [it, added] = index.try_emplace(key, keys.size());
      if (added) {
        keys.push_back(key);
        values.emplace_back();
      }
      for (std::size_t c = 0; c < value_columns; ++c) {
        values[it->second][c].push_back(std::stod(row.at(first_value_column + c)));
      }
    }
  }
  const auto mean_of = [](const std::vector<double>& v) {
    double total = 0;
    std::size_t n = 0;
    for (double x : v) {
      if (!std::isnan(x)) {
        total += x;
        ++n;
      }
    }
    return n == 0 ? std::nan("") : total / double(n);
  };
  std::string summary = fmt::format(
      "world,rules,arbiter,steps,mean,ci_low,ci_high,q1,median,q3,window_mean,window_ci_low,"
      "window_ci_high,still_share,light_row_share,red_share,obstacle_share,sidewalk_share,jump_"
      "share,advance_share,forward_share,rows_per_step,seeds,"
      "{}\n",
      learning_columns);
  const std::string learning = learning_values(options);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const auto& v = values[k];
    const Interval average = bootstrap_mean(v[0]);
    const Interval window = bootstrap_mean(v[1]);
    const Quartiles q = quartiles(v[0]);
    const auto shown = [](double x) { return std::isnan(x) ? std::string("nan") : exact(x); };
    summary += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", keys[k],
        exact(average.estimate), exact(average.low), exact(average.high), exact(q.q1),
        exact(q.median), exact(q.q3), exact(window.estimate), exact(window.low), exact(window.high),
        shown(mean_of(v[2])), shown(mean_of(v[3])), shown(mean_of(v[4])), shown(mean_of(v[5])),
        shown(mean_of(v[6])), shown(mean_of(v[7])), shown(mean_of(v[8])), shown(mean_of(v[9])),
        shown(mean_of(v[10])), v[0].size(), learning);
  }
  // Paired: greatest mass minus nearest neighbor, seed by seed (both drive the same episode
  // seeds), per (world, rules, steps), for the plain arbiters and for them with merging.
  std::string paired = fmt::format(
      "world,rules,merging,steps,difference,ci_low,ci_high,greatest_mass_ahead,window_difference,"
      "window_ci_low,window_ci_high,seeds,{}\n",
      learning_columns);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const auto fields = parse_csv("\n" + keys[k] + "\n", true).at(0);
    const bool merging = fields[2] == "nearest_neighbor+merging";
    if (fields[2] != "nearest_neighbor" && !merging) {
      continue;
    }
    const std::string other =
        fmt::format("{},{},{},{}", fields[0], fields[1],
                    merging ? "greatest_mass+merging" : "greatest_mass", fields[3]);
    const auto found = index.find(other);
    if (found == index.end() || values[found->second][0].size() != values[k][0].size()) {
      continue;
    }
    std::vector<double> difference;
    std::vector<double> window_difference;
    std::size_t ahead = 0;
    for (std::size_t i = 0; i < values[k][0].size(); ++i) {
      difference.push_back(values[found->second][0][i] - values[k][0][i]);
      window_difference.push_back(values[found->second][1][i] - values[k][1][i]);
      ahead += difference.back() > 0 ? 1 : 0;
    }
    const Interval d = bootstrap_mean(difference);
    const Interval w = bootstrap_mean(window_difference);
    paired += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{}\n", fields[0], fields[1],
                          merging ? 1 : 0, fields[3], exact(d.estimate), exact(d.low),
                          exact(d.high), ahead, exact(w.estimate), exact(w.low), exact(w.high),
                          difference.size(), learning);
  }
  const auto runs_csv = options.out / "figure3_runs.csv";
  const auto summary_csv = options.out / "figure3.csv";
  const auto paired_csv = options.out / "figure3_paired.csv";
  write_atomically(runs_csv, all);
  write_atomically(summary_csv, summary);
  write_atomically(paired_csv, paired);
  std::printf("%s\n%s\n%s\n", summary_csv.c_str(), paired_csv.c_str(), runs_csv.c_str());
}

}  // namespace

void figure3(const Figure3Options& options) {
  if (options.steps == 0 || options.points == 0) {
    throw std::invalid_argument("--steps and --points must be positive");
  }
  if (options.merge != "off" && options.merge != "auto") {
    throw std::invalid_argument("--merge must be off or auto");
  }
  if (options.rules != "passing" && options.rules != "literal" && options.rules != "both") {
    throw std::invalid_argument("--rules must be passing, literal or both");
  }
  std::vector<bool> merge_settings{false};
  if (options.merge == "auto") {
    merge_settings.push_back(true);
  }
  std::vector<Run> runs;
  for (const World& world : worlds(options.rules)) {
    for (const char* policy : {"always_forward", "stop_on_red"}) {
      for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
        runs.push_back({fmt::format("{}_{}_{}_s{:03}", world.name, world.rules, policy, s),
                        [world, policy, s, &options] {
                          return run_reference(world, policy, std::uint64_t(s), options);
                        }});
      }
    }
    for (bool merging : merge_settings) {
      for (ArbiterKind arbiter : {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass}) {
        for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
          runs.push_back(
              {fmt::format("{}_{}_{}{}_s{:03}", world.name, world.rules, arbiter_name(arbiter),
                           merging ? "_merging" : "", s),
               [world, arbiter, merging, s, &options] {
                 return world.rules == "passing"
                            ? run_one<sid_passing_agent::Agent, sid_passing_agent::Modules>(
                                  world, arbiter, merging, std::uint64_t(s), options)
                            : run_one<sid_agent::Agent, sid_agent::Modules>(
                                  world, arbiter, merging, std::uint64_t(s), options);
               }});
        }
      }
    }
  }
  const std::string settings = fmt::format(
      "{} steps={} points={} horizon={} horizon_points={} rules={}{}",
      options.sweep.learning_settings(), options.steps, options.points, options.horizon,
      options.horizon_points, options.rules, options.merge == "auto" ? " merge=auto" : "");
  auto contents = run_sweep("figure3", runs, options.sweep, settings);
  if (!contents) {
    return;
  }
  write_csvs(*contents, options.sweep);
}

}  // namespace rewardc::experiments
