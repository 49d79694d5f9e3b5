// Figure 1's results read back and summarized (figure1_results.hpp).
#include "figure1_results.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include <fmt/format.h>

#include "sweep.hpp"

namespace rewardc::experiments::figure1_results {

Table table_of(const std::vector<std::string>& contents) {
  Table table;
  const auto header = parse_csv(run_header, false).at(0);
  for (std::size_t c = 0; c < header.size(); ++c) {
    table.column[header[c]] = c;
  }
  for (const std::string& text : contents) {
    for (auto& row : parse_csv(text, true)) {
      table.rows.push_back(std::move(row));
    }
  }
  return table;
}

Reading reading(const Table& table, const std::vector<const std::vector<std::string>*>& rows,
                const std::string& status_column, const std::string& steps_column) {
  Reading r;
  for (const auto* row : rows) {
    const std::string& status = table.at(*row, status_column);
    if (status != "reached" && status != "censored") {
      continue;  // unallocatable, n/a, off
    }
    const bool censored = status == "censored";
    r.runs.push_back({std::stod(table.at(*row, steps_column)), censored});
    (censored ? r.censored : r.reached) += 1;
  }
  return r;
}

// The Kaplan-Meier time where the estimated share still running falls to 1 - p (p = 0.5: the
// median), or nothing when it stays above ("not reached": no interpolation with the cap).
std::optional<double> km_quantile(const Reading& r, double p) {
  if (r.runs.empty()) {
    return std::nullopt;
  }
  for (const SurvivalPoint& point : kaplan_meier(r.runs)) {
    if (point.survival <= 1 - p + 1e-12) {
      return point.time;
    }
  }
  return std::nullopt;
}

std::string text_of(const std::optional<double>& v) {
  return v ? exact(*v) : "";
}

// Why a point has no median: the cap ended too many runs (not_reached), or the agent's perfect
// agent (arbiter over exact values; for the monolithic agent the discounted optimum) itself
// fails the criterion on at least half of the layouts, so even exact values could not give a
// median (converged_failure). `arbiter_meets`: the layouts where it meets the criterion.
std::string median_status(const Reading& r, const std::optional<double>& median,
                          std::size_t arbiter_meets) {
  if (r.runs.empty()) {
    return "unallocatable";
  }
  if (median) {
    return "reached";
  }
  if (2 * arbiter_meets <= r.runs.size()) {
    return "converged_failure";
  }
  return "not_reached";
}

// The points of a table, (agent, goals) in first-seen order.
std::vector<Point> points_of(const Table& table, bool with_setting) {
  std::vector<Point> points;
  std::map<std::string, std::size_t> index;
  for (const auto& row : table.rows) {
    std::string key = table.at(row, "agent") + "," + table.at(row, "goals");
    if (with_setting) {
      key += "," + table.at(row, "alpha") + "," + table.at(row, "epsilon");
    }
    auto [it, added] = index.try_emplace(key, points.size());
    if (added) {
      points.push_back({table.at(row, "agent"), std::stoi(table.at(row, "goals")), {}});
    }
    points[it->second].rows.push_back(&row);
  }
  return points;
}

std::size_t count_of(const Table& table, const Point& point, const std::string& column,
                     const std::string& value) {
  std::size_t n = 0;
  for (const auto* row : point.rows) {
    n += table.at(*row, column) == value ? 1 : 0;
  }
  return n;
}

namespace {

std::optional<double> median_of(const Table& table, const Point& point, const std::string& column) {
  std::vector<double> v;
  for (const auto* row : point.rows) {
    if (!table.at(*row, column).empty()) {
      v.push_back(std::stod(table.at(*row, column)));
    }
  }
  if (v.empty()) {
    return std::nullopt;
  }
  return quartiles(v).median;
}

}  // namespace

// figure1.csv: per (agent, goals) the readings' Kaplan-Meier medians, and the context. The
// nearest-neighbor reading's columns come last (before the learning settings), so that the
// older columns keep their numbers.
std::string summary_csv(const Table& table, const std::vector<Point>& points,
                        const Figure1Options& options) {
  std::string out =
      "agent,goals,implementation,runs,reached,censored,unallocatable,cap,km_q1,km_median,"
      "km_q3,median_status,first_pass_km_median,arbiter_meets,own_reached,own_km_median,"
      "own_km_q1,own_km_q3,own_median_status,own_runs,online_reached,online_km_median,"
      "online_median_status,online_runs,"
      "reference_mean_steps,reference_lower_mean_steps,arbiter_mean_steps,final_mean_steps,"
      "nn_reached,nn_km_median,nn_km_q1,nn_km_q3,nn_median_status,nn_meets,"
      "nn_reference_mean_steps,nn_over_tour," +
      std::string(learning_columns) + "\n";
  for (const Point& p : points) {
    const auto& first = *p.rows.at(0);
    const bool mono = table.at(first, "implementation") == "monolithic";
    const Reading tour = reading(table, p.rows, "status", "steps");
    const Reading own = reading(table, p.rows, "own_status", "own_steps");
    const Reading online = reading(table, p.rows, "online_status", "online_steps");
    // The old reading: the first evaluation that passed at all, survival data as well.
    Reading first_pass;
    for (const auto* row : p.rows) {
      if (table.at(*row, "status") == "unallocatable") {
        continue;
      }
      const std::string& f = table.at(*row, "first_pass_steps");
      first_pass.runs.push_back(
          {f.empty() ? std::stod(table.at(*row, "steps")) : std::stod(f), f.empty()});
    }
    const std::size_t meets = count_of(table, p, "arbiter_meets", "1");
    const auto median = km_quantile(tour, 0.5);
    const auto own_median = km_quantile(own, 0.5);
    const auto online_median = km_quantile(online, 0.5);
    const Reading nn = reading(table, p.rows, "nn_status", "nn_steps");
    const auto nn_median = km_quantile(nn, 0.5);
    const std::size_t nn_meets = count_of(table, p, "nn_meets", "1");
    // How much longer the nearest-neighbor walk is than the shortest tour, layout by layout.
    std::vector<double> over;
    for (const auto* row : p.rows) {
      const std::string& nn_mean = table.at(*row, "nn_reference_mean_steps");
      if (!nn_mean.empty()) {
        over.push_back(std::stod(nn_mean) / std::stod(table.at(*row, "reference_mean_steps")));
      }
    }
    const std::uint64_t cap = mono ? options.mono_cap : options.cap;
    out += fmt::format(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},"
        "{},{},{},{},{},{},{},{},{},{},{}\n",
        p.agent, p.goals, table.at(first, "implementation"), p.rows.size(), tour.reached,
        tour.censored, count_of(table, p, "status", "unallocatable"), cap,
        text_of(km_quantile(tour, 0.25)), text_of(median), text_of(km_quantile(tour, 0.75)),
        median_status(tour, median, meets),
        text_of(first_pass.runs.empty() ? std::nullopt : km_quantile(first_pass, 0.5)),
        std::to_string(meets), own.reached, text_of(own_median), text_of(km_quantile(own, 0.25)),
        text_of(km_quantile(own, 0.75)),
        own.runs.empty() ? "n/a" : median_status(own, own_median, own.runs.size()), own.runs.size(),
        online.reached, text_of(online_median),
        online.runs.empty() ? "off" : median_status(online, online_median, online.runs.size()),
        online.runs.size(), text_of(median_of(table, p, "reference_mean_steps")),
        text_of(median_of(table, p, "reference_lower_mean_steps")),
        text_of(median_of(table, p, "arbiter_mean_steps")),
        text_of(median_of(table, p, "final_mean_steps")), nn.reached, text_of(nn_median),
        text_of(km_quantile(nn, 0.25)), text_of(km_quantile(nn, 0.75)),
        median_status(nn, nn_median, nn_meets), std::to_string(nn_meets),
        text_of(median_of(table, p, "nn_reference_mean_steps")),
        over.empty() ? std::string() : exact(quartiles(over).median), table.at(first, "alpha"),
        exact(options.sweep.gamma), table.at(first, "epsilon"));
  }
  return out;
}

namespace {

// The per-seed times of a point under a reading, by seed (at the cap when censored).
std::map<std::string, std::pair<double, bool>> by_seed(const Table& table, const Point& p,
                                                       const std::string& status_column,
                                                       const std::string& steps_column) {
  std::map<std::string, std::pair<double, bool>> times;
  for (const auto* row : p.rows) {
    const std::string& status = table.at(*row, status_column);
    if (status == "reached" || status == "censored") {
      times[table.at(*row, "seed")] = {std::stod(table.at(*row, steps_column)),
                                       status == "censored"};
    }
  }
  return times;
}

struct Ratio {
  std::size_t pairs = 0;
  std::size_t mono_censored = 0;
  std::size_t agent_censored = 0;
  Interval ratio;
};

// Monolithic / modular per seed (the same layout), median and bootstrap interval; a censored
// time enters at its cap, so a ratio with a censored monolithic time is a lower bound, one with
// a censored modular time an upper bound (the counts say how many).
std::optional<Ratio> paired_ratio(const Table& table, const Point& mono, const Point& agent,
                                  const std::pair<std::string, std::string>& mono_columns,
                                  const std::pair<std::string, std::string>& agent_columns) {
  const auto m = by_seed(table, mono, mono_columns.first, mono_columns.second);
  const auto a = by_seed(table, agent, agent_columns.first, agent_columns.second);
  std::vector<double> num;
  std::vector<double> den;
  Ratio r;
  for (const auto& [seed, time] : a) {
    const auto it = m.find(seed);
    if (it == m.end()) {
      continue;
    }
    num.push_back(it->second.first);
    den.push_back(time.first);
    r.mono_censored += it->second.second ? 1 : 0;
    r.agent_censored += time.second ? 1 : 0;
  }
  if (num.empty()) {
    return std::nullopt;
  }
  r.pairs = num.size();
  r.ratio = bootstrap_paired_ratio(num, den);
  return r;
}

}  // namespace

// figure1_ratios.csv and figure1_targets.csv (the targets, per modular agent).
void ratio_csvs(const Table& table, const std::vector<Point>& points, const Figure1Options& options,
                std::string& ratios, std::string& targets) {
  ratios =
      "criterion,goals,agent,pairs,mono_censored,agent_censored,ratio_median,ratio_low,"
      "ratio_high\n";
  targets =
      "criterion,agent,best,median_10,ratio_10,ratio_10_low,ratio_10_high,medians,"
      "medians_missing,min_median,max_median,flatness\n";
  // Each reading: its name, the modular agents' columns, the monolithic agent's. "nn" judges
  // every agent against the one perfect nearest-neighbor agent of its layout (the headline),
  // "tour" against the shortest tour, "own" each agent against its own perfect agent (arbiter
  // over exact values; discounted optimum).
  struct ReadingColumns {
    std::string name;
    std::pair<std::string, std::string> columns;
    std::pair<std::string, std::string> mono_columns;
  };
  std::vector<ReadingColumns> readings = {
      {"nn", {"nn_status", "nn_steps"}, {"nn_status", "nn_steps"}},
      {"tour", {"status", "steps"}, {"status", "steps"}},
      {"own", {"own_status", "own_steps"}, {"own_status", "own_steps"}}};
  if (options.online) {
    readings.push_back(
        {"online", {"online_status", "online_steps"}, {"online_status", "online_steps"}});
  }
  for (const auto& [criterion, columns, mono_columns] : readings) {
    std::map<std::int32_t, const Point*> mono;
    for (const Point& p : points) {
      if (table.at(*p.rows.at(0), "implementation") == "monolithic") {
        mono[p.goals] = &p;
      }
    }
    struct Row {
      std::string agent;
      std::optional<double> median_10;
      std::optional<Ratio> ratio_10;
      std::vector<double> medians;
      std::size_t missing = 0;
    };
    std::vector<Row> rows;
    for (const Point& p : points) {
      if (table.at(*p.rows.at(0), "implementation") == "monolithic") {
        continue;
      }
      if (rows.empty() || rows.back().agent != p.agent) {
        rows.push_back({p.agent, {}, {}, {}, 0});
      }
      Row& row = rows.back();
      const auto median = km_quantile(reading(table, p.rows, columns.first, columns.second), 0.5);
      if (p.goals <= 50) {
        if (median) {
          row.medians.push_back(*median);
        } else {
          ++row.missing;
        }
      }
      const auto m = mono.find(p.goals);
      std::optional<Ratio> ratio;
      if (m != mono.end()) {
        ratio = paired_ratio(table, *m->second, p, mono_columns, columns);
      }
      if (ratio) {
        ratios +=
            fmt::format("{},{},{},{},{},{},{},{},{}\n", criterion, p.goals, p.agent, ratio->pairs,
                        ratio->mono_censored, ratio->agent_censored, exact(ratio->ratio.estimate),
                        exact(ratio->ratio.low), exact(ratio->ratio.high));
      }
      if (p.goals == 10) {
        row.median_10 = median;
        row.ratio_10 = ratio;
      }
    }
    // The best modular agent: the lowest median at 10 goals.
    std::size_t best = rows.size();
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (rows[k].median_10 &&
          (best == rows.size() || *rows[k].median_10 < *rows[best].median_10)) {
        best = k;
      }
    }
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const Row& row = rows[k];
      std::optional<double> low;
      std::optional<double> high;
      for (double v : row.medians) {
        low = low ? std::min(*low, v) : v;
        high = high ? std::max(*high, v) : v;
      }
      const bool flat_known = low && row.missing == 0;
      targets += fmt::format(
          "{},{},{},{},{},{},{},{},{},{},{},{}\n", criterion, row.agent, k == best ? 1 : 0,
          text_of(row.median_10), row.ratio_10 ? exact(row.ratio_10->ratio.estimate) : "",
          row.ratio_10 ? exact(row.ratio_10->ratio.low) : "",
          row.ratio_10 ? exact(row.ratio_10->ratio.high) : "", row.medians.size(), row.missing,
          text_of(low), text_of(high), flat_known ? exact(*high / *low) : "not_reached");
    }
  }
}

}  // namespace rewardc::experiments::figure1_results
