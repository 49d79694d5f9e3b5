// The approximate decomposition's experiment (docs/experiments.md, "Approximate
// decomposition"): the paper's equation 6 grid world trained to Figure 1's criterion with the
// exact (monolithic) decomposition, the approximate one and the approximate one with merging,
// beside the equation 7 spec; and SID with one coupled term (examples/sid_coupled.rwd), exact
// against approximate, by the spec's own reward per step. Every agent is the dynamic one over
// the analysis that `rewardc analyze [--approximate]` makes of the spec, so that the fitted
// modules are the ones `rewardc run --approximate` trains.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include <rewardc/modular_agent.hpp>
#include <rewardc/residual_region.hpp>
#include <rewardc/sid.hpp>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/residual_regions.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/resolve.hpp"
#include "approximate_specs.hpp"
#include "experiments.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"
#include "grammar/source_file.hpp"
#include "grid_spec.hpp"
#include "grid_task.hpp"
#include "statistics.hpp"

namespace rewardc::experiments {

namespace {

// A spec's agent model and decomposition, exact or approximate, as `rewardc analyze` makes them.
struct Analysis {
  analyzer::Model model;
  analyzer::Decomposition decomposition;
};

Analysis analyze(const char* name, const char* text,
                 const std::vector<analyzer::ConstOverride>& overrides, bool approximate) {
  grammar::SourceFile file(name, text);
  grammar::Diagnostics diagnostics;
  std::optional<ast::Spec> spec = grammar::parse(file, diagnostics);
  std::optional<analyzer::Model> model;
  if (spec) {
    model = analyzer::resolve(*spec, overrides, diagnostics);
  }
  if (model && approximate) {
    if (auto a = analyzer::decompose_approximately(*model, {}, diagnostics)) {
      return {std::move(a->model), std::move(a->decomposition)};
    }
  } else if (model) {
    if (auto d = analyzer::decompose(*model, {}, diagnostics)) {
      return {std::move(*model), std::move(*d)};
    }
  }
  throw std::runtime_error(fmt::format("{} does not analyze{}:\n{}", name,
                                       approximate ? " approximately" : "",
                                       grammar::format_diagnostics(file, diagnostics)));
}

// The entries of an agent's dense module tables (the merged rows are counted apart).
template <class Agent>
std::uint64_t table_entries(const Agent& agent) {
  std::uint64_t entries = 0;
  for (const QTable& t : agent.tables()) {
    entries += std::uint64_t(t.rows()) * std::uint64_t(t.actions());
  }
  return entries;
}

// `rewardc run --preactivate`'s start: every residual pair that fits the bound (the road and
// obstacle pair of the coupled SID, 10^7 union states, does not).
void preactivate(ModularAgent<analyzer::DynamicModules>& agent, const analyzer::Decomposition& d) {
  const std::vector<analyzer::ResidualPairRegion> pairs = analyzer::residual_pair_regions(d);
  std::vector<ResidualRegion> regions;
  for (const analyzer::ResidualPairRegion& p : pairs) {
    regions.push_back(p.view());
  }
  preactivate_residuals(agent, regions);
}

// --- The grid world -------------------------------------------------------------------------

struct GridAgent {
  std::string name;
  bool equation6 = false;  // examples/gridworld_all.rwd, else examples/gridworld_latched.rwd
  bool approximate = false;
  bool merging = false;
  // `rewardc run --preactivate`: merged modules start active where the residual is not zero.
  bool preactivate = false;
};

const std::vector<GridAgent> grid_agents = {
    {"eq7", false, false, false},
    {"eq6_exact", true, false, false},
    {"eq6_approx", true, true, false},
    {"eq6_approx_merge", true, true, true},
    {"eq6_approx_merge_preactivate", true, true, true, true},
};

constexpr const char* grid_header =
    "agent,seed,status,steps,first_pass_steps,evaluations,own_status,own_steps,"
    "reference_mean_steps,arbiter_mean_steps,arbiter_meets,final_mean_steps,final_completed,"
    "modules,table_entries,merged_rows\n";
constexpr const char* grid_curve_header =
    "agent,seed,steps,mean_steps,reference_mean_steps,completed\n";

// The curve's training steps: curve_points points spaced evenly in log(steps) from the first
// evaluation to the cap, each a multiple of 1,000 (the evaluation grid's unit).
std::vector<std::uint64_t> curve_steps(std::uint64_t cap, std::int32_t points) {
  std::vector<std::uint64_t> at;
  const double first = 1000;
  const double last = double(std::max<std::uint64_t>(cap, 1000));
  for (std::int32_t k = 0; k < points; ++k) {
    const double f = points == 1 ? 1.0 : double(k) / double(points - 1);
    const auto t = std::uint64_t(std::llround(first * std::pow(last / first, f) / 1000.0)) * 1000;
    const std::uint64_t clamped = std::min(std::max<std::uint64_t>(t, 1000), cap);
    if (at.empty() || clamped > at.back()) {
      at.push_back(clamped);
    }
  }
  return at;
}

std::string run_grid(const GridAgent& kind, std::uint64_t seed, const ApproximateOptions& options) {
  GridSetup setup;
  setup.goals = options.goals;
  setup.seed = seed;
  setup.eval_starts = options.eval_starts;
  setup.cap = options.cap;
  setup.hold = options.hold;
  // Equation 6's exact decomposition is one table over every slot: its own optimum is the
  // shortest tour. The others are modules with nearest neighbor over achievements.
  setup.modular = !(kind.equation6 && !kind.approximate);
  setup.reward_at_end = kind.equation6 && !kind.approximate;
  setup.curve_at = curve_steps(options.cap, options.curve_points);
  setup.run_to_cap = true;
  AgentConfig config = base_config(options.sweep, seed, agent_stream);
  config.arbiter = ArbiterKind::nearest_neighbor;  // the analysis's recommendation for all
  config.learner.kind = LearnerKind::q_learning;
  config.arbitration.enabled = kind.merging;
  config.merge.enabled = kind.merging;

  Analysis analysis =
      analyze(kind.equation6 ? "gridworld_all.rwd" : "gridworld_latched.rwd",
              kind.equation6 ? grid_all_spec_text : grid_spec_text,
              {{"N", double(options.goals)}, {"SIZE", double(setup.size)}}, kind.approximate);
  const FixedGoalGrid grid = make_grid(setup);
  ModularAgent<analyzer::DynamicModules> agent(
      analyzer::DynamicModules(analysis.model, analysis.decomposition), grid.layout(), config);
  if (kind.preactivate) {
    preactivate(agent, analysis.decomposition);
  }
  const GridOutcome o = train_to_criterion(agent, setup);
  std::string text = grid_header;
  text += fmt::format(
      "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", kind.name, seed, o.status, o.steps,
      o.first_pass > 0 ? std::to_string(o.first_pass) : "", o.evaluations, o.own_status,
      o.own_status == "n/a" ? "" : std::to_string(o.own_steps), exact(o.reference_mean),
      exact(o.arbiter_mean), o.arbiter_meets ? 1 : 0, exact(o.final_mean), exact(o.final_completed),
      agent.module_count(), table_entries(agent), agent.merged_table().rows());
  text += grid_curve_header;
  for (const GridOutcome::CurvePoint& p : o.curve) {
    text += fmt::format("{},{},{},{},{},{}\n", kind.name, seed, p.steps, exact(p.mean_steps),
                        exact(o.reference_mean), exact(p.completed));
  }
  return text;
}

// A run file holds two tables, the summary row and then the curve under its header `second`.
std::pair<std::string, std::string> split_run(const std::string& text, const char* second) {
  const std::size_t at = text.find(second);
  if (at == std::string::npos) {
    throw std::runtime_error("a run file without its curve");
  }
  return {text.substr(0, at), text.substr(at)};
}

struct Columns {
  std::map<std::string, std::size_t> index;
  explicit Columns(const char* header) {
    const auto names = parse_csv(header, false).at(0);
    for (std::size_t c = 0; c < names.size(); ++c) {
      index[names[c]] = c;
    }
  }
  const std::string& at(const std::vector<std::string>& row, const std::string& name) const {
    return row.at(index.at(name));
  }
};

std::string text_of(const std::optional<double>& v) {
  return v ? exact(*v) : "";
}

// The Kaplan-Meier time where the share still short of the criterion falls to 1 - p (p = 0.5:
// the median); nothing when it stays above ("not reached", never interpolated with the cap).
std::optional<double> km_quantile(const std::vector<SurvivalTime>& runs, double p) {
  if (runs.empty()) {
    return std::nullopt;
  }
  for (const SurvivalPoint& point : kaplan_meier(runs)) {
    if (point.survival <= 1 - p + 1e-12) {
      return point.time;
    }
  }
  return std::nullopt;
}

void write_grid_csvs(const std::vector<std::string>& contents, const ApproximateOptions& options) {
  const Columns cols(grid_header);
  const Columns curve_cols(grid_curve_header);
  std::string all_runs = grid_header;
  std::string all_curves = grid_curve_header;
  // Per agent, in grid_agents' order: its rows and curve rows.
  std::map<std::string, std::vector<std::vector<std::string>>> rows;
  std::map<std::string, std::vector<std::vector<std::string>>> curves;
  for (const std::string& text : contents) {
    const auto [summary, curve] = split_run(text, grid_curve_header);
    all_runs += summary.substr(summary.find('\n') + 1);
    all_curves += curve.substr(curve.find('\n') + 1);
    for (auto& row : parse_csv(summary, true)) {
      rows[cols.at(row, "agent")].push_back(std::move(row));
    }
    for (auto& row : parse_csv(curve, true)) {
      curves[curve_cols.at(row, "agent")].push_back(std::move(row));
    }
  }
  const auto survival = [&](const std::vector<std::string>& row, const std::string& status,
                            const std::string& steps) -> std::optional<SurvivalTime> {
    const std::string& s = cols.at(row, status);
    if (s != "reached" && s != "censored") {
      return std::nullopt;
    }
    return SurvivalTime{std::stod(cols.at(row, steps)), s == "censored"};
  };
  const auto median_column = [&](const std::vector<std::vector<std::string>>& list,
                                 const std::string& column) {
    std::vector<double> v;
    for (const auto& row : list) {
      v.push_back(std::stod(cols.at(row, column)));
    }
    return v.empty() ? std::string() : exact(quartiles(v).median);
  };

  // approximate_grid.csv: per agent the Kaplan-Meier quartiles of both readings.
  std::string summary =
      "agent,runs,reached,censored,km_q1,km_median,km_q3,own_runs,own_reached,own_km_q1,"
      "own_km_median,own_km_q3,arbiter_meets,reference_mean_steps,arbiter_mean_steps,"
      "final_mean_steps,final_completed,modules,table_entries,merged_rows,cap," +
      std::string(learning_columns) + "\n";
  // approximate_grid_ratios.csv: each agent over eq7 seed by seed (the same layout).
  std::string ratios =
      "criterion,agent,pairs,agent_censored,eq7_censored,ratio_median,ratio_low,ratio_high\n";
  for (const GridAgent& kind : grid_agents) {
    const auto& list = rows[kind.name];
    if (list.empty()) {
      continue;
    }
    std::vector<SurvivalTime> tour;
    std::vector<SurvivalTime> own;
    std::size_t meets = 0;
    for (const auto& row : list) {
      if (auto s = survival(row, "status", "steps")) {
        tour.push_back(*s);
      }
      if (auto s = survival(row, "own_status", "own_steps")) {
        own.push_back(*s);
      }
      meets += cols.at(row, "arbiter_meets") == "1" ? 1 : 0;
    }
    const auto reached = [](const std::vector<SurvivalTime>& v) {
      return std::count_if(v.begin(), v.end(), [](const SurvivalTime& s) { return !s.censored; });
    };
    summary += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", kind.name,
        list.size(), reached(tour), std::int64_t(tour.size()) - reached(tour),
        text_of(km_quantile(tour, 0.25)), text_of(km_quantile(tour, 0.5)),
        text_of(km_quantile(tour, 0.75)), own.size(), reached(own), text_of(km_quantile(own, 0.25)),
        text_of(km_quantile(own, 0.5)), text_of(km_quantile(own, 0.75)), meets,
        median_column(list, "reference_mean_steps"), median_column(list, "arbiter_mean_steps"),
        median_column(list, "final_mean_steps"), median_column(list, "final_completed"),
        median_column(list, "modules"), median_column(list, "table_entries"),
        median_column(list, "merged_rows"), options.cap, learning_values(options.sweep));
    if (kind.name == "eq7") {
      continue;
    }
    for (const auto& [criterion, status, steps] :
         {std::tuple<std::string, std::string, std::string>{"tour", "status", "steps"},
          {"own", "own_status", "own_steps"}}) {
      std::map<std::string, SurvivalTime> base;
      for (const auto& row : rows["eq7"]) {
        if (auto s = survival(row, status, steps)) {
          base[cols.at(row, "seed")] = *s;
        }
      }
      std::vector<double> num;
      std::vector<double> den;
      std::size_t agent_censored = 0;
      std::size_t base_censored = 0;
      for (const auto& row : list) {
        const auto s = survival(row, status, steps);
        const auto b = base.find(cols.at(row, "seed"));
        if (!s || b == base.end()) {
          continue;
        }
        num.push_back(s->time);
        den.push_back(b->second.time);
        agent_censored += s->censored ? 1 : 0;
        base_censored += b->second.censored ? 1 : 0;
      }
      if (num.empty()) {
        continue;
      }
      // A censored time enters at the cap: a ratio with a censored numerator is a lower bound,
      // one with a censored denominator an upper bound (the counts say how many).
      const Interval r = bootstrap_paired_ratio(num, den);
      ratios +=
          fmt::format("{},{},{},{},{},{},{},{}\n", criterion, kind.name, num.size(), agent_censored,
                      base_censored, exact(r.estimate), exact(r.low), exact(r.high));
    }
  }

  // approximate_grid_curve.csv: per agent and step the greedy mean steps over the shortest
  // tour's (unfinished episodes at the step cap), quartiles over the seeds, and the share of
  // finished episodes.
  std::string curve =
      "agent,steps,runs,tour_ratio_q1,tour_ratio_median,tour_ratio_q3,completed_mean\n";
  for (const GridAgent& kind : grid_agents) {
    std::map<std::uint64_t, std::vector<const std::vector<std::string>*>> by_step;
    for (const auto& row : curves[kind.name]) {
      by_step[std::stoull(curve_cols.at(row, "steps"))].push_back(&row);
    }
    for (const auto& [t, list] : by_step) {
      std::vector<double> ratio;
      double completed = 0;
      for (const auto* row : list) {
        ratio.push_back(std::stod(curve_cols.at(*row, "mean_steps")) /
                        std::stod(curve_cols.at(*row, "reference_mean_steps")));
        completed += std::stod(curve_cols.at(*row, "completed"));
      }
      const Quartiles q = quartiles(ratio);
      curve += fmt::format("{},{},{},{},{},{},{}\n", kind.name, t, list.size(), exact(q.q1),
                           exact(q.median), exact(q.q3), exact(completed / double(list.size())));
    }
  }
  const auto& out = options.sweep.out;
  write_atomically(out / "approximate_grid_runs.csv", all_runs);
  write_atomically(out / "approximate_grid_curve_runs.csv", all_curves);
  write_atomically(out / "approximate_grid.csv", summary);
  write_atomically(out / "approximate_grid_ratios.csv", ratios);
  write_atomically(out / "approximate_grid_curve.csv", curve);
  for (const char* name :
       {"approximate_grid.csv", "approximate_grid_ratios.csv", "approximate_grid_curve.csv",
        "approximate_grid_runs.csv", "approximate_grid_curve_runs.csv"}) {
    std::printf("%s\n", (out / name).c_str());
  }
}

// --- SID with one coupled term --------------------------------------------------------------

struct SidAgent {
  std::string name;
  bool approximate = false;
  bool merging = false;
  bool preactivate = false;
};

const std::vector<SidAgent> sid_agents = {
    {"sid_exact", false, false},
    {"sid_approx", true, false},
    {"sid_approx_merge", true, true},
    {"sid_approx_merge_preactivate", true, true, true},
};

constexpr std::uint64_t sid_agent_stream = 4;
constexpr std::uint64_t sid_episode_stream = 2;

constexpr const char* sid_header =
    "agent,seed,steps,final_reward_per_step,average_reward_per_step,modules,table_entries,"
    "merged_rows,merged_modules\n";
constexpr const char* sid_curve_header =
    "agent,seed,steps,average_reward_per_step,window_reward_per_step,merged_rows\n";

// One run: the spec's reward (the real one, also for an approximate agent: the fitted model's
// reward is the spec's) per step, exploration included, as Figure 3 counts it; "final" is the
// last tenth of the steps.
std::string run_sid(const SidAgent& kind, std::uint64_t seed, const ApproximateOptions& options) {
  const Analysis analysis = analyze("sid_coupled.rwd", sid_coupled_spec_text, {}, kind.approximate);
  // The literal rules, as `rewardc run --env sid` chooses for this spec (neither rule set's
  // reward is the spec's, so the environment's reward is not what is counted).
  SidWorld env(SidConfig{});
  SweepOptions sweep = options.sweep;
  sweep.alpha = options.sid_alpha;
  sweep.epsilon = options.sid_epsilon;
  AgentConfig config = base_config(sweep, seed, sid_agent_stream);
  config.arbiter = ArbiterKind::greatest_mass;  // the analysis's recommendation for all three
  config.arbitration.enabled = kind.merging;
  config.merge.enabled = kind.merging;
  ModularAgent<analyzer::DynamicModules> agent(
      analyzer::DynamicModules(analysis.model, analysis.decomposition), env.layout(), config);
  if (kind.preactivate) {
    preactivate(agent, analysis.decomposition);
  }
  analyzer::Evaluator spec_reward(analysis.model);

  const std::uint64_t steps = options.sid_steps;
  const std::uint64_t every = std::max<std::uint64_t>(1, steps / options.sid_points);
  const std::uint64_t final_from = steps - steps / 10;
  Rng episodes(seed, sid_episode_stream);
  std::int32_t action = agent.begin_episode(env.reset(episodes.next()));
  double total = 0;
  double window = 0;
  double at_final_from = 0;
  std::uint64_t window_start = 0;
  std::string curve = sid_curve_header;
  for (std::uint64_t t = 1; t <= steps; ++t) {
    const StepResult r = env.step(action);
    const double reward = spec_reward.reward(r.observation, action);
    total += reward;
    window += reward;
    action = agent.observe(r.observation, r.terminated);
    if (r.terminated || r.truncated) {
      action = agent.begin_episode(env.reset(episodes.next()));
    }
    if (t == final_from) {
      at_final_from = total;
    }
    if (t % every == 0 || t == steps) {
      curve += fmt::format("{},{},{},{},{},{}\n", kind.name, seed, t, exact(total / double(t)),
                           exact(window / double(t - window_start)), agent.merged_table().rows());
      window = 0;
      window_start = t;
    }
  }
  std::string text = sid_header;
  text += fmt::format("{},{},{},{},{},{},{},{},{}\n", kind.name, seed, steps,
                      exact((total - at_final_from) / double(steps - final_from)),
                      exact(total / double(steps)), agent.module_count(), table_entries(agent),
                      agent.merged_table().rows(), agent.merged_modules().size());
  return text + curve;
}

void write_sid_csvs(const std::vector<std::string>& contents, const ApproximateOptions& options) {
  const Columns cols(sid_header);
  const Columns curve_cols(sid_curve_header);
  std::string all_runs = sid_header;
  std::string all_curves = sid_curve_header;
  std::map<std::string, std::vector<std::vector<std::string>>> rows;
  std::map<std::string, std::map<std::uint64_t, std::vector<double>>> windows;
  for (const std::string& text : contents) {
    const auto [summary, curve] = split_run(text, sid_curve_header);
    all_runs += summary.substr(summary.find('\n') + 1);
    all_curves += curve.substr(curve.find('\n') + 1);
    for (auto& row : parse_csv(summary, true)) {
      rows[cols.at(row, "agent")].push_back(std::move(row));
    }
    for (const auto& row : parse_csv(curve, true)) {
      windows[curve_cols.at(row, "agent")][std::stoull(curve_cols.at(row, "steps"))].push_back(
          std::stod(curve_cols.at(row, "window_reward_per_step")));
    }
  }
  const auto values = [&](const std::string& agent, const std::string& column) {
    std::map<std::string, double> v;
    for (const auto& row : rows[agent]) {
      v[cols.at(row, "seed")] = std::stod(cols.at(row, column));
    }
    return v;
  };
  // approximate_sid.csv: per agent the final reward per step (mean over the seeds, bootstrap
  // interval), its ratio to the exact agent's seed by seed, the tables.
  std::string summary =
      "agent,runs,final_mean,final_low,final_high,average_mean,vs_exact_median,vs_exact_low,"
      "vs_exact_high,modules,table_entries,merged_rows_median,merged_rows_max,"
      "exact_over_entries,steps," +
      std::string(learning_columns) + "\n";
  const auto exact_final = values("sid_exact", "final_reward_per_step");
  const auto exact_entries = values("sid_exact", "table_entries");
  for (const SidAgent& kind : sid_agents) {
    if (rows[kind.name].empty()) {
      continue;
    }
    const auto finals = values(kind.name, "final_reward_per_step");
    const auto averages = values(kind.name, "average_reward_per_step");
    const auto entries = values(kind.name, "table_entries");
    const auto merged = values(kind.name, "merged_rows");
    std::vector<double> f;
    std::vector<double> a;
    std::vector<double> m;
    std::vector<double> num;
    std::vector<double> den;
    for (const auto& [seed, v] : finals) {
      f.push_back(v);
      a.push_back(averages.at(seed));
      m.push_back(merged.at(seed));
      const auto e = exact_final.find(seed);
      if (e != exact_final.end() && e->second > 0 && v > 0) {
        num.push_back(v);
        den.push_back(e->second);
      }
    }
    const Interval fi = bootstrap_mean(f);
    std::string ratio = ",,";
    if (!num.empty()) {
      const Interval r = bootstrap_paired_ratio(num, den);
      ratio = fmt::format("{},{},{}", exact(r.estimate), exact(r.low), exact(r.high));
    }
    // The tables' size: the modules' dense entries and, with merging, the merged rows' (the
    // largest over the seeds), against the exact agent's dense entries.
    const double merged_max = *std::max_element(m.begin(), m.end());
    const double own = entries.begin()->second + merged_max * double(sid_action_names.size());
    const std::string over =
        exact_entries.empty() ? "" : exact(exact_entries.begin()->second / own);
    summary += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", kind.name, f.size(), exact(fi.estimate),
        exact(fi.low), exact(fi.high), exact(bootstrap_mean(a).estimate), ratio,
        cols.at(rows[kind.name].front(), "modules"), exact(entries.begin()->second),
        exact(quartiles(m).median), exact(merged_max), over, options.sid_steps,
        fmt::format("{},{},{}", exact(options.sid_alpha), exact(options.sweep.gamma),
                    exact(options.sid_epsilon)));
  }
  // approximate_sid_curve.csv: per agent and step the reward per step since the previous point,
  // mean over the seeds with its bootstrap interval.
  std::string curve = "agent,steps,runs,window_mean,window_low,window_high\n";
  for (const SidAgent& kind : sid_agents) {
    for (const auto& [t, v] : windows[kind.name]) {
      const Interval w = bootstrap_mean(v);
      curve += fmt::format("{},{},{},{},{},{}\n", kind.name, t, v.size(), exact(w.estimate),
                           exact(w.low), exact(w.high));
    }
  }
  const auto& out = options.sweep.out;
  write_atomically(out / "approximate_sid_runs.csv", all_runs);
  write_atomically(out / "approximate_sid_curve_runs.csv", all_curves);
  write_atomically(out / "approximate_sid.csv", summary);
  write_atomically(out / "approximate_sid_curve.csv", curve);
  for (const char* name : {"approximate_sid.csv", "approximate_sid_curve.csv",
                           "approximate_sid_runs.csv", "approximate_sid_curve_runs.csv"}) {
    std::printf("%s\n", (out / name).c_str());
  }
}

}  // namespace

void approximate(const ApproximateOptions& options) {
  std::vector<std::uint64_t> seeds;
  for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
    seeds.push_back(std::uint64_t(s));
  }
  if (options.part == "grid" || options.part == "both") {
    std::vector<Run> runs;
    for (const GridAgent& kind : grid_agents) {
      for (std::uint64_t s : seeds) {
        runs.push_back({fmt::format("{}_s{:03}", kind.name, s),
                        [&kind, s, &options] { return run_grid(kind, s, options); }});
      }
    }
    const std::string record =
        fmt::format("{} goals={} cap={} curve_points={} eval_starts={} hold={}",
                    options.sweep.learning_settings(), options.goals, options.cap,
                    options.curve_points, options.eval_starts, options.hold);
    const auto start = std::chrono::steady_clock::now();
    if (auto contents = run_sweep("approximate_grid", runs, options.sweep, record)) {
      std::printf("approximate_grid: %zu runs, %.1f s in this command\n", runs.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      write_grid_csvs(*contents, options);
    }
  }
  if (options.part == "sid" || options.part == "both") {
    std::vector<Run> runs;
    for (const SidAgent& kind : sid_agents) {
      for (std::uint64_t s : seeds) {
        runs.push_back({fmt::format("{}_s{:03}", kind.name, s),
                        [&kind, s, &options] { return run_sid(kind, s, options); }});
      }
    }
    const std::string record =
        fmt::format("alpha={} gamma={} epsilon={} steps={} points={}", exact(options.sid_alpha),
                    exact(options.sweep.gamma), exact(options.sid_epsilon), options.sid_steps,
                    options.sid_points);
    const auto start = std::chrono::steady_clock::now();
    if (auto contents = run_sweep("approximate_sid", runs, options.sweep, record)) {
      std::printf("approximate_sid: %zu runs, %.1f s in this command\n", runs.size(),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      write_sid_csvs(*contents, options);
    }
  }
}

}  // namespace rewardc::experiments
