// Figure 1: training steps to the criterion against the number of goals, for the monolithic
// Q-learner and the modular agents (each arbiter with Q-learning, local Sarsa, global greedy).
#include <algorithm>
#include <cstdio>
#include <map>
#include <new>
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/monolithic_agent.hpp>

#include "experiments.hpp"
#include "grid_task.hpp"

namespace rewardc::experiments {

namespace {

struct AgentKind {
  std::string name;
  bool monolithic = false;
  ArbiterKind arbiter = ArbiterKind::nearest_neighbor;
  LearnerKind learner = LearnerKind::q_learning;
  bool merging = false;  // module merging, as `rewardc run --merge auto` (docs/merging.md)
};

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

constexpr const char* run_header =
    "agent,goals,seed,implementation,status,steps,evaluations,perfect_mean_steps,"
    "final_mean_steps,final_completed,note\n";

std::string run_one(const AgentKind& kind, std::int32_t goals, std::uint64_t seed,
                    const Figure1Options& options) {
  GridSetup setup;
  setup.goals = goals;
  setup.seed = seed;
  setup.eval_starts = options.eval_starts;
  setup.cap = kind.monolithic ? options.mono_cap : options.cap;
  AgentConfig config = base_config(options.sweep, seed, agent_stream);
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
  const bool ran = outcome.status != "unallocatable";
  return std::string(run_header) +
         fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", kind.name, goals, seed, implementation,
                     outcome.status, ran ? std::to_string(outcome.steps) : "", outcome.evaluations,
                     ran ? exact(outcome.perfect_mean) : "", ran ? exact(outcome.final_mean) : "",
                     ran ? exact(outcome.final_completed) : "", outcome.note);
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
  for (std::int32_t n : options.goals) {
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

  // Agents outermost, then goals, then seeds: one configuration's seeds are adjacent, and the
  // round-robin shards share every configuration out evenly.
  std::vector<Run> runs;
  for (const AgentKind& kind : kinds) {
    for (std::int32_t n : options.goals) {
      if (kind.monolithic && n > options.mono_max_goals) {
        continue;
      }
      for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
        runs.push_back({fmt::format("{}_n{:02}_s{:03}", kind.name, n, s), [kind, n, s, &options] {
                          return run_one(kind, n, std::uint64_t(s), options);
                        }});
      }
    }
  }
  const std::string settings = fmt::format(
      "{} cap={} mono_cap={} eval_starts={} implementation={}", options.sweep.learning_settings(),
      options.cap, options.mono_cap, options.eval_starts, options.implementation);
  auto contents = run_sweep("figure1", runs, options.sweep, settings);
  if (!contents) {
    return;
  }

  std::string all = run_header;
  // (agent, goals) in list order, with their runs' rows.
  std::vector<std::pair<std::string, std::vector<std::vector<std::string>>>> points;
  for (const std::string& text : *contents) {
    auto rows = parse_csv(text, true);
    all += text.substr(text.find('\n') + 1);
    const std::string key = rows.at(0).at(0) + "," + rows.at(0).at(1);
    if (points.empty() || points.back().first != key) {
      points.push_back({key, {}});
    }
    points.back().second.push_back(rows.at(0));
  }
  std::string summary =
      "agent,goals,implementation,runs,reached,censored,unallocatable,cap,q1,median,q3,"
      "median_censored,perfect_mean_steps,final_mean_steps," +
      std::string(learning_columns) + "\n";
  const std::string learning = learning_values(options.sweep);
  for (const auto& [key, rows] : points) {
    std::vector<double> steps;
    std::vector<double> perfect;
    std::vector<double> final_mean;
    std::size_t reached = 0;
    std::size_t censored = 0;
    std::size_t unallocatable = 0;
    for (const auto& row : rows) {
      if (row[4] == "unallocatable") {
        ++unallocatable;
        continue;
      }
      reached += row[4] == "reached" ? 1 : 0;
      censored += row[4] == "censored" ? 1 : 0;
      steps.push_back(std::stod(row[5]));
      perfect.push_back(std::stod(row[7]));
      final_mean.push_back(std::stod(row[8]));
    }
    const bool mono = rows[0][3] == "monolithic";
    const std::uint64_t cap = mono ? options.mono_cap : options.cap;
    if (steps.empty()) {
      summary += fmt::format("{},{},{},0,0,{},,,,,,,,{}\n", key, rows[0][3], rows.size(),
                             unallocatable, learning);
      continue;
    }
    const Quartiles q = quartiles(steps);
    const Quartiles p = quartiles(perfect);
    const Quartiles f = quartiles(final_mean);
    // The median is a censored value when at least half of the runs hit the cap: then it is
    // only a lower bound.
    const bool median_censored = 2 * censored >= steps.size();
    summary += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", key, rows[0][3],
                           rows.size(), reached, censored, unallocatable, cap, exact(q.q1),
                           exact(q.median), exact(q.q3), median_censored ? 1 : 0, exact(p.median),
                           exact(f.median), learning);
  }
  const auto& out = options.sweep.out;
  write_atomically(out / "figure1_runs.csv", all);
  write_atomically(out / "figure1.csv", summary);
  std::printf("%s\n%s\n", (out / "figure1.csv").c_str(), (out / "figure1_runs.csv").c_str());
}

}  // namespace rewardc::experiments
