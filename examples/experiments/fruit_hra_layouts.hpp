// Hybrid Reward Architecture's fruit layouts (van Seijen et al. 2017; the published
// environment's FruitCollectionMini), reproduced draw for draw, so that `fruit-hra` evaluates
// every agent on HRA's own evaluation episodes; and the exact optimal tour under the world's
// rules when a start sits on a fruit. Header-only, so that its unit test links nothing else.
//
// What HRA's code does, in our words:
// - The environment owns its generator, numpy's legacy RandomState(1234), whatever the run's
//   seed: every HRA run, whatever its seed, sees the same stream of layouts.
// - A reset draws the start as randint(0, 10) for x, then for y, again until (x, y) is not one
//   of its ten listed fruit entries; then shuffles a copy of the ten entries and places the
//   first five.
// - Its entries are (row, column): entry [a, b] puts the fruit at x = b, y = a. FruitWorld
//   lists the same entries in the same order as cells {x = a, y = b}, that is HRA's world
//   mirrored in its diagonal. The fruit world has no walls and its four moves map onto each
//   other under the mirror, so every walk, distance and step count is the same; we keep
//   FruitWorld's frame and mirror HRA's start instead: HRA's (x, y) is our (y, x).
// - The start test compares (x, y) with the (row, column) entries, so it keeps the start off
//   the mirror image of the fruit cells, not off the fruit cells: for the four entries that are
//   not on the diagonal or its mirror pair, (1, 2), (3, 6), (5, 7) and (6, 2) in our frame, a
//   start can be a fruit cell. Such a fruit is not eaten at the start (HRA checks for fruit
//   after a move), only by a step that ends on its cell: FruitWorld::reset(start, fruits) does
//   the same, and fruit_optimal_tour counts it.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <random>
#include <span>
#include <stdexcept>
#include <vector>

#include <rewardc/fruit.hpp>
#include <rewardc/gridworld.hpp>

#include "figure1_criterion.hpp"

namespace rewardc::experiments {

// HRA's environment's own seed (environment/fruit_collection.py, rng=None).
inline constexpr std::uint32_t hra_environment_seed = 1234;

// numpy's legacy RandomState made from an integer seed: MT19937 seeded by Matsumoto and
// Nishimura's init_genrand, the same seeding as std::mt19937's (the unit test checks the first
// outputs against numpy's).
class NumpyLegacyRandom {
 public:
  explicit NumpyLegacyRandom(std::uint32_t seed) : mt_(seed) {}

  std::uint32_t next32() { return static_cast<std::uint32_t>(mt_()); }

  // A uniform integer in 0 .. max, as numpy draws one below 2^32 (random_interval, and
  // randint's masked bounded draw): a 32-bit output masked to the fewest low bits that hold
  // max, drawn again while above max. max 0 draws nothing.
  std::uint32_t interval(std::uint32_t max) {
    if (max == 0) {
      return 0;
    }
    std::uint32_t mask = max;
    for (std::uint32_t shift = 1; shift < 32; shift *= 2) {
      mask |= mask >> shift;
    }
    for (;;) {
      const std::uint32_t value = next32() & mask;
      if (value <= max) {
        return value;
      }
    }
  }

  // randint(0, bound) for bound >= 1.
  std::uint32_t below(std::uint32_t bound) { return interval(bound - 1); }

  // shuffle() of a Python list: from the last element down to the second, element i swapped
  // with element interval(i).
  template <class T, std::size_t n>
  void shuffle(std::array<T, n>& values) {
    for (std::size_t i = n; i-- > 1;) {
      std::swap(values[i], values[interval(static_cast<std::uint32_t>(i))]);
    }
  }

 private:
  std::mt19937 mt_;
};

// One reset's layout in FruitWorld's frame.
struct HraLayout {
  Cell start;
  // The ten fruit indices (into FruitWorld::fruit_cells) in the shuffled order: an episode
  // with n fruits places the first n (HRA places 5).
  std::array<std::int32_t, FruitWorld::fruit_count> order{};

  std::vector<std::int32_t> fruits(std::int32_t n) const {
    return {order.begin(), order.begin() + n};
  }
  std::vector<Cell> fruit_cells(std::int32_t n) const {
    std::vector<Cell> cells;
    for (std::int32_t i = 0; i < n; ++i) {
      cells.push_back(FruitWorld::fruit_cells[static_cast<std::size_t>(order[std::size_t(i)])]);
    }
    return cells;
  }
  // The start is the cell of one of the first n fruits.
  bool start_on_fruit(std::int32_t n) const {
    const std::vector<Cell> cells = fruit_cells(n);
    return std::find(cells.begin(), cells.end(), start) != cells.end();
  }
};

// HRA's generator of layouts, reset after reset. `seed` 1234 is HRA's stream; another seed
// draws fresh layouts from the same distribution.
class HraLayoutStream {
 public:
  explicit HraLayoutStream(std::uint32_t seed = hra_environment_seed) : random_(seed) {}

  HraLayout next() {
    HraLayout layout;
    for (;;) {
      // HRA's frame: x first, then y.
      const auto x = static_cast<std::int32_t>(random_.below(FruitWorld::size));
      const auto y = static_cast<std::int32_t>(random_.below(FruitWorld::size));
      // HRA tests its (x, y) against the (row, column) entries, FruitWorld's cells as listed.
      const Cell as_listed{x, y};
      if (std::find(FruitWorld::fruit_cells.begin(), FruitWorld::fruit_cells.end(), as_listed) ==
          FruitWorld::fruit_cells.end()) {
        layout.start = Cell{y, x};  // mirrored into FruitWorld's frame
        break;
      }
    }
    for (std::int32_t i = 0; i < FruitWorld::fruit_count; ++i) {
      layout.order[static_cast<std::size_t>(i)] = i;
    }
    random_.shuffle(layout.order);
    return layout;
  }

 private:
  NumpyLegacyRandom random_;
};

// Resets 0 .. count - 1 of HRA's environment.
inline std::vector<HraLayout> hra_layouts(std::size_t count,
                                          std::uint32_t seed = hra_environment_seed) {
  HraLayoutStream stream(seed);
  std::vector<HraLayout> layouts(count);
  for (HraLayout& layout : layouts) {
    layout = stream.next();
  }
  return layouts;
}

// Reset k of HRA's environment.
inline HraLayout hra_layout(std::size_t k) {
  return hra_layouts(k + 1).back();
}

// Which reset of HRA's stream each episode of its tabular protocol gets (tabular/train.py and
// experiment.py, epoch_size 1): reset 0 is made by the environment's constructor and reset 1
// by the experiment's, neither played; then evaluation j's episodes (j = 0 .. episodes) take
// one reset each, and training episode j the one after them.
inline std::size_t hra_evaluation_reset(std::size_t evaluation, std::size_t episode,
                                        std::size_t eval_episodes) {
  return 2 + evaluation * (eval_episodes + 1) + episode;
}
inline std::size_t hra_training_reset(std::size_t episode, std::size_t eval_episodes) {
  return 2 + episode * (eval_episodes + 1) + eval_episodes;
}

// The fewest steps that eat every fruit of `fruits` from `start` under the fruit world's rules.
// A fruit under the start is eaten only by a step that ends on its cell, so there the walk's
// first step (to a neighbour, or into the border, staying and eating) comes before the
// shortest tour from where it leads; anywhere else it is the shortest tour itself (Figure 1's
// exact tour: the world has no walls inside).
inline std::int32_t fruit_optimal_tour(Cell start, std::span<const Cell> fruits) {
  if (std::find(fruits.begin(), fruits.end(), start) == fruits.end()) {
    return shortest_tour_exact(start, fruits);
  }
  std::int32_t best = std::numeric_limits<std::int32_t>::max();
  for (int action = 0; action < 4; ++action) {
    best = std::min(best, shortest_tour_exact(grid_move(start, action, FruitWorld::size), fruits));
  }
  return 1 + best;
}

}  // namespace rewardc::experiments
