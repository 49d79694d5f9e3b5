// Arbiters: how the Q-values of the modules active in a state combine into one action
// (Whitehead, Karlsson & Tenenberg 1993; Karlsson 1994, section 5.4; Humphrys' W-learning).
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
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

// The one name table of the arbiters, in enum order: what the command line, Python, the
// reports and the analyzer (which uses this enumeration) call each one.
inline constexpr std::array<std::string_view, 3> arbiter_names = {
    "nearest_neighbor", "greatest_mass", "min_worst_loss"};

constexpr std::string_view arbiter_name(ArbiterKind kind) {
  return std::size_t(kind) < arbiter_names.size() ? arbiter_names[std::size_t(kind)] : "?";
}

constexpr std::optional<ArbiterKind> parse_arbiter(std::string_view name) {
  const auto at = std::find(arbiter_names.begin(), arbiter_names.end(), name);
  if (at == arbiter_names.end()) {
    return std::nullopt;
  }
  return ArbiterKind(at - arbiter_names.begin());
}

// arbiter_scores one module at a time, for agents that visit their active modules anyway:
// scores_begin, then scores_add with each active module's row in module order; when no row
// was added, every score is 0 instead (scores_none). `Scores` is a std::span<double> or a
// std::array<double, A>: with an array the action loops have a constant length and the
// running scores stay in registers. The order of the additions is arbiter_scores', so the
// results are the same bit for bit.
template <ArbiterKind Kind, class Scores>
constexpr void scores_begin(Scores& scores) {
  double start = std::numeric_limits<double>::infinity();  // min_worst_loss
  if constexpr (Kind == ArbiterKind::nearest_neighbor) {
    start = -std::numeric_limits<double>::infinity();
  } else if constexpr (Kind == ArbiterKind::greatest_mass) {
    start = 0.0;
  }
  std::fill(scores.begin(), scores.end(), start);
}

template <ArbiterKind Kind, class Scores>
constexpr void scores_add(Scores& scores, const float* row) {
  const std::size_t actions = scores.size();
  if constexpr (Kind == ArbiterKind::nearest_neighbor) {
    for (std::size_t a = 0; a < actions; ++a) {
      scores[a] = std::max(scores[a], double(row[a]));
    }
  } else if constexpr (Kind == ArbiterKind::greatest_mass) {
    for (std::size_t a = 0; a < actions; ++a) {
      scores[a] += double(row[a]);
    }
  } else {
    const double best = *std::max_element(row, row + actions);
    for (std::size_t a = 0; a < actions; ++a) {
      scores[a] = std::min(scores[a], double(row[a]) - best);
    }
  }
}

template <class Scores>
constexpr void scores_none(Scores& scores) {
  std::fill(scores.begin(), scores.end(), 0.0);
}

// The combined score of each action. `rows` holds one Q-row (scores.size() floats) per module
// active in the state. With no active module every action scores 0: nothing prefers any.
// Scores are doubles so that a sum of floats loses nothing the tie test could see.
inline void arbiter_scores(ArbiterKind kind, std::span<const float* const> rows,
                           std::span<double> scores) {
  if (rows.empty()) {
    scores_none(scores);
    return;
  }
  auto combine = [&]<ArbiterKind Kind>() {
    scores_begin<Kind>(scores);
    for (const float* row : rows) {
      scores_add<Kind>(scores, row);
    }
  };
  switch (kind) {
    case ArbiterKind::nearest_neighbor:
      combine.template operator()<ArbiterKind::nearest_neighbor>();
      return;
    case ArbiterKind::greatest_mass:
      combine.template operator()<ArbiterKind::greatest_mass>();
      return;
    case ArbiterKind::min_worst_loss:
      combine.template operator()<ArbiterKind::min_worst_loss>();
      return;
  }
}

// The index of a largest score, uniformly at random among exact ties. Draws from `rng` only
// when there is a tie, so untied decisions leave the stream alone. With a static extent (a
// constant action count) the loops have a constant length.
template <std::size_t Extent>
constexpr std::int32_t argmax_random_tie(std::span<const double, Extent> scores, Rng& rng) {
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

inline std::int32_t argmax_random_tie(std::span<const double> scores, Rng& rng) {
  return argmax_random_tie<std::dynamic_extent>(scores, rng);
}

inline std::int32_t arbitrate(ArbiterKind kind, std::span<const float* const> rows,
                              std::span<double> scratch, Rng& rng) {
  arbiter_scores(kind, rows, scratch);
  return argmax_random_tie(scratch, rng);
}

}  // namespace rewardc
