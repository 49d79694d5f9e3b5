// Figure 1's criterion, the parts that need no agent (docs/experiments.md): the references
// over the goals from grid distances alone (the shortest tour, the perfect nearest-neighbor
// agent's walk), a lower bound on the tour, and the rule that a pass must hold. Header-only,
// so that its unit test links nothing else.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <numeric>
#include <span>
#include <stdexcept>
#include <vector>

#include <rewardc/arbiter.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/rng.hpp>

namespace rewardc::experiments {

// Up to this many goals the reference tour is exact (Held-Karp: 2^N * N^2 operations per
// start); beyond, it is the heuristic's, an upper bound on the shortest tour.
inline constexpr std::size_t exact_tour_max_goals = 12;

namespace tour_detail {

// Distances between the points start, goals[0], ..., goals[n-1] (index 0 is the start).
inline std::vector<std::int32_t> distances(Cell start, std::span<const Cell> goals) {
  const std::size_t m = goals.size() + 1;
  const auto at = [&](std::size_t i) { return i == 0 ? start : goals[i - 1]; };
  std::vector<std::int32_t> d(m * m);
  for (std::size_t i = 0; i < m; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      d[i * m + j] = grid_distance(at(i), at(j));
    }
  }
  return d;
}

}  // namespace tour_detail

// The length of the shortest walk that starts on `start` and visits every goal, ending
// anywhere, in moves. In the obstacle-free 4-connected grid the fewest moves between two cells
// is their grid (Manhattan) distance, so this is the fewest steps any agent can take. Exact,
// by Held-Karp's dynamic programme over (visited set, last goal); at most 20 goals.
inline std::int32_t shortest_tour_exact(Cell start, std::span<const Cell> goals) {
  const std::size_t n = goals.size();
  if (n == 0) {
    return 0;
  }
  if (n > 20) {
    throw std::invalid_argument("shortest_tour_exact: at most 20 goals");
  }
  const std::vector<std::int32_t> d = tour_detail::distances(start, goals);
  const std::size_t m = n + 1;
  constexpr std::int32_t none = std::numeric_limits<std::int32_t>::max();
  const std::size_t full = std::size_t{1} << n;
  // best[mask * n + j]: the shortest walk from the start over the goals of mask, ending on j.
  std::vector<std::int32_t> best(full * n, none);
  for (std::size_t j = 0; j < n; ++j) {
    best[(std::size_t{1} << j) * n + j] = d[j + 1];
  }
  for (std::size_t mask = 1; mask < full; ++mask) {
    for (std::size_t j = 0; j < n; ++j) {
      const std::int32_t here = best[mask * n + j];
      if (here == none) {
        continue;
      }
      for (std::size_t k = 0; k < n; ++k) {
        if ((mask >> k) & 1U) {
          continue;
        }
        std::int32_t& there = best[(mask | (std::size_t{1} << k)) * n + k];
        there = std::min(there, here + d[(j + 1) * m + (k + 1)]);
      }
    }
  }
  return *std::min_element(best.begin() + std::ptrdiff_t((full - 1) * n), best.end());
}

// An upper bound on the shortest tour for any number of goals: the nearest-neighbor walk (ties
// to the goal listed first), then improved by 2-opt (reverse a stretch of the walk) and Or-opt
// (move a stretch of 1 to 3 goals elsewhere, in either direction) until neither shortens it.
inline std::int32_t tour_heuristic(Cell start, std::span<const Cell> goals) {
  const std::size_t n = goals.size();
  if (n == 0) {
    return 0;
  }
  const std::vector<std::int32_t> d = tour_detail::distances(start, goals);
  const std::size_t m = n + 1;
  const auto dist = [&](std::size_t a, std::size_t b) { return d[a * m + b]; };
  // The walk: p[0] the start, then the goals' point indices 1 .. n in visiting order.
  std::vector<std::size_t> p{0};
  std::vector<bool> taken(m, false);
  taken[0] = true;
  for (std::size_t step = 0; step < n; ++step) {
    std::size_t next = 0;
    for (std::size_t k = 1; k < m; ++k) {
      if (!taken[k] && (next == 0 || dist(p.back(), k) < dist(p.back(), next))) {
        next = k;
      }
    }
    taken[next] = true;
    p.push_back(next);
  }
  // The cost of the edge after position i (none after the last).
  const auto after = [&](std::size_t i) { return i + 1 < m ? dist(p[i], p[i + 1]) : 0; };
  for (bool improved = true; improved;) {
    improved = false;
    // 2-opt: reverse p[i+1 .. j].
    for (std::size_t i = 0; i + 1 < m; ++i) {
      for (std::size_t j = i + 2; j < m; ++j) {
        const std::int32_t before = after(i) + after(j);
        const std::int32_t now = dist(p[i], p[j]) + (j + 1 < m ? dist(p[i + 1], p[j + 1]) : 0);
        if (now < before) {
          std::reverse(p.begin() + std::ptrdiff_t(i + 1), p.begin() + std::ptrdiff_t(j + 1));
          improved = true;
        }
      }
    }
    // Or-opt: move p[i .. k] (k = i + len - 1) between p[j] and p[j+1], maybe reversed.
    for (std::size_t len = 1; len <= 3 && !improved; ++len) {
      for (std::size_t i = 1; i + len <= m && !improved; ++i) {
        const std::size_t k = i + len - 1;
        const bool has_next = k + 1 < m;
        const std::int32_t removed =
            dist(p[i - 1], p[i]) + after(k) - (has_next ? dist(p[i - 1], p[k + 1]) : 0);
        for (std::size_t j = 0; j < m && !improved; ++j) {
          if (j + 1 >= i && j <= k) {
            continue;  // j = i - 1 is where the stretch is; j inside it is no move
          }
          const bool open_end = j + 1 >= m;
          const std::int32_t cut = open_end ? 0 : dist(p[j], p[j + 1]);
          const std::int32_t forward =
              dist(p[j], p[i]) + (open_end ? 0 : dist(p[k], p[j + 1])) - cut;
          const std::int32_t backward =
              dist(p[j], p[k]) + (open_end ? 0 : dist(p[i], p[j + 1])) - cut;
          if (std::min(forward, backward) >= removed) {
            continue;
          }
          std::vector<std::size_t> stretch(p.begin() + std::ptrdiff_t(i),
                                           p.begin() + std::ptrdiff_t(k + 1));
          if (backward < forward) {
            std::reverse(stretch.begin(), stretch.end());
          }
          const std::size_t anchor = p[j];
          p.erase(p.begin() + std::ptrdiff_t(i), p.begin() + std::ptrdiff_t(k + 1));
          const auto at = std::find(p.begin(), p.end(), anchor);
          p.insert(at + 1, stretch.begin(), stretch.end());
          improved = true;
        }
      }
    }
  }
  std::int32_t total = 0;
  for (std::size_t i = 0; i + 1 < m; ++i) {
    total += dist(p[i], p[i + 1]);
  }
  return total;
}

// A lower bound on the shortest tour: the minimum spanning tree over the start and the goals
// (Prim). A walk from the start over every goal contains a spanning tree of those points.
inline std::int32_t tour_lower_bound(Cell start, std::span<const Cell> goals) {
  const std::size_t m = goals.size() + 1;
  const std::vector<std::int32_t> d = tour_detail::distances(start, goals);
  std::vector<std::int32_t> link(m, std::numeric_limits<std::int32_t>::max());
  std::vector<bool> in(m, false);
  link[0] = 0;
  std::int32_t total = 0;
  for (std::size_t added = 0; added < m; ++added) {
    std::size_t next = m;
    for (std::size_t k = 0; k < m; ++k) {
      if (!in[k] && (next == m || link[k] < link[next])) {
        next = k;
      }
    }
    in[next] = true;
    total += link[next];
    for (std::size_t k = 0; k < m; ++k) {
      link[k] = std::min(link[k], d[next * m + k]);
    }
  }
  return total;
}

// Where the monolithic Q-learner converges: the walk that maximizes the discounted return
// sum_i gamma^(T_i) (T_i the step of the i-th goal's first visit; every goal pays the same),
// in steps. Any walk's return is at most that of its order of first visits walked along
// shortest paths, so the best order is the best walk: a dynamic programme over (visited set,
// last goal), as Held-Karp's. Among orders of equal return (within 1e-12) the shortest.
// With gamma < 1 it takes near goals early, so it can be longer than the shortest tour.
inline std::int32_t discounted_optimal_tour(Cell start, std::span<const Cell> goals, double gamma) {
  const std::size_t n = goals.size();
  if (n == 0) {
    return 0;
  }
  if (n > 20) {
    throw std::invalid_argument("discounted_optimal_tour: at most 20 goals");
  }
  const std::vector<std::int32_t> d = tour_detail::distances(start, goals);
  const std::size_t m = n + 1;
  const std::size_t full = std::size_t{1} << n;
  std::vector<double> power(std::size_t(*std::max_element(d.begin(), d.end())) + 1, 1.0);
  for (std::size_t k = 1; k < power.size(); ++k) {
    power[k] = power[k - 1] * gamma;
  }
  // value[mask * m + last]: the best return still to come after visiting mask, standing on
  // point `last` (0 the start, only with mask 0), counted from now; steps: its walk's length.
  std::vector<double> value(full * m, 0.0);
  std::vector<std::int32_t> steps(full * m, 0);
  for (std::size_t mask = full - 1; mask-- > 0;) {
    for (std::size_t last = 0; last < m; ++last) {
      if ((last == 0) != (mask == 0) || (last > 0 && !((mask >> (last - 1)) & 1U))) {
        continue;
      }
      double best = -1;
      std::int32_t best_steps = 0;
      for (std::size_t k = 0; k < n; ++k) {
        if ((mask >> k) & 1U) {
          continue;
        }
        const std::size_t next = (mask | (std::size_t{1} << k)) * m + (k + 1);
        const std::int32_t dist = d[last * m + (k + 1)];
        const double v = power[std::size_t(dist)] * (1.0 + value[next]);
        const std::int32_t s = dist + steps[next];
        if (v > best + 1e-12 || (v > best - 1e-12 && s < best_steps)) {
          best = std::max(best, v);
          best_steps = s;
        }
      }
      value[mask * m + last] = best;
      steps[mask * m + last] = best_steps;
    }
  }
  return steps[0];
}

// The paper's reference: the perfect nearest-neighbor agent's walk from `start`, in steps.
// Each step takes a move that ends closest to the nearest unvisited goal, ties at random from
// `ties` (argmax_random_tie over the scores -distance, one draw per tied step); a goal is visited
// when the walk reaches it. That is the nearest-neighbor arbiter over the exact module values
// gamma^d / N for any 0 < gamma < 1 (the maximum of gamma^d is the minimum of d, with the same
// ties), so it is what a nearest-neighbor agent converges to, walked without its gamma: the same
// reference for every agent on a layout. It always finishes (each step shortens the distance to the
// nearest goal); -1 only if `limit` steps did not suffice.
inline std::int32_t nearest_neighbor_walk(Cell start, std::span<const Cell> goals,
                                          std::int32_t size, std::int32_t limit, Rng& ties) {
  std::vector<bool> visited(goals.size(), false);
  std::size_t left = goals.size();
  // As in the grid world, a goal counts when the walk arrives on it, not at the start.
  Cell at = start;
  std::array<double, 4> scores{};
  for (std::int32_t t = 0; left > 0; ++t) {
    if (t >= limit) {
      return -1;
    }
    for (int a = 0; a < 4; ++a) {
      const Cell next = grid_move(at, a, size);
      std::int32_t nearest = std::numeric_limits<std::int32_t>::max();
      for (std::size_t i = 0; i < goals.size(); ++i) {
        if (!visited[i]) {
          nearest = std::min(nearest, grid_distance(next, goals[i]));
        }
      }
      scores[std::size_t(a)] = -double(nearest);
    }
    at = grid_move(at, argmax_random_tie(std::span<const double>(scores), ties), size);
    for (std::size_t i = 0; i < goals.size(); ++i) {
      if (!visited[i] && goals[i] == at) {
        visited[i] = true;
        --left;
      }
    }
    if (left == 0) {
      return t + 1;
    }
  }
  return 0;  // no goals
}

// The reference tour of Figure 1's criterion: exact up to exact_tour_max_goals, else the
// heuristic's upper bound (the criterion is then at most that lenient).
inline std::int32_t reference_tour(Cell start, std::span<const Cell> goals) {
  return goals.size() <= exact_tour_max_goals ? shortest_tour_exact(start, goals)
                                              : tour_heuristic(start, goals);
}

// A pass that must hold: the criterion is met once `hold` consecutive evaluations have passed,
// and its time is the training step of the first of them (the onset of a pass that held).
// A failed evaluation resets the streak. first_pass() keeps the first evaluation that passed
// at all, the reading before (a lucky pass counted).
class HeldPass {
 public:
  explicit HeldPass(std::int32_t hold) : hold_(hold) {
    if (hold < 1) {
      throw std::invalid_argument("HeldPass: hold must be at least 1");
    }
  }
  // One evaluation at training step `t`; returns met() after it. Ignored once met.
  bool record(std::uint64_t t, bool passed) {
    if (met_) {
      return true;
    }
    if (!passed) {
      streak_ = 0;
      return false;
    }
    if (streak_ == 0) {
      onset_ = t;
    }
    if (first_pass_ == 0) {
      first_pass_ = t;
    }
    met_ = ++streak_ >= hold_;
    return met_;
  }
  bool met() const { return met_; }
  std::uint64_t time() const { return met_ ? onset_ : 0; }  // 0 while not met
  std::uint64_t first_pass() const { return first_pass_; }  // 0 while none passed
  std::int32_t streak() const { return streak_; }

 private:
  std::int32_t hold_;
  std::int32_t streak_ = 0;
  std::uint64_t onset_ = 0;
  std::uint64_t first_pass_ = 0;
  bool met_ = false;
};

}  // namespace rewardc::experiments
