// The experiments' statistics against values worked out by hand.
#include <array>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include "statistics.hpp"

using namespace rewardc::experiments;

TEST_CASE("Kaplan-Meier: a censored run leaves the risk set without an event") {
  // S(1) = 4/5, S(2) = 4/5 * 3/4 = 0.6, the run censored at 3 leaves two at risk,
  // S(4) = 0.6 * 1/2 = 0.3: the median is 4, where the naive median of the times is 3.
  const std::array<SurvivalTime, 5> runs = {
      {{1, false}, {2, false}, {3, true}, {4, false}, {5, false}}};
  const auto curve = kaplan_meier(runs);
  REQUIRE(curve.size() == 4);
  CHECK(curve[0].survival == Approx(0.8));
  CHECK(curve[1].survival == Approx(0.6));
  CHECK(curve[2].time == 4);
  CHECK(curve[2].survival == Approx(0.3));
  CHECK(curve[3].survival == Approx(0.0));
  CHECK(kaplan_meier_median(runs) == 4.0);
}

TEST_CASE("Kaplan-Meier: at a tie the event comes before the censoring") {
  // Three at risk at t = 2, one event: S = 2/3; the censored run does not count as an event
  // and the last run's event at 3 takes S to 0.
  const std::array<SurvivalTime, 3> runs = {{{2, true}, {2, false}, {3, false}}};
  const auto curve = kaplan_meier(runs);
  REQUIRE(curve.size() == 2);
  CHECK(curve[0].survival == Approx(2.0 / 3.0));
  CHECK(kaplan_meier_median(runs) == 3.0);
}

TEST_CASE("Kaplan-Meier: a median is not reached while half the runs are censored") {
  const std::array<SurvivalTime, 4> runs = {{{10, false}, {50, true}, {50, true}, {50, true}}};
  CHECK_FALSE(kaplan_meier_median(runs).has_value());
  CHECK_THROWS_AS(kaplan_meier(std::span<const SurvivalTime>()), std::invalid_argument);
}

TEST_CASE("bootstrap: a constant sample has a point interval, others bracket the mean") {
  const std::vector<double> same = {5, 5, 5};
  const Interval c = bootstrap_mean(same);
  CHECK(c.estimate == 5);
  CHECK(c.low == 5);
  CHECK(c.high == 5);

  const std::vector<double> values = {1, 2, 3, 4, 10};
  const Interval i = bootstrap_mean(values);
  CHECK(i.estimate == Approx(4));
  CHECK(i.low < 4);
  CHECK(i.high > 4);
  CHECK(i.low >= 1);
  CHECK(i.high <= 10);
  // Seeded: the same data and options give the same interval; another seed moves it.
  const Interval again = bootstrap_mean(values);
  CHECK(again.low == i.low);
  CHECK(again.high == i.high);
  // (Five values have few distinct resample means; twenty spread ones have many.)
  std::vector<double> spread;
  for (int k = 1; k <= 20; ++k) {
    spread.push_back(0.1 * k * k + 1.0 / k);
  }
  CHECK(bootstrap_mean(spread, {10'000, 0.95, 2}).low != bootstrap_mean(spread).low);
  // A wider level gives a wider interval.
  const Interval wide = bootstrap_mean(values, {10'000, 0.99, 1});
  CHECK(wide.low <= i.low);
  CHECK(wide.high >= i.high);
  CHECK_THROWS_AS(bootstrap_mean(std::span<const double>()), std::invalid_argument);
  CHECK_THROWS_AS(bootstrap_mean(values, {0, 0.95, 1}), std::invalid_argument);
}

TEST_CASE("bootstrap: paired ratios are taken seed by seed") {
  // Each seed's ratio is 10 although the values spread: the interval is the point.
  const std::vector<double> num = {10, 200, 3000};
  const std::vector<double> den = {1, 20, 300};
  const Interval same = bootstrap_paired_ratio(num, den);
  CHECK(same.estimate == Approx(10));
  CHECK(same.low == Approx(10));
  CHECK(same.high == Approx(10));
  // Ratios 2, 3, 4: the median is 3, and no resample leaves [2, 4].
  const std::vector<double> n2 = {2, 6, 12};
  const std::vector<double> d2 = {1, 2, 3};
  const Interval r = bootstrap_paired_ratio(n2, d2);
  CHECK(r.estimate == Approx(3));
  CHECK(r.low >= 2);
  CHECK(r.high <= 4);
  CHECK(r.low < r.high);
  CHECK_THROWS_AS(bootstrap_paired_ratio(n2, std::vector<double>{1, 2}), std::invalid_argument);
  CHECK_THROWS_AS(bootstrap_paired_ratio(n2, std::vector<double>{1, 0, 3}), std::invalid_argument);
}

TEST_CASE("two-way bootstrap: rows and columns both resampled") {
  // A constant table: no spread at all.
  const std::vector<double> flat(6 * 4, 0.25);
  const Interval f = bootstrap_mean_two_way(flat, 6, 4);
  CHECK(f.estimate == 0.25);
  CHECK(f.low == Approx(0.25));
  CHECK(f.high == Approx(0.25));
  // Rows alone differ (a seed's effect): the interval is the one over the row means, within
  // the resampling's noise; columns alone differ (a layout's effect): the same by columns.
  std::vector<double> by_row;
  std::vector<double> by_column;
  std::vector<double> row_means;
  for (int i = 0; i < 20; ++i) {
    row_means.push_back(i % 5);
    for (int j = 0; j < 20; ++j) {
      by_row.push_back(i % 5);
      by_column.push_back(j % 5);
    }
  }
  const Interval rows = bootstrap_mean_two_way(by_row, 20, 20);
  const Interval columns = bootstrap_mean_two_way(by_column, 20, 20);
  const Interval one_way = bootstrap_mean(row_means);
  CHECK(rows.estimate == 2);
  CHECK(rows.low == Approx(one_way.low).margin(0.1));
  CHECK(rows.high == Approx(one_way.high).margin(0.1));
  CHECK(columns.low == Approx(one_way.low).margin(0.1));
  CHECK(columns.high == Approx(one_way.high).margin(0.1));
  // Both differ: wider than either alone.
  std::vector<double> both;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      both.push_back(i % 5 + j % 5);
    }
  }
  const Interval b = bootstrap_mean_two_way(both, 20, 20);
  CHECK(b.estimate == 4);
  CHECK(b.high - b.low > 1.2 * (rows.high - rows.low));
  CHECK(b.low < 4);
  CHECK(b.high > 4);
  CHECK_THROWS_AS(bootstrap_mean_two_way(flat, 5, 4), std::invalid_argument);
  CHECK_THROWS_AS(bootstrap_mean_two_way(std::vector<double>{}, 0, 0), std::invalid_argument);
}
