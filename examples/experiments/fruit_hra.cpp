// Fruit collection mini under Hybrid Reward Architecture's protocol (van Seijen et al. 2017):
// 200 training episodes, 5 greedy evaluation episodes before each and after the last, each
// evaluation episode's steps against its exact optimal tour. Every agent is first tuned on a
// grid of step sizes and exploration rates, on selection seeds, then run at its best setting
// on the seeds reported.
#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/fruit.hpp>

#include "experiments.hpp"
#include "figure1_criterion.hpp"
#include "fruit_agent.hpp"
#include "fruit_relabel_agent.hpp"
#include "statistics.hpp"

namespace rewardc::experiments {

namespace {

constexpr std::uint64_t agent_stream = 4;
constexpr std::uint64_t training_stream = 5;  // the training episodes' layouts
constexpr std::uint64_t eval_stream = 6;      // the evaluation episodes' layouts
constexpr std::uint64_t tie_stream = 7;       // greedy ties during evaluation
// Selection seeds are these plus 1 .. --selection-seeds: never among the reported 1 .. --seeds.
constexpr std::uint64_t selection_seed_base = 100'000;

struct HraAgent {
  std::string name;
  ArbiterKind arbiter = ArbiterKind::nearest_neighbor;
  LearnerKind learner = LearnerKind::q_learning;
  bool hra_settings = false;  // HRA's own: alpha 0.001, epsilon 1, not tuned
  bool reference = false;     // HraReference instead of rewardc's agent
  // rewardc's agent of examples/fruit_relabel.rwd, relabelling (AgentConfig::relabel): each
  // fruit's module learns from every transition as if its fruit were present, as HRA's heads
  // do, on the world's visited sensors.
  bool relabel = false;
  // Backward passes over each training episode's updates when it ends (AgentConfig::replay).
  std::int32_t replay = 0;
};

// Hybrid Reward Architecture's tabular agent written out by hand from its paper, as the
// reference rewardc's agents are measured against on the same layouts: one head per fruit
// cell over the agent's position alone, each learning on every transition whether or not its
// fruit is present (reward 1 on entering its cell, where its episode ends), the mean target,
// and the greedy action on the sum of the heads of the fruits still on the board.
class HraReference {
 public:
  HraReference(const AgentConfig& config)
      : config_(config), rng_(config.seed, config.stream), q_(heads * cells * actions, 0.0) {}

  std::int32_t begin_episode(std::span<const std::int32_t> obs) {
    cell_ = cell_of(obs);
    action_ = choose(obs, rng_);
    return action_;
  }
  std::int32_t observe(std::span<const std::int32_t> next, bool terminated) {
    const std::int32_t next_cell = cell_of(next);
    for (std::int32_t h = 0; h < heads; ++h) {
      const bool reached = next_cell == goal(h);
      double target = reached ? 1.0 : 0.0;
      if (!reached && !terminated) {
        double mean = 0;
        for (std::int32_t b = 0; b < actions; ++b) {
          mean += q(h, next_cell, b);
        }
        target += config_.learner.gamma * mean / actions;
      }
      double& value = q(h, cell_, action_);
      value += config_.learner.alpha * (target - value);
    }
    cell_ = next_cell;
    if (terminated) {
      return -1;
    }
    action_ = choose(next, rng_);
    return action_;
  }
  std::int32_t greedy(std::span<const std::int32_t> obs, Rng& ties) {
    std::array<double, actions> sum{};
    const std::int32_t cell = cell_of(obs);
    for (std::int32_t h = 0; h < heads; ++h) {
      if (obs[std::size_t(2 + h)] != 0 && obs[std::size_t(2 + heads + h)] == 0) {
        for (std::int32_t a = 0; a < actions; ++a) {
          sum[std::size_t(a)] += q(h, cell, a);
        }
      }
    }
    return argmax_random_tie(std::span<const double, actions>(sum), ties);
  }

 private:
  static constexpr std::int32_t heads = FruitWorld::fruit_count;
  static constexpr std::int32_t cells = FruitWorld::size * FruitWorld::size;
  static constexpr std::int32_t actions = 4;

  static std::int32_t cell_of(std::span<const std::int32_t> obs) {
    return obs[1] * FruitWorld::size + obs[0];
  }
  static std::int32_t goal(std::int32_t h) {
    const Cell c = FruitWorld::fruit_cells[std::size_t(h)];
    return c.y * FruitWorld::size + c.x;
  }
  double& q(std::int32_t h, std::int32_t cell, std::int32_t a) {
    return q_[std::size_t((h * cells + cell) * actions + a)];
  }
  std::int32_t choose(std::span<const std::int32_t> obs, Rng& rng) {
    const double epsilon = config_.exploration.parameter.start;
    if (rng.uniform() < epsilon) {
      return std::int32_t(rng.below(actions));
    }
    return greedy(obs, rng);
  }

  AgentConfig config_;
  Rng rng_;
  std::vector<double> q_;
  std::int32_t cell_ = 0;
  std::int32_t action_ = 0;
};

std::vector<HraAgent> agents() {
  std::vector<HraAgent> list;
  for (ArbiterKind arbiter : {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass}) {
    for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::sarsa,
                                LearnerKind::global_greedy, LearnerKind::mean}) {
      list.push_back(
          {fmt::format("{}_{}", arbiter_name(arbiter), learner_name(learner)), arbiter, learner});
    }
  }
  // Relabelling needs a learner whose target does not follow the agent's choice.
  for (ArbiterKind arbiter : {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass}) {
    for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::mean}) {
      list.push_back({fmt::format("{}_{}_relabel", arbiter_name(arbiter), learner_name(learner)),
                      arbiter, learner, false, false, true});
    }
  }
  list.push_back({"hra_configuration", ArbiterKind::greatest_mass, LearnerKind::mean, true});
  list.push_back({"hra_configuration_relabel", ArbiterKind::greatest_mass, LearnerKind::mean, true,
                  false, true});
  list.push_back({"hra_reference", ArbiterKind::greatest_mass, LearnerKind::mean, true, true});
  // Learning faster on HRA's task: the relabelled agents with each episode replayed once,
  // backward, when it ends; tuned like the others, and in HRA's configuration.
  for (ArbiterKind arbiter : {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass}) {
    for (LearnerKind learner : {LearnerKind::q_learning, LearnerKind::mean}) {
      list.push_back(
          {fmt::format("{}_{}_relabel_replay", arbiter_name(arbiter), learner_name(learner)),
           arbiter, learner, false, false, true, 1});
    }
  }
  list.push_back({"hra_configuration_relabel_replay", ArbiterKind::greatest_mass, LearnerKind::mean,
                  true, false, true, 1});
  list.push_back({"hra_configuration_replay", ArbiterKind::greatest_mass, LearnerKind::mean, true,
                  false, false, 1});
  return list;
}

constexpr double hra_alpha = 0.001;
constexpr double hra_epsilon = 1.0;

struct HraSetting {
  double alpha = 0;
  double epsilon = 0;
};

// The fewest steps that eat every fruit of the episode from its start (the fruit world has no
// walls, so Figure 1's exact shortest tour over grid distances applies).
std::int32_t optimal_tour(const FruitWorld& world) {
  std::vector<Cell> fruits;
  for (std::int32_t i = 0; i < FruitWorld::fruit_count; ++i) {
    if (world.present(i)) {
      fruits.push_back(FruitWorld::fruit_cells[std::size_t(i)]);
    }
  }
  return shortest_tour_exact(world.position(), fruits);
}

struct Evaluation {
  double fruits = 0;   // eaten per episode
  double steps = 0;    // per episode, the cap where the fruits were not all eaten
  double optimal = 0;  // the optimal tour per episode
  double ratio = 0;    // steps / optimal, per episode, averaged
};

constexpr const char* hra_run_header =
    "agent,alpha,epsilon,seed,episodes,fruits,steps,optimal,ratio\n";

template <class Agent>
std::string train(Agent& agent, const HraAgent& kind, HraSetting setting, std::uint64_t seed,
                  const FruitHraOptions& options) {
  const FruitConfig world_config{options.fruits, options.step_cap,
                                 kind.relabel ? FruitSensors::visited : FruitSensors::eaten};
  FruitWorld env(world_config);
  FruitWorld eval_env(world_config);
  Rng training(seed, training_stream);
  Rng layouts(seed, eval_stream);
  Rng ties(seed, tie_stream);
  std::string text = hra_run_header;
  const auto evaluate = [&](std::uint64_t episodes) {
    Evaluation total;
    for (std::int32_t k = 0; k < options.eval_episodes; ++k) {
      std::span<const std::int32_t> obs = eval_env.reset(layouts.next());
      const double optimal = optimal_tour(eval_env);
      for (;;) {
        const StepResult r = eval_env.step(agent.greedy(obs, ties));
        if (r.terminated || r.truncated) {
          break;
        }
        obs = r.observation;
      }
      total.fruits += eval_env.eaten_count();
      total.steps += eval_env.steps();
      total.optimal += optimal;
      total.ratio += eval_env.steps() / optimal;
    }
    const double n = options.eval_episodes;
    text += fmt::format("{},{},{},{},{},{},{},{},{}\n", kind.name, exact(setting.alpha),
                        exact(setting.epsilon), seed, episodes, exact(total.fruits / n),
                        exact(total.steps / n), exact(total.optimal / n), exact(total.ratio / n));
  };
  for (std::uint64_t e = 0; e < options.episodes; ++e) {
    evaluate(e);
    std::int32_t action = agent.begin_episode(env.reset(training.next()));
    for (;;) {
      const StepResult r = env.step(action);
      action = agent.observe(r.observation, r.terminated);
      if (r.terminated || r.truncated) {
        break;
      }
    }
  }
  evaluate(options.episodes);
  return text;
}

std::string run_one(const HraAgent& kind, HraSetting setting, std::uint64_t seed,
                    const FruitHraOptions& options) {
  AgentConfig config = base_config(options.sweep, seed, agent_stream);
  config.arbiter = kind.arbiter;
  config.learner.kind = kind.learner;
  config.learner.alpha = setting.alpha;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(setting.epsilon));
  config.replay = kind.replay;
  if (kind.reference) {
    HraReference agent(config);
    return train(agent, kind, setting, seed, options);
  }
  if (kind.relabel) {
    config.relabel = true;
    fruit_relabel_agent::Agent agent(fruit_relabel_agent::Modules{},
                                     fruit_relabel_agent::Task::layout(), config);
    return train(agent, kind, setting, seed, options);
  }
  fruit_agent::Agent agent(fruit_agent::Modules{}, fruit_agent::Task::layout(), config);
  return train(agent, kind, setting, seed, options);
}

// One run's result: the mean of its last `last` evaluations.
struct Final {
  double fruits = 0;
  double steps = 0;
  double ratio = 0;
};

Final final_of(const std::string& contents, std::int32_t last) {
  const auto rows = parse_csv(contents, true);
  const std::size_t n = std::min(rows.size(), std::size_t(last));
  Final f;
  for (std::size_t k = rows.size() - n; k < rows.size(); ++k) {
    f.fruits += std::stod(rows[k].at(5));
    f.steps += std::stod(rows[k].at(6));
    f.ratio += std::stod(rows[k].at(8));
  }
  f.fruits /= double(n);
  f.steps /= double(n);
  f.ratio /= double(n);
  return f;
}

std::string run_id(const std::string& name, HraSetting s, std::uint64_t seed) {
  // A run's file name: no dots, so the alpha 0.001 reads a0_001.
  std::string id = fmt::format("{}_a{}_e{}_s{:06}", name, exact(s.alpha), exact(s.epsilon), seed);
  std::replace(id.begin(), id.end(), '.', '_');
  return id;
}

std::string size_settings(const FruitHraOptions& o) {
  return fmt::format("gamma={} episodes={} eval_episodes={} last={} fruits={} step_cap={}",
                     exact(o.sweep.gamma), o.episodes, o.eval_episodes, o.last, o.fruits,
                     o.step_cap);
}

void append_runs(std::string& all, const std::vector<std::string>& contents) {
  for (const std::string& text : contents) {
    all += text.substr(text.find('\n') + 1);
  }
}

}  // namespace

void fruit_hra(const FruitHraOptions& options) {
  if (options.episodes == 0 || options.eval_episodes <= 0 || options.last <= 0 ||
      options.alphas.empty() || options.epsilons.empty()) {
    throw std::invalid_argument(
        "--episodes, --eval-episodes and --last must be positive, --alphas and --epsilons "
        "nonempty");
  }
  for (double a : options.alphas) {
    if (!(a > 0 && a <= 1)) {
      throw std::invalid_argument(fmt::format("--alphas {}: a step size must be in (0, 1]", a));
    }
  }
  const std::vector<HraAgent> all_agents = agents();

  // Selection: every tuned agent at every setting, on the selection seeds.
  std::vector<Run> grid_runs;
  std::vector<std::pair<std::size_t, HraSetting>> grid_points;  // (agent, setting) per point
  for (std::size_t k = 0; k < all_agents.size(); ++k) {
    if (all_agents[k].hra_settings) {
      continue;
    }
    for (double alpha : options.alphas) {
      for (double epsilon : options.epsilons) {
        const HraSetting setting{alpha, epsilon};
        grid_points.push_back({k, setting});
        for (std::int32_t s = 1; s <= options.selection_seeds; ++s) {
          const std::uint64_t seed = selection_seed_base + std::uint64_t(s);
          const HraAgent kind = all_agents[k];
          grid_runs.push_back({run_id(kind.name, setting, seed), [kind, setting, seed, &options] {
                                 return run_one(kind, setting, seed, options);
                               }});
        }
      }
    }
  }
  const std::string grid_settings = fmt::format(
      "{} alphas={} epsilons={} selection_seeds={}", size_settings(options),
      fmt::join(options.alphas, ","), fmt::join(options.epsilons, ","), options.selection_seeds);
  auto grid = run_sweep("fruit_hra_grid", grid_runs, options.sweep, grid_settings);
  if (!grid) {
    return;
  }
  // Each agent's best setting: the fewest steps per evaluation episode over the selection
  // seeds (an episode that leaves fruit counts the cap, so this also ranks by fruits).
  std::string grid_all = hra_run_header;
  append_runs(grid_all, *grid);
  std::string grid_csv = "agent,alpha,epsilon,seeds,fruits,steps,ratio,best\n";
  std::map<std::size_t, std::pair<HraSetting, double>> best;
  std::vector<Final> point_means(grid_points.size());
  for (std::size_t p = 0; p < grid_points.size(); ++p) {
    Final mean;
    for (std::int32_t s = 0; s < options.selection_seeds; ++s) {
      const Final f = final_of((*grid)[p * std::size_t(options.selection_seeds) + std::size_t(s)],
                               options.last);
      mean.fruits += f.fruits / options.selection_seeds;
      mean.steps += f.steps / options.selection_seeds;
      mean.ratio += f.ratio / options.selection_seeds;
    }
    point_means[p] = mean;
    const auto [k, setting] = grid_points[p];
    auto it = best.find(k);
    if (it == best.end() || mean.steps < it->second.second) {
      best[k] = {setting, mean.steps};
    }
  }
  for (std::size_t p = 0; p < grid_points.size(); ++p) {
    const auto [k, setting] = grid_points[p];
    const HraSetting chosen = best[k].first;
    const bool is_best = chosen.alpha == setting.alpha && chosen.epsilon == setting.epsilon;
    grid_csv +=
        fmt::format("{},{},{},{},{},{},{},{}\n", all_agents[k].name, exact(setting.alpha),
                    exact(setting.epsilon), options.selection_seeds, exact(point_means[p].fruits),
                    exact(point_means[p].steps), exact(point_means[p].ratio), is_best ? 1 : 0);
  }
  write_atomically(options.sweep.out / "fruit_hra_grid.csv", grid_csv);
  write_atomically(options.sweep.out / "fruit_hra_grid_runs.csv", grid_all);
  std::printf("%s\n", (options.sweep.out / "fruit_hra_grid.csv").c_str());

  // The report: every agent at its best setting (HRA's configuration at its own), on the
  // reported seeds.
  std::vector<Run> runs;
  std::vector<HraSetting> chosen(all_agents.size());
  std::string chosen_text;
  for (std::size_t k = 0; k < all_agents.size(); ++k) {
    chosen[k] = all_agents[k].hra_settings ? HraSetting{hra_alpha, hra_epsilon} : best[k].first;
    chosen_text += fmt::format(" {}:{}/{}", all_agents[k].name, exact(chosen[k].alpha),
                               exact(chosen[k].epsilon));
    for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
      const HraAgent kind = all_agents[k];
      const HraSetting setting = chosen[k];
      runs.push_back({run_id(kind.name, setting, std::uint64_t(s)), [kind, setting, s, &options] {
                        return run_one(kind, setting, std::uint64_t(s), options);
                      }});
    }
  }
  auto contents = run_sweep("fruit_hra", runs, options.sweep,
                            size_settings(options) + " chosen=" + chosen_text.substr(1));
  if (!contents) {
    return;
  }
  std::string all = hra_run_header;
  append_runs(all, *contents);
  std::string summary =
      "agent,alpha,epsilon,gamma,seeds,fruits,fruits_low,fruits_high,steps,steps_low,steps_high,"
      "ratio,ratio_low,ratio_high,vs_reference,vs_reference_low,vs_reference_high\n";
  std::string curve = "agent,episodes,steps,steps_low,steps_high,fruits\n";
  const auto seeds = std::size_t(options.sweep.seeds);
  // The reference's steps per seed: each agent's are compared with them seed by seed (both
  // saw the same training and evaluation layouts).
  std::vector<double> reference_steps;
  for (std::size_t k = 0; k < all_agents.size(); ++k) {
    if (all_agents[k].reference) {
      for (std::size_t s = 0; s < seeds; ++s) {
        reference_steps.push_back(final_of((*contents)[k * seeds + s], options.last).steps);
      }
    }
  }
  for (std::size_t k = 0; k < all_agents.size(); ++k) {
    std::vector<double> fruits, steps, ratio;
    std::vector<std::vector<std::vector<std::string>>> per_seed;
    for (std::size_t s = 0; s < seeds; ++s) {
      const std::string& text = (*contents)[k * seeds + s];
      const Final f = final_of(text, options.last);
      fruits.push_back(f.fruits);
      steps.push_back(f.steps);
      ratio.push_back(f.ratio);
      per_seed.push_back(parse_csv(text, true));
    }
    const Interval fi = bootstrap_mean(fruits);
    const Interval si = bootstrap_mean(steps);
    const Interval ri = bootstrap_mean(ratio);
    const Interval vs = bootstrap_paired_ratio(steps, reference_steps);
    summary +=
        fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", all_agents[k].name,
                    exact(chosen[k].alpha), exact(chosen[k].epsilon), exact(options.sweep.gamma),
                    seeds, exact(fi.estimate), exact(fi.low), exact(fi.high), exact(si.estimate),
                    exact(si.low), exact(si.high), exact(ri.estimate), exact(ri.low),
                    exact(ri.high), exact(vs.estimate), exact(vs.low), exact(vs.high));
    for (std::size_t e = 0; e < per_seed[0].size(); ++e) {
      std::vector<double> at_steps;
      double at_fruits = 0;
      for (const auto& rows : per_seed) {
        at_steps.push_back(std::stod(rows[e].at(6)));
        at_fruits += std::stod(rows[e].at(5)) / double(seeds);
      }
      const Interval i = bootstrap_mean(at_steps);
      curve += fmt::format("{},{},{},{},{},{}\n", all_agents[k].name, per_seed[0][e].at(4),
                           exact(i.estimate), exact(i.low), exact(i.high), exact(at_fruits));
    }
  }
  for (const auto& [file, text] :
       {std::pair{"fruit_hra.csv", &summary}, std::pair{"fruit_hra_curve.csv", &curve},
        std::pair{"fruit_hra_runs.csv", &all}}) {
    write_atomically(options.sweep.out / file, *text);
    std::printf("%s\n", (options.sweep.out / file).c_str());
  }
}

}  // namespace rewardc::experiments
