// Figure 1: training steps to the criterion against the number of goals, for the monolithic
// Q-learner and the modular agents (each arbiter with Q-learning, local Sarsa, global greedy).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <new>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/monolithic_agent.hpp>

#include "experiments.hpp"
#include "figure1_results.hpp"
#include "grid_task.hpp"
#include "statistics.hpp"

namespace rewardc::experiments {

namespace {

using namespace figure1_results;

AgentKind agent_kind(const std::string& name) {
  static const std::map<std::string, AgentKind> kinds = {
      {"mono_q", {"mono_q", true, ArbiterKind::nearest_neighbor, LearnerKind::q_learning}},
      {"nn_q", {"nn_q", false, ArbiterKind::nearest_neighbor, LearnerKind::q_learning}},
      {"gm_q", {"gm_q", false, ArbiterKind::greatest_mass, LearnerKind::q_learning}},
      {"nn_sarsa", {"nn_sarsa", false, ArbiterKind::nearest_neighbor, LearnerKind::sarsa}},
      {"gm_sarsa", {"gm_sarsa", false, ArbiterKind::greatest_mass, LearnerKind::sarsa}},
      {"nn_gg", {"nn_gg", false, ArbiterKind::nearest_neighbor, LearnerKind::global_greedy}},
      {"gm_gg", {"gm_gg", false, ArbiterKind::greatest_mass, LearnerKind::global_greedy}},
      {"nn_q_merge",
       {"nn_q_merge", false, ArbiterKind::nearest_neighbor, LearnerKind::q_learning, true}},
      {"gm_q_merge",
       {"gm_q_merge", false, ArbiterKind::greatest_mass, LearnerKind::q_learning, true}},
  };
  auto it = kinds.find(name);
  if (it == kinds.end()) {
    throw std::invalid_argument(
        "--agents: unknown agent '" + name +
        "' (mono_q, nn_q, gm_q, nn_sarsa, gm_sarsa, nn_gg, gm_gg, nn_q_merge, "
        "gm_q_merge)");
  }
  return it->second;
}

// An agent's learning settings: a grid point, or the shared --alpha and --epsilon.
struct Setting {
  double alpha = 0.5;
  double epsilon = 0.1;
};

std::string run_one(const AgentKind& kind, std::int32_t goals, std::uint64_t seed,
                    const Figure1Options& options, Setting setting, bool online) {
  GridSetup setup;
  setup.goals = goals;
  setup.seed = seed;
  setup.eval_starts = options.eval_starts;
  setup.cap = kind.monolithic ? options.mono_cap : options.cap;
  setup.hold = options.hold;
  setup.online = online;
  setup.modular = !kind.monolithic;
  SweepOptions sweep = options.sweep;
  sweep.alpha = setting.alpha;
  sweep.epsilon = setting.epsilon;
  AgentConfig config = base_config(sweep, seed, agent_stream);
  config.arbiter = kind.arbiter;
  config.learner.kind = kind.learner;
  // One goal is one module: nothing to merge, so the agent runs as without merging.
  const bool merging = kind.merging && goals >= 2;
  config.arbitration.enabled = merging;
  config.merge.enabled = merging;

  GridOutcome outcome;
  std::string implementation;
  if (kind.monolithic) {
    implementation = "monolithic";
    const FixedGoalGrid grid = make_grid(setup);
    try {
      MonolithicAgent agent(grid.layout(), grid.action_count(), config);
      outcome = train_to_criterion(agent, setup);
    } catch (const std::length_error& e) {
      outcome.status = "unallocatable";
      outcome.note = e.what();
    } catch (const std::bad_alloc&) {
      outcome.status = "unallocatable";
      outcome.note = "the allocation failed (std::bad_alloc)";
    }
  } else {
    const bool generated = options.implementation == "generated" ||
                           (options.implementation == "auto" && has_generated_grid(goals));
    implementation = generated ? "generated" : "dynamic";
    outcome =
        generated ? train_generated_grid(goals, setup, config) : train_dynamic_grid(setup, config);
  }
  // Commas would break the CSV; the note is prose.
  std::replace(outcome.note.begin(), outcome.note.end(), ',', ';');
  const std::string head =
      fmt::format("{},{},{},{},{},{},{}", kind.name, goals, seed, implementation,
                  exact(setting.alpha), exact(setting.epsilon), outcome.status);
  if (outcome.status == "unallocatable") {
    return std::string(figure1_results::run_header) + head + ",,,,,,,,,,,,,,,,,,,,," +
           outcome.note + "\n";
  }
  const bool own = outcome.own_status != "n/a";
  const bool on = outcome.online_status != "off";
  return std::string(figure1_results::run_header) + head +
         fmt::format(
             ",{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", outcome.steps,
             outcome.first_pass > 0 ? std::to_string(outcome.first_pass) : "", outcome.evaluations,
             outcome.trained, exact(outcome.reference_mean), outcome.reference_exact ? 1 : 0,
             exact(outcome.reference_lower), exact(outcome.arbiter_mean),
             exact(outcome.arbiter_completed), outcome.arbiter_meets ? "1" : "0",
             outcome.own_status, own ? std::to_string(outcome.own_steps) : "",
             outcome.online_status, on ? std::to_string(outcome.online_steps) : "",
             exact(outcome.final_mean), exact(outcome.final_completed),
             exact(outcome.nn_reference_mean), outcome.nn_meets ? "1" : "0", outcome.nn_status,
             outcome.nn_steps, outcome.note);
}

// The runs of one sweep: every agent at its setting, over `goals` and `seeds`.
std::vector<Run> make_runs(const std::vector<AgentKind>& kinds,
                           const std::map<std::string, Setting>& settings,
                           const std::vector<std::int32_t>& goals,
                           const std::vector<std::uint64_t>& seeds, const Figure1Options& options,
                           bool online, bool in_id) {
  // Agents outermost, then goals, then seeds: one configuration's seeds are adjacent, and the
  // round-robin shards share every configuration out evenly.
  std::vector<Run> runs;
  for (const AgentKind& kind : kinds) {
    const Setting setting = settings.at(kind.name);
    for (std::int32_t n : goals) {
      if (kind.monolithic && n > options.mono_max_goals) {
        continue;
      }
      for (std::uint64_t s : seeds) {
        const std::string id = in_id
                                   ? fmt::format("{}_a{}_e{}_n{:02}_s{:07}", kind.name,
                                                 exact(setting.alpha), exact(setting.epsilon), n, s)
                                   : fmt::format("{}_n{:02}_s{:03}", kind.name, n, s);
        runs.push_back({id, [kind, n, s, setting, online, &options] {
                          return run_one(kind, n, s, options, setting, online);
                        }});
      }
    }
  }
  return runs;
}

std::string joined(const std::vector<std::int32_t>& v) {
  return fmt::format("{}", fmt::join(v, ","));
}

std::string joined(const std::vector<double>& v) {
  std::vector<std::string> t;
  for (double x : v) {
    t.push_back(exact(x));
  }
  return fmt::format("{}", fmt::join(t, ","));
}

// The selection score of a setting: the mean over its runs of ln(time), a censored time at its
// cap (the geometric mean of the restricted times; lower is better). Runs that could not be
// allocated are left out. The settings are chosen by the headline reading, the criterion
// against the perfect nearest-neighbor agent.
double selection_score(const Table& table, const std::vector<const std::vector<std::string>*>& rows,
                       const std::string& status_column, const std::string& steps_column) {
  const Reading r = reading(table, rows, status_column, steps_column);
  if (r.runs.empty()) {
    return std::numeric_limits<double>::infinity();
  }
  double total = 0;
  for (const SurvivalTime& run : r.runs) {
    total += std::log(run.time);
  }
  return total / double(r.runs.size());
}

// --grid's first stage: every agent at every (alpha, epsilon) on the selection seeds. Returns
// each agent's best setting once every run is there (and writes figure1_grid.csv and
// figure1_selection.csv), nothing while runs are missing.
std::optional<std::map<std::string, Setting>> select_settings(const std::vector<AgentKind>& kinds,
                                                              const Figure1Options& options) {
  std::vector<std::uint64_t> seeds;
  for (std::int32_t s = 1; s <= options.selection_seeds; ++s) {
    seeds.push_back(figure1_selection_seed_base + std::uint64_t(s));
  }
  std::vector<Run> runs;
  for (double alpha : options.grid_alphas) {
    for (double epsilon : options.grid_epsilons) {
      std::map<std::string, Setting> settings;
      for (const AgentKind& kind : kinds) {
        settings[kind.name] = {alpha, epsilon};
      }
      for (Run& run :
           make_runs(kinds, settings, options.selection_goals, seeds, options, false, true)) {
        runs.push_back(std::move(run));
      }
    }
  }
  const std::string settings = fmt::format(
      "gamma={} alphas={} epsilons={} selection_goals={} selection_seeds={} cap={} mono_cap={} "
      "eval_starts={} hold={} implementation={}",
      exact(options.sweep.gamma), joined(options.grid_alphas), joined(options.grid_epsilons),
      joined(options.selection_goals), options.selection_seeds, options.cap, options.mono_cap,
      options.eval_starts, options.hold, options.implementation);
  const auto start = std::chrono::steady_clock::now();
  auto contents = run_sweep("figure1_grid", runs, options.sweep, settings);
  if (!contents) {
    return std::nullopt;
  }
  std::printf("figure1_grid: %zu runs, %.1f s in this command\n", runs.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  std::string all = figure1_results::run_header;
  for (const std::string& text : *contents) {
    all += text.substr(text.find('\n') + 1);
  }
  const Table table = table_of(*contents);

  // figure1_grid.csv: one row per (agent, goals, alpha, epsilon).
  std::string grid =
      "agent,goals,alpha,epsilon,runs,reached,censored,unallocatable,km_median,median_status,"
      "arbiter_meets,own_reached,own_km_median,score,nn_reached,nn_km_median,nn_median_status,"
      "nn_meets,tour_score,gamma\n";
  const std::vector<Point> points = points_of(table, true);
  for (const Point& p : points) {
    const auto& first = *p.rows.at(0);
    const Reading tour = reading(table, p.rows, "status", "steps");
    const Reading own = reading(table, p.rows, "own_status", "own_steps");
    const Reading nn = reading(table, p.rows, "nn_status", "nn_steps");
    const std::size_t meets = count_of(table, p, "arbiter_meets", "1");
    const std::size_t nn_meets = count_of(table, p, "nn_meets", "1");
    const auto median = km_quantile(tour, 0.5);
    const auto nn_median = km_quantile(nn, 0.5);
    const double score = selection_score(table, p.rows, "nn_status", "nn_steps");
    const double tour_score = selection_score(table, p.rows, "status", "steps");
    grid += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", p.agent, p.goals,
        table.at(first, "alpha"), table.at(first, "epsilon"), p.rows.size(), tour.reached,
        tour.censored, count_of(table, p, "status", "unallocatable"), text_of(median),
        median_status(tour, median, meets), std::to_string(meets), own.reached,
        text_of(km_quantile(own, 0.5)), std::isfinite(score) ? exact(score) : "", nn.reached,
        text_of(nn_median), median_status(nn, nn_median, nn_meets), nn_meets,
        std::isfinite(tour_score) ? exact(tour_score) : "", exact(options.sweep.gamma));
  }

  // figure1_selection.csv: per agent and setting the score (the nearest-neighbor reference's
  // reading) over every selection N and seed; the best is the lowest, ties broken by the score
  // against the agent's own perfect arbiter, then by the grid's order. tour_score: the
  // shortest tour's reading, which chose the settings before, for comparison.
  std::string selection =
      "agent,alpha,epsilon,runs,score,geometric_mean_steps,own_score,best,tour_score,gamma\n";
  std::map<std::string, Setting> best;
  for (const AgentKind& kind : kinds) {
    struct Candidate {
      Setting setting;
      std::size_t runs = 0;
      double score = 0;
      double own = 0;
      double tour = 0;
    };
    std::vector<Candidate> candidates;
    for (double alpha : options.grid_alphas) {
      for (double epsilon : options.grid_epsilons) {
        std::vector<const std::vector<std::string>*> rows;
        for (const auto& row : table.rows) {
          if (table.at(row, "agent") == kind.name && table.at(row, "alpha") == exact(alpha) &&
              table.at(row, "epsilon") == exact(epsilon)) {
            rows.push_back(&row);
          }
        }
        candidates.push_back({{alpha, epsilon},
                              rows.size(),
                              selection_score(table, rows, "nn_status", "nn_steps"),
                              selection_score(table, rows, "own_status", "own_steps"),
                              selection_score(table, rows, "status", "steps")});
      }
    }
    std::size_t chosen = 0;
    for (std::size_t k = 1; k < candidates.size(); ++k) {
      const Candidate& c = candidates[k];
      const Candidate& b = candidates[chosen];
      if (c.score < b.score || (c.score == b.score && c.own < b.own)) {
        chosen = k;
      }
    }
    best[kind.name] = candidates[chosen].setting;
    for (std::size_t k = 0; k < candidates.size(); ++k) {
      const Candidate& c = candidates[k];
      const auto finite = [](double v) { return std::isfinite(v) ? exact(v) : std::string(); };
      selection +=
          fmt::format("{},{},{},{},{},{},{},{},{},{}\n", kind.name, exact(c.setting.alpha),
                      exact(c.setting.epsilon), c.runs, finite(c.score),
                      std::isfinite(c.score) ? exact(std::exp(c.score)) : "", finite(c.own),
                      k == chosen ? 1 : 0, finite(c.tour), exact(options.sweep.gamma));
    }
  }
  const auto& out = options.sweep.out;
  write_atomically(out / "figure1_grid_runs.csv", all);
  write_atomically(out / "figure1_grid.csv", grid);
  write_atomically(out / "figure1_selection.csv", selection);
  std::printf("%s\n%s\n%s\n", (out / "figure1_selection.csv").c_str(),
              (out / "figure1_grid.csv").c_str(), (out / "figure1_grid_runs.csv").c_str());
  return best;
}

}  // namespace

void figure1(const Figure1Options& options) {
  if (options.implementation != "auto" && options.implementation != "generated" &&
      options.implementation != "dynamic") {
    throw std::invalid_argument("--implementation: expected auto, generated or dynamic");
  }
  std::vector<AgentKind> kinds;
  for (const std::string& name : options.agents) {
    kinds.push_back(agent_kind(name));
  }
  std::vector<std::int32_t> all_goals = options.goals;
  if (options.grid) {
    all_goals.insert(all_goals.end(), options.selection_goals.begin(),
                     options.selection_goals.end());
  }
  for (std::int32_t n : all_goals) {
    if (n < 1 || n > 399) {
      throw std::invalid_argument("--goals: " + std::to_string(n) + " is not in 1 .. 399");
    }
    if (options.implementation == "generated" && !has_generated_grid(n)) {
      throw std::invalid_argument(
          "--implementation generated: this build has no generated "
          "agent for N = " +
          std::to_string(n));
    }
  }

  std::map<std::string, Setting> settings;
  std::string settings_text;
  if (options.grid) {
    auto best = select_settings(kinds, options);
    if (!best) {
      return;
    }
    settings = *best;
    std::vector<std::string> parts;
    for (const AgentKind& kind : kinds) {
      parts.push_back(fmt::format("{}:{}:{}", kind.name, exact(settings[kind.name].alpha),
                                  exact(settings[kind.name].epsilon)));
    }
    settings_text =
        fmt::format("gamma={} settings={}", exact(options.sweep.gamma), fmt::join(parts, ","));
  } else {
    for (const AgentKind& kind : kinds) {
      settings[kind.name] = {options.sweep.alpha, options.sweep.epsilon};
    }
    settings_text = options.sweep.learning_settings();
  }
  std::vector<std::uint64_t> seeds;
  for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
    seeds.push_back(std::uint64_t(s));
  }
  const std::vector<Run> runs =
      make_runs(kinds, settings, options.goals, seeds, options, options.online, false);
  const std::string record =
      fmt::format("{} cap={} mono_cap={} eval_starts={} hold={} online={} implementation={}",
                  settings_text, options.cap, options.mono_cap, options.eval_starts, options.hold,
                  options.online ? 1 : 0, options.implementation);
  const auto start = std::chrono::steady_clock::now();
  auto contents = run_sweep("figure1", runs, options.sweep, record);
  if (!contents) {
    return;
  }
  std::printf("figure1: %zu runs, %.1f s in this command\n", runs.size(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());

  std::string all = figure1_results::run_header;
  for (const std::string& text : *contents) {
    all += text.substr(text.find('\n') + 1);
  }
  const Table table = table_of(*contents);
  const std::vector<Point> points = points_of(table, false);
  std::string ratios;
  std::string targets;
  ratio_csvs(table, points, options, ratios, targets);
  const auto& out = options.sweep.out;
  write_atomically(out / "figure1_runs.csv", all);
  write_atomically(out / "figure1.csv", summary_csv(table, points, options));
  write_atomically(out / "figure1_ratios.csv", ratios);
  write_atomically(out / "figure1_targets.csv", targets);
  std::printf("%s\n%s\n%s\n%s\n", (out / "figure1.csv").c_str(),
              (out / "figure1_ratios.csv").c_str(), (out / "figure1_targets.csv").c_str(),
              (out / "figure1_runs.csv").c_str());
}

}  // namespace rewardc::experiments
