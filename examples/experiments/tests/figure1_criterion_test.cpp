// Figure 1's references (the shortest tour, the perfect nearest-neighbor agent's walk), the
// tour's bounds and the rule that a pass must hold, against values worked out by hand.
#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

#include <rewardc/rng.hpp>

#include "figure1_criterion.hpp"
#include "grid_task.hpp"

using namespace rewardc;
using namespace rewardc::experiments;

TEST_CASE("reference tour: the shortest walk is not the nearest-neighbor walk") {
  // On one row: start x = 5, goals x = 7, 1, 10. Nearest first: 7 (2), 10 (3), 1 (9) = 14.
  // The shortest walk goes to 1 first (4), then 7 (6) and 10 (3) = 13. The spanning tree over
  // 1, 5, 7, 10 is the line itself: 9.
  const std::array<Cell, 3> goals = {{{7, 0}, {1, 0}, {10, 0}}};
  const Cell start{5, 0};
  CHECK(shortest_tour_exact(start, goals) == 13);
  CHECK(tour_heuristic(start, goals) == 13);  // 2-opt finds it
  CHECK(tour_lower_bound(start, goals) == 9);
  CHECK(reference_tour(start, goals) == 13);
}

TEST_CASE("discounted optimum: near goals first, longer than the shortest tour") {
  // The row of the first case: order 7, 10, 1 arrives at T = 2, 5, 14; order 1, 7, 10 at 4,
  // 10, 13; order 7, 1, 10 at 2, 8, 17. With gamma 0.9 the returns are 1.629, 1.259 and
  // 1.407: the first wins, 14 steps, where the shortest tour is 13. With gamma 0.999 the
  // return is about 3 - 0.001 * sum(T) (21 against 27 and 27): the same order.
  const std::array<Cell, 3> goals = {{{7, 0}, {1, 0}, {10, 0}}};
  CHECK(discounted_optimal_tour({5, 0}, goals, 0.9) == 14);
  CHECK(discounted_optimal_tour({5, 0}, goals, 0.999) == 14);
  CHECK(discounted_optimal_tour({5, 0}, goals, 0.5) == 14);
  // The square's two orders tie on return and steps: 12.
  const std::array<Cell, 3> corners = {{{4, 4}, {0, 4}, {4, 0}}};
  CHECK(discounted_optimal_tour({0, 0}, corners, 0.9) == 12);
  const std::array<Cell, 1> one = {{{4, 0}}};
  CHECK(discounted_optimal_tour({1, 2}, one, 0.9) == 5);
  CHECK(discounted_optimal_tour({1, 2}, {}, 0.9) == 0);
}

TEST_CASE("reference tour: small cases by hand") {
  CHECK(shortest_tour_exact({3, 3}, {}) == 0);
  CHECK(tour_heuristic({3, 3}, {}) == 0);
  CHECK(tour_lower_bound({3, 3}, {}) == 0);
  // One goal: its grid distance, |4 - 1| + |0 - 2| = 5.
  const std::array<Cell, 1> one = {{{4, 0}}};
  CHECK(shortest_tour_exact({1, 2}, one) == 5);
  CHECK(tour_heuristic({1, 2}, one) == 5);
  CHECK(tour_lower_bound({1, 2}, one) == 5);
  // The corners of a 4 x 4 square from (0, 0): three sides, 12 (the fourth is never walked).
  const std::array<Cell, 3> corners = {{{4, 4}, {0, 4}, {4, 0}}};
  CHECK(shortest_tour_exact({0, 0}, corners) == 12);
  CHECK(tour_heuristic({0, 0}, corners) == 12);
  CHECK(tour_lower_bound({0, 0}, corners) == 12);
  // Start in the middle of two goals 3 away on either side: 3 + 6 = 9; the tree is 6.
  const std::array<Cell, 2> sides = {{{2, 5}, {8, 5}}};
  CHECK(shortest_tour_exact({5, 5}, sides) == 9);
  CHECK(tour_lower_bound({5, 5}, sides) == 6);
  CHECK_THROWS_AS(shortest_tour_exact({0, 0}, std::vector<Cell>(21, Cell{1, 1})),
                  std::invalid_argument);
}

TEST_CASE("reference tour: the heuristic is bounded by the exact tour and the tree") {
  // Random layouts of 2 to 11 goals on the 20 x 20 grid: lower bound <= exact <= heuristic,
  // and reference_tour is the exact one up to exact_tour_max_goals.
  Rng rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const std::size_t n = 2 + std::size_t(rng.below(10));
    std::vector<Cell> goals;
    for (std::size_t k = 0; k < n; ++k) {
      goals.push_back({std::int32_t(rng.below(20)), std::int32_t(rng.below(20))});
    }
    const Cell start{std::int32_t(rng.below(20)), std::int32_t(rng.below(20))};
    const std::int32_t exact = shortest_tour_exact(start, goals);
    const std::int32_t heuristic = tour_heuristic(start, goals);
    CHECK(tour_lower_bound(start, goals) <= exact);
    CHECK(exact <= heuristic);
    CHECK(reference_tour(start, goals) == exact);
    CHECK(discounted_optimal_tour(start, goals, 0.9) >= exact);
  }
}

TEST_CASE("nearest-neighbor reference: by hand") {
  // The row of the first case: nearest first, 7 (2), 10 (3), 1 (9) = 14, no tie to draw.
  const std::array<Cell, 3> goals = {{{7, 0}, {1, 0}, {10, 0}}};
  Rng ties(1);
  CHECK(nearest_neighbor_walk({5, 0}, goals, 20, 1000, ties) == 14);
  // Two goals 3 away on either side: whichever the tie picks, 3 + 6 = 9.
  const std::array<Cell, 2> sides = {{{2, 5}, {8, 5}}};
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    Rng draws(seed);
    CHECK(nearest_neighbor_walk({5, 5}, sides, 20, 1000, draws) == 9);
  }
  // One goal: its grid distance; none: 0; too small a limit: -1.
  const std::array<Cell, 1> one = {{{4, 0}}};
  CHECK(nearest_neighbor_walk({1, 2}, one, 20, 1000, ties) == 5);
  CHECK(nearest_neighbor_walk({1, 2}, {}, 20, 1000, ties) == 0);
  CHECK(nearest_neighbor_walk({5, 0}, goals, 20, 13, ties) == -1);
}

TEST_CASE("nearest-neighbor reference: the perfect nearest-neighbor arbiter, for any gamma") {
  // On random layouts the walk is the nearest-neighbor arbiter over the exact module values
  // (perfect_arbiter_steps) at gamma 0.9 and 0.5, tie draw for tie draw, and never shorter
  // than the shortest tour: one reference whatever the agent's gamma.
  Rng rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    const std::size_t n = 1 + std::size_t(rng.below(10));
    std::vector<Cell> goals;
    while (goals.size() < n) {
      const Cell c{std::int32_t(rng.below(20)), std::int32_t(rng.below(20))};
      if (std::find(goals.begin(), goals.end(), c) == goals.end()) {
        goals.push_back(c);
      }
    }
    FixedGoalGrid grid(20, goals, 1000);
    const Cell start = grid.free_cells()[std::size_t(rng.below(grid.free_cells().size()))];
    Rng a(std::uint64_t(trial), 3);
    const std::int32_t walk = nearest_neighbor_walk(start, goals, 20, 1000, a);
    for (double gamma : {0.9, 0.5}) {
      Rng b(std::uint64_t(trial), 3);
      CHECK(perfect_arbiter_steps(grid, start, ArbiterKind::nearest_neighbor, gamma, 1000, b) ==
            walk);
    }
    CHECK(walk >= shortest_tour_exact(start, goals));
  }
}

TEST_CASE("pass rule: a pass counts once it held for `hold` evaluations") {
  HeldPass pass(3);
  CHECK_FALSE(pass.record(1000, true));   // a lucky pass ...
  CHECK_FALSE(pass.record(2000, false));  // ... that did not hold
  CHECK(pass.first_pass() == 1000);
  CHECK_FALSE(pass.record(3000, true));
  CHECK_FALSE(pass.record(4000, true));
  CHECK(pass.streak() == 2);
  CHECK_FALSE(pass.met());
  CHECK(pass.time() == 0);
  CHECK(pass.record(5000, true));
  CHECK(pass.met());
  CHECK(pass.time() == 3000);  // the onset of the streak that held
  CHECK(pass.first_pass() == 1000);
  CHECK(pass.record(6000, false));  // met stays met
  CHECK(pass.time() == 3000);
}

TEST_CASE("pass rule: hold 1 is the first pass; hold 0 is refused") {
  HeldPass pass(1);
  CHECK_FALSE(pass.record(1000, false));
  CHECK(pass.first_pass() == 0);
  CHECK(pass.record(2000, true));
  CHECK(pass.time() == 2000);
  CHECK_THROWS_AS(HeldPass(0), std::invalid_argument);
}
