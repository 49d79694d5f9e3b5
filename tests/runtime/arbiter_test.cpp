// Arbiters and exploration on hand-computed tables, ties included.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <vector>

#include <rewardc/arbiter.hpp>
#include <rewardc/exploration.hpp>

using namespace rewardc;

namespace {

// Three modules, three actions. By hand:
//   nearest neighbor: max per action = {4, 5, 3}             -> action 1
//   greatest mass:    sums = {7, 6, 7}                        -> tie of 0 and 2
//   min worst loss:   losses Q1 - 5 = {-4, 0, -3}, Q2 - 4 = {0, -4, -1}, Q3 - 2 = {0, -1, 0};
//                     min per action = {-4, -4, -3}           -> action 2
const std::array<float, 3> q1{1, 5, 2};
const std::array<float, 3> q2{4, 0, 3};
const std::array<float, 3> q3{2, 1, 2};
const std::array<const float*, 3> all_rows{q1.data(), q2.data(), q3.data()};

std::array<int, 3> histogram(ArbiterKind kind, std::span<const float* const> rows, int draws) {
  Rng rng(11);
  std::array<double, 3> scratch{};
  std::array<int, 3> counts{};
  for (int i = 0; i < draws; ++i) {
    ++counts[std::size_t(arbitrate(kind, rows, scratch, rng))];
  }
  return counts;
}

}  // namespace

TEST_CASE("arbiter scores by hand") {
  std::array<double, 3> s{};
  arbiter_scores(ArbiterKind::nearest_neighbor, all_rows, s);
  CHECK(s == std::array<double, 3>{4, 5, 3});
  arbiter_scores(ArbiterKind::greatest_mass, all_rows, s);
  CHECK(s == std::array<double, 3>{7, 6, 7});
  arbiter_scores(ArbiterKind::min_worst_loss, all_rows, s);
  CHECK(s == std::array<double, 3>{-4, -4, -3});
}

TEST_CASE("arbiters choose by hand, ties at random") {
  CHECK(histogram(ArbiterKind::nearest_neighbor, all_rows, 300) == std::array<int, 3>{0, 300, 0});
  CHECK(histogram(ArbiterKind::min_worst_loss, all_rows, 300) == std::array<int, 3>{0, 0, 300});
  auto mass = histogram(ArbiterKind::greatest_mass, all_rows, 2000);
  CHECK(mass[1] == 0);
  CHECK(mass[0] > 850);
  CHECK(mass[2] > 850);
}

TEST_CASE("only the active modules vote") {
  // Without module 1: mass = {3, 6, 4} -> 1; nearest neighbor = {2, 5, 2} -> 1.
  // Modules 2 and 3 only: mass = {6, 1, 5} -> 0; min worst loss: {0,-4,-1} and {0,-1,0} -> 0.
  const std::array<const float*, 2> without_first{q2.data(), q3.data()};
  CHECK(histogram(ArbiterKind::greatest_mass, without_first, 50) == std::array<int, 3>{50, 0, 0});
  CHECK(histogram(ArbiterKind::min_worst_loss, without_first, 50) == std::array<int, 3>{50, 0, 0});
  const std::array<const float*, 2> first_and_third{q1.data(), q3.data()};
  CHECK(histogram(ArbiterKind::greatest_mass, first_and_third, 50) == std::array<int, 3>{0, 50, 0});
  // Nobody active: nothing prefers anything, every action is possible.
  auto none = histogram(ArbiterKind::nearest_neighbor, {}, 3000);
  for (int c : none) {
    CHECK(c > 850);
  }
}

TEST_CASE("ties hit every tied action and never another") {
  const std::vector<double> scores{1, 3, 3, 0, 3, 2.9999999};
  Rng rng(3);
  std::array<int, 6> counts{};
  for (int i = 0; i < 6000; ++i) {
    ++counts[std::size_t(argmax_random_tie(scores, rng))];
  }
  CHECK(counts[0] == 0);
  CHECK(counts[3] == 0);
  CHECK(counts[5] == 0);
  for (int a : {1, 2, 4}) {
    CHECK(counts[std::size_t(a)] > 1800);
    CHECK(counts[std::size_t(a)] < 2200);
  }
  // A unique maximum draws nothing from the stream.
  Rng untouched(3);
  Rng copy = untouched;
  const std::vector<double> single{0, 1, 0.5};
  CHECK(argmax_random_tie(single, untouched) == 1);
  CHECK(untouched == copy);
}

TEST_CASE("arbiter names round trip") {
  for (auto kind :
       {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
    CHECK(parse_arbiter(arbiter_name(kind)) == kind);
  }
  CHECK_FALSE(parse_arbiter("max"));
}

TEST_CASE("schedules") {
  CHECK(Schedule::constant(0.2).at(1000000) == 0.2);
  const Schedule lin = Schedule::linear(1.0, 0.1, 100);
  CHECK(lin.at(0) == 1.0);
  CHECK(lin.at(50) == Approx(0.55));
  CHECK(lin.at(100) == 0.1);
  CHECK(lin.at(5000) == 0.1);
  const Schedule ex = Schedule::exponential(1.0, 0.05, 0.5);
  CHECK(ex.at(0) == 1.0);
  CHECK(ex.at(3) == 0.125);
  CHECK(ex.at(10) == 0.05);
}

TEST_CASE("epsilon-greedy explores with probability epsilon") {
  Rng rng(5);
  std::array<int, 3> counts{};
  const ExplorationConfig greedy = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  const ExplorationConfig uniform = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  const ExplorationConfig mixed = ExplorationConfig::epsilon_greedy(Schedule::constant(0.3));
  for (int i = 0; i < 1000; ++i) {
    std::array<double, 3> s{0, 2, 1};
    CHECK(explore(greedy, s, 0, rng) == 1);
  }
  for (int i = 0; i < 9000; ++i) {
    std::array<double, 3> s{0, 2, 1};
    ++counts[std::size_t(explore(uniform, s, 0, rng))];
  }
  for (int c : counts) {
    CHECK(c > 2800);
    CHECK(c < 3200);
  }
  // P(best) = 0.7 + 0.3 / 3 = 0.8.
  int best = 0;
  for (int i = 0; i < 10000; ++i) {
    std::array<double, 3> s{0, 2, 1};
    best += explore(mixed, s, 0, rng) == 1;
  }
  CHECK(best > 7800);
  CHECK(best < 8200);
  // The schedule is read at step t: epsilon 1 at t = 0 decays linearly to 0 at t = 10.
  const ExplorationConfig decaying =
      ExplorationConfig::epsilon_greedy(Schedule::linear(1.0, 0.0, 10));
  for (int i = 0; i < 1000; ++i) {
    std::array<double, 3> s{0, 2, 1};
    CHECK(explore(decaying, s, 10, rng) == 1);
  }
}

TEST_CASE("Boltzmann draws in proportion to exp(score / temperature)") {
  // Scores {0, 2 ln 2, 0} at temperature 2: weights {1, 2, 1}, so P = {1/4, 1/2, 1/4}.
  Rng rng(8);
  const ExplorationConfig soft = ExplorationConfig::boltzmann(Schedule::constant(2.0));
  std::array<int, 3> counts{};
  for (int i = 0; i < 20000; ++i) {
    std::array<double, 3> s{0, 2 * std::log(2.0), 0};
    ++counts[std::size_t(explore(soft, s, 0, rng))];
  }
  CHECK(counts[0] == Approx(5000).margin(300));
  CHECK(counts[1] == Approx(10000).margin(300));
  CHECK(counts[2] == Approx(5000).margin(300));
  // A huge score gap at a small temperature: no overflow, always the best.
  for (int i = 0; i < 100; ++i) {
    std::array<double, 3> s{-1e6, 1e6, 0};
    CHECK(explore(ExplorationConfig::boltzmann(Schedule::constant(0.01)), s, 0, rng) == 1);
  }
}

TEST_CASE("bad exploration settings are refused") {
  CHECK_THROWS_AS(ExplorationConfig::epsilon_greedy(Schedule::constant(1.5)).validate(),
                  std::invalid_argument);
  CHECK_THROWS_AS(ExplorationConfig::boltzmann(Schedule::constant(0.0)).validate(),
                  std::invalid_argument);
  CHECK_THROWS_AS(ExplorationConfig::epsilon_greedy(Schedule::exponential(1, 0.1, 1.5)).validate(),
                  std::invalid_argument);
}
