// Arbiters: how the Q-values of the modules active in a state combine into one action
// (Whitehead, Karlsson & Tenenberg 1993; Karlsson 1994, section 5.4; Humphrys' W-learning).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string_view>

#include "rewardc/rng.hpp"

namespace rewardc {

enum class ArbiterKind : std::uint8_t {
  nearest_neighbor,  // argmax_a max_i Q_i(x, a): the most confident module decides
  greatest_mass,     // argmax_a sum_i Q_i(x, a): a vote weighted by value
  min_worst_loss,    // argmax_a min_i [Q_i(x, a) - max_b Q_i(x, b)]: spare every module most
};

constexpr std::string_view arbiter_name(ArbiterKind kind) {
  switch (kind) {
    case ArbiterKind::nearest_neighbor:
      return "nearest_neighbor";
    case ArbiterKind::greatest_mass:
      return "greatest_mass";
    case ArbiterKind::min_worst_loss:
      return "min_worst_loss";
  }
  return "?";
}

constexpr std::optional<ArbiterKind> parse_arbiter(std::string_view name) {
  for (ArbiterKind kind :
       {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
    if (arbiter_name(kind) == name) {
      return kind;
    }
  }
  return std::nullopt;
}

// The combined score of each action. `rows` holds one Q-row (scores.size() floats) per module
// active in the state. With no active module every action scores 0: nothing prefers any.
// Scores are doubles so that a sum of floats loses nothing the tie test could see.
inline void arbiter_scores(ArbiterKind kind, std::span<const float* const> rows,
                           std::span<double> scores) {
  const std::size_t actions = scores.size();
  if (rows.empty()) {
    std::fill(scores.begin(), scores.end(), 0.0);
    return;
  }
  switch (kind) {
    case ArbiterKind::nearest_neighbor:
      std::fill(scores.begin(), scores.end(), -std::numeric_limits<double>::infinity());
      for (const float* row : rows) {
        for (std::size_t a = 0; a < actions; ++a) {
          scores[a] = std::max(scores[a], double(row[a]));
        }
      }
      return;
    case ArbiterKind::greatest_mass:
      std::fill(scores.begin(), scores.end(), 0.0);
      for (const float* row : rows) {
        for (std::size_t a = 0; a < actions; ++a) {
          scores[a] += double(row[a]);
        }
      }
      return;
    case ArbiterKind::min_worst_loss:
      std::fill(scores.begin(), scores.end(), std::numeric_limits<double>::infinity());
      for (const float* row : rows) {
        const double best = *std::max_element(row, row + actions);
        for (std::size_t a = 0; a < actions; ++a) {
          scores[a] = std::min(scores[a], double(row[a]) - best);
        }
      }
      return;
  }
}

// The index of a largest score, uniformly at random among exact ties. Draws from `rng` only
// when there is a tie, so untied decisions leave the stream alone.
inline std::int32_t argmax_random_tie(std::span<const double> scores, Rng& rng) {
  double best = scores[0];
  std::uint64_t ties = 1;
  for (std::size_t a = 1; a < scores.size(); ++a) {
    if (scores[a] > best) {
      best = scores[a];
      ties = 1;
    } else if (scores[a] == best) {
      ++ties;
    }
  }
  if (ties == 1) {
    return std::int32_t(std::find(scores.begin(), scores.end(), best) - scores.begin());
  }
  std::uint64_t pick = rng.below(ties);
  for (std::size_t a = 0; a < scores.size(); ++a) {
    if (scores[a] == best && pick-- == 0) {
      return std::int32_t(a);
    }
  }
  return 0;  // unreachable: `pick` < ties
}

inline std::int32_t arbitrate(ArbiterKind kind, std::span<const float* const> rows,
                              std::span<double> scratch, Rng& rng) {
  arbiter_scores(kind, rows, scratch);
  return argmax_random_tie(scratch, rng);
}

}  // namespace rewardc
