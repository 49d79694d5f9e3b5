// The grid world of Whitehead, Karlsson & Tenenberg (1993) that examples/gridworld.rwd
// describes: visit N goal cells of a SIZE x SIZE grid. Rules: docs/environments.md.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <rewardc/environment.hpp>
#include <rewardc/rng.hpp>

namespace rewardc {

// A cell of a square grid; y grows with `up`.
struct Cell {
  std::int32_t x = 0;
  std::int32_t y = 0;
  friend bool operator==(const Cell&, const Cell&) = default;
};

// The four moves of the grid world and the fruit world, in their specs' order.
enum class GridAction : int { up = 0, down = 1, left = 2, right = 3 };

inline constexpr std::array<std::string_view, 4> grid_action_names = {"up", "down", "left",
                                                                      "right"};

// Where `action` leads from `from` in a size x size grid: a move into the border stays put.
inline Cell grid_move(Cell from, int action, std::int32_t size) {
  switch (static_cast<GridAction>(action)) {
    case GridAction::up:
      return {from.x, from.y + 1 < size ? from.y + 1 : from.y};
    case GridAction::down:
      return {from.x, from.y > 0 ? from.y - 1 : from.y};
    case GridAction::left:
      return {from.x > 0 ? from.x - 1 : from.x, from.y};
    case GridAction::right:
      return {from.x + 1 < size ? from.x + 1 : from.x, from.y};
  }
  return from;
}

// Manhattan distance: moves are the four compass steps and the grid has no walls inside, so
// this is the length of a shortest path.
inline std::int32_t grid_distance(Cell a, Cell b) {
  return (a.x > b.x ? a.x - b.x : b.x - a.x) + (a.y > b.y ? a.y - b.y : b.y - a.y);
}

struct GridWorldConfig {
  std::int32_t size = 20;        // the spec's SIZE
  std::int32_t goals = 10;       // the spec's N; at most size * size - 1 (the start is free)
  std::int32_t step_cap = 1000;  // the episode is truncated after this many steps
};

class GridWorld {
 public:
  // Throws std::invalid_argument for a configuration that cannot be laid out.
  explicit GridWorld(GridWorldConfig config = {});

  std::span<const std::int32_t> reset(std::uint64_t seed);
  StepResult step(int action);

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return static_cast<int>(grid_action_names.size()); }
  std::span<const std::string_view> action_names() const { return grid_action_names; }

  // A text view of the world now (before the first reset too), north up, and a line of
  // status: for render() in Python's "ansi" mode and for debugging. Not a stable format.
  std::string render() const;

  const GridWorldConfig& config() const { return config_; }
  // Goal i's cell this episode; slot `visited[i]` latches when the agent stands on it.
  std::span<const Cell> goals() const { return goals_; }
  Cell position() const { return position_; }
  bool visited(std::int32_t goal) const { return observation_[2 + goal] != 0; }
  std::int32_t visited_count() const { return visited_count_; }
  std::int32_t steps() const { return steps_; }
  bool episode_over() const { return over_; }

 private:
  GridWorldConfig config_;
  ObservationLayout layout_;
  Rng rng_;
  std::vector<std::int32_t> observation_;  // x, y, visited[0 .. N-1]
  std::vector<Cell> goals_;
  std::vector<std::int32_t> goal_at_;  // per cell (y * size + x): the goal there, or -1
  std::vector<std::int32_t> shuffle_;  // scratch for drawing distinct cells
  Cell position_;
  std::int32_t visited_count_ = 0;
  std::int32_t steps_ = 0;
  bool started_ = false;
  bool over_ = false;
};

static_assert(Environment<GridWorld>);

}  // namespace rewardc
