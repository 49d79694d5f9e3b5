// Figure 1's results: its run files' rows read back as a table, and the CSVs summarized from
// them (medians by Kaplan-Meier, paired monolithic / modular ratios, the targets).
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "experiments.hpp"
#include "statistics.hpp"

namespace rewardc::experiments::figure1_results {

// The columns of one run's result file, in order.
inline constexpr const char* run_header =
    "agent,goals,seed,implementation,alpha,epsilon,status,steps,first_pass_steps,evaluations,"
    "trained_steps,reference_mean_steps,reference_exact,reference_lower_mean_steps,"
    "arbiter_mean_steps,arbiter_completed,arbiter_meets,own_status,own_steps,online_status,"
    "online_steps,final_mean_steps,final_completed,nn_reference_mean_steps,nn_meets,nn_status,"
    "nn_steps,note\n";

// The rows of a sweep's result files with their header's column names.
struct Table {
  std::map<std::string, std::size_t> column;
  std::vector<std::vector<std::string>> rows;
  const std::string& at(const std::vector<std::string>& row, const std::string& name) const {
    return row.at(column.at(name));
  }
};

Table table_of(const std::vector<std::string>& contents);

// One point's runs under one reading: the times (at the cap when censored) and the survival
// data, the runs that could not be allocated left out.
struct Reading {
  std::vector<SurvivalTime> runs;
  std::size_t reached = 0;
  std::size_t censored = 0;
};

Reading reading(const Table& table, const std::vector<const std::vector<std::string>*>& rows,
                const std::string& status_column, const std::string& steps_column);

// The Kaplan-Meier time where the estimated share still running falls to 1 - p (p = 0.5: the
// median), or nothing when it stays above ("not reached": no interpolation with the cap).
std::optional<double> km_quantile(const Reading& r, double p);

std::string text_of(const std::optional<double>& v);

// Why a point has no median: the cap ended too many runs (not_reached), or the agent's perfect
// agent (arbiter over exact values; for the monolithic agent the discounted optimum) itself
// fails the criterion on at least half of the layouts, so even exact values could not give a
// median (converged_failure). `arbiter_meets`: the layouts where it meets the criterion.
std::string median_status(const Reading& r, const std::optional<double>& median,
                          std::size_t arbiter_meets);

struct Point {
  std::string agent;
  std::int32_t goals = 0;
  std::vector<const std::vector<std::string>*> rows;
};

// The points of a table, (agent, goals) in first-seen order.
std::vector<Point> points_of(const Table& table, bool with_setting);

std::size_t count_of(const Table& table, const Point& point, const std::string& column,
                     const std::string& value);

// figure1.csv: per (agent, goals) the readings' Kaplan-Meier medians (against the shortest
// tour, the agent's own perfect agent, online; and against the perfect nearest-neighbor agent,
// the headline), and the context.
std::string summary_csv(const Table& table, const std::vector<Point>& points,
                        const Figure1Options& options);

// figure1_ratios.csv and figure1_targets.csv (the targets, per modular agent).
void ratio_csvs(const Table& table, const std::vector<Point>& points, const Figure1Options& options,
                std::string& ratios, std::string& targets);

}  // namespace rewardc::experiments::figure1_results
