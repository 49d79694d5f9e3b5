// Fruit collection mini under Hybrid Reward Architecture's protocol (van Seijen et al. 2017):
// 200 training episodes, 5 greedy evaluation episodes before each and after the last, each
// evaluation episode's steps against its exact optimal tour. Every agent is first tuned on a
// grid of step sizes and exploration rates, on selection seeds, then run at its best setting
// on the seeds reported, on one footing: every agent and seed is evaluated on HRA's own
// evaluation layouts (its environment's stream, fruit_hra_layouts.hpp) and, after training, on
// one fixed set of fresh layouts; the headline pairs their readings layout by layout.
#include <algorithm>
#include <array>
#include <map>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/fruit.hpp>

#include "experiments.hpp"
#include "figure1_criterion.hpp"
#include "fruit_agent.hpp"
#include "fruit_hra_layouts.hpp"
#include "fruit_relabel_agent.hpp"
#include "statistics.hpp"

namespace rewardc::experiments {

namespace {

constexpr std::uint64_t agent_stream = 4;
constexpr std::uint64_t training_stream = 5;  // seeded training episodes' layouts
constexpr std::uint64_t eval_stream = 6;      // the selection runs' evaluation layouts
constexpr std::uint64_t tie_stream = 7;       // greedy ties during evaluation
// Selection seeds are these plus 1 .. --selection-seeds: never among the reported 1 .. --seeds.
constexpr std::uint64_t selection_seed_base = 100'000;
// The fresh evaluation set: HRA's generator with this seed instead of its 1234.
constexpr std::uint32_t fruit_hra_fresh_seed = 1;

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

// One evaluation set every agent and seed plays: its layouts, their optimal tours and the
// names the paired readings carry (HRA's reset index, or the fresh set's).
struct LayoutSet {
  std::vector<HraLayout> layouts;
  std::vector<std::int32_t> optimal;
};

LayoutSet layout_set(std::vector<HraLayout> layouts, std::int32_t fruits) {
  LayoutSet set;
  for (const HraLayout& layout : layouts) {
    const std::vector<Cell> cells = layout.fruit_cells(fruits);
    set.optimal.push_back(fruit_optimal_tour(layout.start, cells));
  }
  set.layouts = std::move(layouts);
  return set;
}

// The reported runs' footing: HRA's stream through the protocol's last reset, and the fresh set.
struct Footing {
  LayoutSet hra;
  LayoutSet fresh;
  bool hra_training = true;
};

// The fewest steps that eat every fruit of the episode from its start, under the world's
// rules (fruit_optimal_tour: a fruit under the start needs a step onto its cell).
std::int32_t optimal_tour(const FruitWorld& world) {
  std::vector<Cell> fruits;
  for (std::int32_t i = 0; i < FruitWorld::fruit_count; ++i) {
    if (world.present(i)) {
      fruits.push_back(FruitWorld::fruit_cells[std::size_t(i)]);
    }
  }
  return fruit_optimal_tour(world.position(), fruits);
}

struct Evaluation {
  double fruits = 0;   // eaten per episode
  double steps = 0;    // per episode, the cap where the fruits were not all eaten
  double optimal = 0;  // the optimal tour per episode
  double ratio = 0;    // steps / optimal, per episode, averaged
};

constexpr const char* hra_run_header =
    "agent,alpha,epsilon,seed,episodes,fruits,steps,optimal,ratio\n";
// A reported run's file goes on with its episodes on the shared layouts under this header:
// the last --last evaluations' (set hra, the layout HRA's reset index) and the fresh set's.
constexpr const char* episode_header = "set,layout,steps,optimal,fruits\n";

// A run's file: its evaluations (hra_run_header), and its episodes (episode_header, reported
// runs only).
std::pair<std::string, std::string> split_run(const std::string& text) {
  const std::size_t at = text.find(episode_header);
  if (at == std::string::npos) {
    return {text, ""};
  }
  return {text.substr(0, at), text.substr(at)};
}

// Trains and evaluates one run. With a footing (the reported runs), evaluation j's episodes
// are HRA's resets for it, the training episodes HRA's or seeded (--training), and the fresh set
// follows training; without (the selection runs), every layout is drawn per seed.
template <class Agent>
std::string train(Agent& agent, const HraAgent& kind, HraSetting setting, std::uint64_t seed,
                  const FruitHraOptions& options, const Footing* footing) {
  const FruitConfig world_config{options.fruits, options.step_cap,
                                 kind.relabel ? FruitSensors::visited : FruitSensors::eaten};
  FruitWorld env(world_config);
  FruitWorld eval_env(world_config);
  Rng training(seed, training_stream);
  Rng layouts(seed, eval_stream);
  Rng ties(seed, tie_stream);
  std::string text = hra_run_header;
  std::string episodes_text = episode_header;
  const auto play = [&](std::span<const std::int32_t> obs) {
    for (;;) {
      const StepResult r = eval_env.step(agent.greedy(obs, ties));
      if (r.terminated || r.truncated) {
        break;
      }
      obs = r.observation;
    }
  };
  const auto eval_episodes = std::size_t(options.eval_episodes);
  const std::uint64_t first_recorded =
      options.episodes + 1 - std::min<std::uint64_t>(options.episodes + 1, options.last);
  const auto evaluate = [&](std::uint64_t episodes) {
    Evaluation total;
    for (std::size_t k = 0; k < eval_episodes; ++k) {
      double optimal = 0;
      if (footing != nullptr) {
        const std::size_t reset = hra_evaluation_reset(episodes, k, eval_episodes);
        const HraLayout& layout = footing->hra.layouts[reset];
        play(eval_env.reset(layout.start, layout.fruits(options.fruits)));
        optimal = footing->hra.optimal[reset];
        if (episodes >= first_recorded) {
          episodes_text += fmt::format("hra,{},{},{},{}\n", reset, eval_env.steps(), optimal,
                                       eval_env.eaten_count());
        }
      } else {
        eval_env.reset(layouts.next());
        optimal = optimal_tour(eval_env);
        play(eval_env.observation());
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
    std::span<const std::int32_t> start;
    if (footing != nullptr && footing->hra_training) {
      const HraLayout& layout = footing->hra.layouts[hra_training_reset(e, eval_episodes)];
      start = env.reset(layout.start, layout.fruits(options.fruits));
    } else {
      start = env.reset(training.next());
    }
    std::int32_t action = agent.begin_episode(start);
    for (;;) {
      const StepResult r = env.step(action);
      action = agent.observe(r.observation, r.terminated);
      if (r.terminated || r.truncated) {
        break;
      }
    }
  }
  evaluate(options.episodes);
  if (footing == nullptr) {
    return text;
  }
  for (std::size_t k = 0; k < footing->fresh.layouts.size(); ++k) {
    const HraLayout& layout = footing->fresh.layouts[k];
    play(eval_env.reset(layout.start, layout.fruits(options.fruits)));
    episodes_text += fmt::format("fresh,{},{},{},{}\n", k, eval_env.steps(),
                                 footing->fresh.optimal[k], eval_env.eaten_count());
  }
  return text + episodes_text;
}

std::string run_one(const HraAgent& kind, HraSetting setting, std::uint64_t seed,
                    const FruitHraOptions& options, const Footing* footing) {
  AgentConfig config = base_config(options.sweep, seed, agent_stream);
  config.arbiter = kind.arbiter;
  config.learner.kind = kind.learner;
  config.learner.alpha = setting.alpha;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(setting.epsilon));
  config.replay = kind.replay;
  if (kind.reference) {
    HraReference agent(config);
    return train(agent, kind, setting, seed, options, footing);
  }
  if (kind.relabel) {
    config.relabel = true;
    fruit_relabel_agent::Agent agent(fruit_relabel_agent::Modules{},
                                     fruit_relabel_agent::Task::layout(), config);
    return train(agent, kind, setting, seed, options, footing);
  }
  fruit_agent::Agent agent(fruit_agent::Modules{}, fruit_agent::Task::layout(), config);
  return train(agent, kind, setting, seed, options, footing);
}

// One run's result: the mean of its last `last` evaluations.
struct Final {
  double fruits = 0;
  double steps = 0;
  double ratio = 0;
};

Final final_of(const std::string& contents, std::int32_t last) {
  const auto rows = parse_csv(split_run(contents).first, true);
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

// What else changes a reported run: its footing.
std::string footing_settings(const FruitHraOptions& o) {
  return fmt::format(" footing=hra_stream_1234 training={} fresh_layouts={} fresh_seed={}",
                     o.training, o.fresh_layouts, fruit_hra_fresh_seed);
}

void append_runs(std::string& all, const std::vector<std::string>& contents) {
  for (const std::string& text : contents) {
    const std::string evaluations = split_run(text).first;
    all += evaluations.substr(evaluations.find('\n') + 1);
  }
}

// The paired readings' CSVs (docs/experiments.md): fruit_hra_paired.csv, per set and agent;
// fruit_hra_layouts.csv, the sets' layouts; fruit_hra_layout_ratios.csv, per set, layout and
// agent, the mean over seeds.
struct PairedCsvs {
  std::string paired =
      "set,agent,seeds,layouts,optimal,fruits,steps,ratio,ratio_low,ratio_high,vs_reference,"
      "vs_reference_low,vs_reference_high,vs_reference_reading,vs_best,vs_best_low,vs_best_high,"
      "vs_best_reading\n";
  std::string layouts = "set,layout,start_x,start_y,fruits,optimal,start_on_fruit\n";
  std::string layout_ratios = "set,layout,agent,steps,ratio\n";
};

// One set's readings of one agent: per seed (rows) and layout (columns).
struct Table {
  std::vector<double> ratio;
  std::vector<double> steps;
  std::vector<double> fruits;
};

double mean_of(const std::vector<double>& v) {
  double total = 0;
  for (double x : v) {
    total += x;
  }
  return total / double(v.size());
}

std::string reading_against(const Interval& d) {
  return d.high < 0 ? "ahead" : d.low > 0 ? "behind" : "level";
}

PairedCsvs paired_readings(const std::vector<HraAgent>& all_agents,
                           const std::vector<std::string>& contents, const Footing& footing,
                           const FruitHraOptions& options) {
  PairedCsvs csv;
  const auto seeds = std::size_t(options.sweep.seeds);
  // 2,000 resamples: a resample of the fresh set's table is 10,000 products at 20 seeds.
  const BootstrapOptions bootstrap{.resamples = 2'000};
  std::optional<std::size_t> reference;
  for (std::size_t k = 0; k < all_agents.size(); ++k) {
    if (all_agents[k].reference) {
      reference = k;
    }
  }
  for (const std::string set : {"hra", "fresh"}) {
    const LayoutSet& layout_set = set == "hra" ? footing.hra : footing.fresh;
    // The layouts of the first run, in its order: every other run must have played exactly
    // these, with the same optimal tours.
    std::vector<std::string> ids;
    std::vector<Table> tables(all_agents.size());
    for (std::size_t k = 0; k < all_agents.size(); ++k) {
      for (std::size_t s = 0; s < seeds; ++s) {
        std::vector<std::string> run_ids;
        for (const auto& row : parse_csv(split_run(contents[k * seeds + s]).second, true)) {
          if (row.at(0) != set) {
            continue;
          }
          run_ids.push_back(row.at(1) + "/" + row.at(3));
          const double steps = std::stod(row.at(2));
          tables[k].ratio.push_back(steps / std::stod(row.at(3)));
          tables[k].steps.push_back(steps);
          tables[k].fruits.push_back(std::stod(row.at(4)));
        }
        if (k == 0 && s == 0) {
          ids = run_ids;
        } else if (run_ids != ids) {
          throw std::logic_error(
              fmt::format("fruit-hra: {} seed {} did not play the {} layouts the others did",
                          all_agents[k].name, s + 1, set));
        }
      }
    }
    if (ids.empty()) {
      continue;
    }
    const std::size_t columns = ids.size();
    for (const std::string& id : ids) {
      const std::size_t layout = std::stoul(id.substr(0, id.find('/')));
      const HraLayout& l = layout_set.layouts.at(layout);
      std::vector<std::int32_t> fruits = l.fruits(options.fruits);
      std::sort(fruits.begin(), fruits.end());
      csv.layouts += fmt::format("{},{},{},{},{},{},{}\n", set, layout, l.start.x, l.start.y,
                                 fmt::join(fruits, " "), layout_set.optimal[layout],
                                 l.start_on_fruit(options.fruits) ? 1 : 0);
    }
    double optimal = 0;
    for (const std::string& id : ids) {
      optimal += std::stod(id.substr(id.find('/') + 1)) / double(columns);
    }
    std::size_t best = 0;
    for (std::size_t k = 1; k < all_agents.size(); ++k) {
      if (mean_of(tables[k].ratio) < mean_of(tables[best].ratio)) {
        best = k;
      }
    }
    const auto difference = [&](std::size_t a, std::size_t b) {
      std::vector<double> d(tables[a].ratio.size());
      for (std::size_t c = 0; c < d.size(); ++c) {
        d[c] = tables[a].ratio[c] - tables[b].ratio[c];
      }
      return bootstrap_mean_two_way(d, seeds, columns, bootstrap);
    };
    std::vector<Interval> vs_best(all_agents.size());
    bool best_alone = true;
    for (std::size_t k = 0; k < all_agents.size(); ++k) {
      if (k != best) {
        vs_best[k] = difference(k, best);
        best_alone = best_alone && vs_best[k].low > 0;
      }
    }
    for (std::size_t k = 0; k < all_agents.size(); ++k) {
      const Interval ratio = bootstrap_mean_two_way(tables[k].ratio, seeds, columns, bootstrap);
      std::string vs_reference = ",,,";
      if (reference && k == *reference) {
        vs_reference = "0,0,0,reference";
      } else if (reference) {
        const Interval d = difference(k, *reference);
        vs_reference = fmt::format("{},{},{},{}", exact(d.estimate), exact(d.low), exact(d.high),
                                   reading_against(d));
      }
      const std::string best_reading = k == best            ? (best_alone ? "best" : "level")
                                       : vs_best[k].low > 0 ? "behind"
                                                            : "level";
      csv.paired += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", set, all_agents[k].name, seeds, columns,
          exact(optimal), exact(mean_of(tables[k].fruits)), exact(mean_of(tables[k].steps)),
          exact(ratio.estimate), exact(ratio.low), exact(ratio.high), vs_reference,
          exact(vs_best[k].estimate), exact(vs_best[k].low), exact(vs_best[k].high), best_reading);
      for (std::size_t c = 0; c < columns; ++c) {
        double steps = 0;
        double r = 0;
        for (std::size_t s = 0; s < seeds; ++s) {
          steps += tables[k].steps[s * columns + c] / double(seeds);
          r += tables[k].ratio[s * columns + c] / double(seeds);
        }
        csv.layout_ratios +=
            fmt::format("{},{},{},{},{}\n", set, ids[c].substr(0, ids[c].find('/')),
                        all_agents[k].name, exact(steps), exact(r));
      }
    }
  }
  return csv;
}

}  // namespace

void fruit_hra(const FruitHraOptions& options) {
  if (options.episodes == 0 || options.eval_episodes <= 0 || options.last <= 0 ||
      options.alphas.empty() || options.epsilons.empty()) {
    throw std::invalid_argument(
        "--episodes, --eval-episodes and --last must be positive, --alphas and --epsilons "
        "nonempty");
  }
  // The reported runs replay HRA's stream, one stored layout per episode of a run.
  if ((options.episodes + 1) * std::uint64_t(options.eval_episodes + 1) > 10'000'000) {
    throw std::invalid_argument(
        "--episodes and --eval-episodes: at most 10,000,000 episodes per run (HRA's stream of "
        "layouts is kept whole)");
  }
  if (options.training != "hra" && options.training != "seeded") {
    throw std::invalid_argument("--training must be hra or seeded, got " + options.training);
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
                                 return run_one(kind, setting, seed, options, nullptr);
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
  // reported seeds, on the shared footing.
  const Footing footing{
      layout_set(
          hra_layouts(hra_evaluation_reset(options.episodes, std::size_t(options.eval_episodes) - 1,
                                           std::size_t(options.eval_episodes)) +
                      1),
          options.fruits),
      layout_set(hra_layouts(std::size_t(options.fresh_layouts), fruit_hra_fresh_seed),
                 options.fruits),
      options.training == "hra"};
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
      runs.push_back(
          {run_id(kind.name, setting, std::uint64_t(s)), [kind, setting, s, &options, &footing] {
             return run_one(kind, setting, std::uint64_t(s), options, &footing);
           }});
    }
  }
  auto contents = run_sweep(
      "fruit_hra", runs, options.sweep,
      size_settings(options) + footing_settings(options) + " chosen=" + chosen_text.substr(1));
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
      per_seed.push_back(parse_csv(split_run(text).first, true));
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
  PairedCsvs paired = paired_readings(all_agents, *contents, footing, options);
  for (const auto& [file, text] :
       {std::pair{"fruit_hra.csv", &summary}, std::pair{"fruit_hra_curve.csv", &curve},
        std::pair{"fruit_hra_runs.csv", &all}, std::pair{"fruit_hra_paired.csv", &paired.paired},
        std::pair{"fruit_hra_layouts.csv", &paired.layouts},
        std::pair{"fruit_hra_layout_ratios.csv", &paired.layout_ratios}}) {
    write_atomically(options.sweep.out / file, *text);
    std::printf("%s\n", (options.sweep.out / file).c_str());
  }
}

}  // namespace rewardc::experiments
