// HRA's layout generator against what numpy and HRA's published environment print: the golden
// values below were printed once by numpy 1.24.2 (Debian 12) and by HRA's
// environment/fruit_collection.py (FruitCollectionMini, rng=None) run as tabular/train.py
// runs it, and read in by hand.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "fruit_hra_layouts.hpp"

using rewardc::Cell;
using rewardc::FruitWorld;
using namespace rewardc::experiments;

namespace {

std::vector<std::int32_t> sorted_fruits(const HraLayout& layout) {
  std::vector<std::int32_t> f = layout.fruits(5);
  std::sort(f.begin(), f.end());
  return f;
}

}  // namespace

TEST_CASE("hra layouts: numpy's RandomState(1234), its randint and its shuffle") {
  // np.random.RandomState(1234).randint(0, 2**32, dtype=np.uint64), three times.
  NumpyLegacyRandom raw(1234);
  CHECK(raw.next32() == 822569775U);
  CHECK(raw.next32() == 2137449171U);
  CHECK(raw.next32() == 2671936806U);
  // [RandomState(1234).randint(0, 10) for _ in range(12)]
  NumpyLegacyRandom ints(1234);
  const std::vector<std::uint32_t> expected = {3, 6, 5, 4, 8, 9, 1, 7, 9, 6, 8, 0};
  std::vector<std::uint32_t> got;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    got.push_back(ints.below(10));
  }
  CHECK(got == expected);
  // [RandomState(7).randint(0, 3) for _ in range(8)]: mask 3, the value 3 redrawn.
  NumpyLegacyRandom small(7);
  got.clear();
  for (int k = 0; k < 8; ++k) {
    got.push_back(small.below(3));
  }
  CHECK(got == std::vector<std::uint32_t>{0, 1, 2, 0, 1, 2, 0, 1});
  // l = list(range(10)); RandomState(1234).shuffle(l)
  NumpyLegacyRandom shuffler(1234);
  std::array<int, 10> order = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9};
  shuffler.shuffle(order);
  CHECK(order == std::array<int, 10>{7, 2, 9, 1, 0, 8, 4, 5, 6, 3});
}

TEST_CASE("hra layouts: resets of HRA's stream as its environment prints them") {
  const std::vector<HraLayout> layouts = hra_layouts(1207);
  // HRA printed (player_pos_x, player_pos_y) and the indices of mini_target; our start is the
  // mirror (y, x).
  struct Golden {
    std::size_t reset;
    Cell hra_start;
    std::vector<std::int32_t> fruits;
  };
  const std::vector<Golden> golden = {
      {0, {5, 4}, {0, 3, 4, 5, 6}},    {1, {6, 8}, {3, 4, 6, 7, 8}},
      {2, {2, 6}, {2, 4, 5, 6, 8}},    {9, {4, 0}, {0, 3, 6, 8, 9}},
      {1188, {2, 1}, {2, 3, 4, 7, 9}}, {1202, {7, 1}, {4, 6, 7, 8, 9}},
      {1206, {1, 8}, {1, 3, 5, 8, 9}},
  };
  for (const Golden& g : golden) {
    INFO("reset " << g.reset);
    CHECK(layouts[g.reset].start == Cell{g.hra_start.y, g.hra_start.x});
    CHECK(sorted_fruits(layouts[g.reset]) == g.fruits);
    CHECK(hra_layout(g.reset).start == layouts[g.reset].start);
  }
  // Reset 2, the first evaluation episode, starts on fruit 6's cell (6, 2), which HRA's start
  // test lets through (it compares (x, y) with (row, column) entries); so does reset 1188.
  CHECK(layouts[2].start == FruitWorld::fruit_cells[6]);
  CHECK(layouts[2].start_on_fruit(5));
  CHECK(layouts[1188].start_on_fruit(5));
  CHECK_FALSE(layouts[0].start_on_fruit(5));
  // 24 of the 1,207 resets start on a placed fruit (HRA's printout), and only ever on the four
  // cells off the diagonal whose mirror is no fruit cell.
  std::int32_t on_fruit = 0;
  for (const HraLayout& layout : layouts) {
    if (layout.start_on_fruit(5)) {
      ++on_fruit;
      CHECK(std::find(FruitWorld::fruit_cells.begin(), FruitWorld::fruit_cells.end(),
                      Cell{layout.start.y, layout.start.x}) == FruitWorld::fruit_cells.end());
    }
  }
  CHECK(on_fruit == 24);
}

TEST_CASE("hra layouts: the protocol's schedule and its final 50 evaluation episodes") {
  // Evaluation 0 takes resets 2 .. 6, training episode 0 reset 7, the final evaluation (after
  // 200 training episodes) resets 1202 .. 1206.
  CHECK(hra_evaluation_reset(0, 0, 5) == 2);
  CHECK(hra_evaluation_reset(0, 4, 5) == 6);
  CHECK(hra_training_reset(0, 5) == 7);
  CHECK(hra_evaluation_reset(1, 0, 5) == 8);
  CHECK(hra_training_reset(199, 5) == 1201);
  CHECK(hra_evaluation_reset(200, 4, 5) == 1206);
  // The last 10 evaluations: the 50 episodes HRA's reported result is the mean of. Their
  // optimal tour averages 25.00 steps counting a fruit under the start as eaten (the issue's
  // figure), 25.04 under the world's rules: one of them starts on a fruit, 2 steps more.
  const std::vector<HraLayout> layouts = hra_layouts(1207);
  std::int32_t naive = 0;
  std::int32_t rules = 0;
  std::int32_t on_fruit = 0;
  for (std::size_t j = 191; j <= 200; ++j) {
    for (std::size_t e = 0; e < 5; ++e) {
      const HraLayout& layout = layouts[hra_evaluation_reset(j, e, 5)];
      const std::vector<Cell> fruits = layout.fruit_cells(5);
      naive += shortest_tour_exact(layout.start, fruits);
      rules += fruit_optimal_tour(layout.start, fruits);
      on_fruit += layout.start_on_fruit(5) ? 1 : 0;
    }
  }
  CHECK(naive == 1250);
  CHECK(rules == 1252);
  CHECK(on_fruit == 1);
}

TEST_CASE("hra layouts: the optimal tour with a fruit under the start") {
  // Fruit 2 at (1, 2) under the start, fruit 4 at (4, 4): step off and back (2), then 5 steps;
  // or walk on and come back later: (1, 2) -> (4, 4) -> (1, 2) = 10. 7 it is.
  const std::vector<Cell> fruits = {FruitWorld::fruit_cells[2], FruitWorld::fruit_cells[4]};
  CHECK(shortest_tour_exact(Cell{1, 2}, fruits) == 5);
  CHECK(fruit_optimal_tour(Cell{1, 2}, fruits) == 7);
  // On the border a move into it eats the fruit in 1 step: (0, 0) then (4, 4) is 1 + 8.
  const std::vector<Cell> corner = {FruitWorld::fruit_cells[0], FruitWorld::fruit_cells[4]};
  CHECK(fruit_optimal_tour(Cell{0, 0}, corner) == 9);
  // Off the fruits it is the shortest tour.
  CHECK(fruit_optimal_tour(Cell{2, 2}, fruits) == shortest_tour_exact(Cell{2, 2}, fruits));
}
