// Simple driving (SID, Karlsson 1993/1994) as examples/sid.rwd describes it: a car on a road
// with sidewalks, obstacles and street lights, seen through a 3 x 3 window. Rules, and the
// choices made where the paper is vague: docs/environments.md.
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

// The spec's action order.
enum class SidAction : int {
  stay = 0,
  forward = 1,
  turn_left = 2,
  turn_right = 3,
  jump_left = 4,
  jump_right = 5
};
// The members of the spec's enumerations, by ordinal.
enum class SidObstacle : std::int32_t { none = 0, small = 1, large = 2 };
enum class SidLight : std::int32_t { none = 0, green = 1, yellow = 2, red = 3 };

// Which reward (and which jump rule) the world follows; docs/environments.md gives both.
enum class SidRules : std::int32_t {
  // examples/sid.rwd, the paper's reward as written: every step pays by the state it reached,
  // so a car standing on the road, or in a green light's row, is paid again on every step.
  literal = 0,
  // examples/sid_passing.rwd: the road pays each step that advances the car (forward or a
  // jump) and ends on the road; a light pays once, on the step the car arrives in its row;
  // a jump cannot carry the car over a light's row (it ends in that row).
  passing = 1
};

inline constexpr std::array<std::string_view, 6> sid_action_names = {
    "stay", "forward", "turn_left", "turn_right", "jump_left", "jump_right"};

struct SidConfig {
  SidRules rules = SidRules::literal;  // the reward: the paper's as written, or passing
  bool obstacles = true;               // false: no obstacle ever appears
  bool lights = true;                  // false: no street light ever appears
  bool moving_obstacles = true;        // obstacles come toward the car one row per step
  std::int32_t world_width = 7;        // columns, sidewalks included
  std::int32_t lanes = 3;              // road width; at least one sidewalk column on each side
  double curve_probability = 0.1;      // per new row: the road shifts one column
  double obstacle_density = 0.1;       // per road cell of a new row
  double large_fraction = 0.5;         // of the obstacles that appear, the share that is large
  std::int32_t light_gap_min = 6;      // rows between consecutive lights, at least 4
  std::int32_t light_gap_max = 12;
  std::int32_t green_steps = 4;  // the cycle: green, then yellow, then red, then green ...
  std::int32_t yellow_steps = 2;
  std::int32_t red_steps = 4;
  std::int32_t step_cap = 200;  // the episode is truncated after this many steps
};

class SidWorld {
 public:
  static constexpr std::int32_t rows = 3;         // the rows the car senses: 0 (its own) .. 2
  static constexpr std::int32_t light_range = 3;  // lights are seen up to 3 rows ahead
  // The spec's constants.
  static constexpr double c_road = 1;
  static constexpr double c_obst = 10;
  static constexpr double c_light = 20;

  // Throws std::invalid_argument for a configuration that cannot be laid out.
  explicit SidWorld(SidConfig config = {});

  std::span<const std::int32_t> reset(std::uint64_t seed);
  StepResult step(int action);

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return static_cast<int>(sid_action_names.size()); }
  std::span<const std::string_view> action_names() const { return sid_action_names; }

  // A text view of the world now (before the first reset too), north up, and a line of
  // status: for render() in Python's "ansi" mode and for debugging. Not a stable format.
  std::string render() const;

  const SidConfig& config() const { return config_; }
  // The car's column, 0 .. world_width-1.
  std::int32_t car_column() const { return car_; }
  // The first road column of row `row` (0 .. 2) ahead; the road is lanes columns wide.
  std::int32_t road_left(std::int32_t row) const {
    return road_left_[static_cast<std::size_t>(row)];
  }
  bool is_road(std::int32_t row, std::int32_t column) const;
  SidObstacle obstacle(std::int32_t row, std::int32_t column) const;
  // Rows from the car to the next light ahead (it may be beyond light_range); -1 without
  // lights.
  std::int32_t light_distance() const { return config_.lights ? light_distance_ : -1; }
  // The color the next light shows now, whether or not it is in view.
  SidLight light_color() const;
  std::int32_t steps() const { return steps_; }
  bool episode_over() const { return over_; }

  // The reward the rules' spec gives the transition that reached `observation` with
  // `action`: road + obstacle + street light (examples/sid.rwd for literal, the action
  // unused; examples/sid_passing.rwd for passing).
  static double reward_of(std::span<const std::int32_t> observation, int action,
                          SidRules rules = SidRules::literal);

  // For tests and scripted scenarios: puts an obstacle (or none) in a sensed cell, and
  // refreshes the observation. Ignored for a column outside the world.
  void place_obstacle(std::int32_t row, std::int32_t column, SidObstacle kind);

 private:
  std::int32_t drift(std::int32_t left);
  void spawn_obstacles(std::int32_t row);
  void new_light();
  void observe();

  SidConfig config_;
  ObservationLayout layout_;
  Rng rng_;
  std::vector<std::int32_t> observation_;  // road[-1..1][0..2], obst[-1..1][0..2], light, dist
  std::array<std::int32_t, rows> road_left_{};
  std::vector<std::int32_t> obstacles_;  // rows x world_width, row-major, SidObstacle values
  std::int32_t car_ = 0;
  std::int32_t light_distance_ = 0;
  std::int32_t light_offset_ = 0;  // the light's phase at clock 0
  std::int32_t steps_ = 0;         // since reset; also the clock of every light's cycle
  bool started_ = false;
  bool over_ = false;
};

static_assert(Environment<SidWorld>);

}  // namespace rewardc
