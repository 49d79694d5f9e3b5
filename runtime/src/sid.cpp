// The simple-driving world's rules; docs/environments.md states them for readers.
#include <rewardc/sid.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace rewardc {

namespace {

struct Motion {
  std::int32_t lateral;
  std::int32_t forward;
};

// Per action, in the spec's order. A jump is one step diagonally, then one forward.
constexpr std::array<Motion, 6> motions = {Motion{0, 0}, Motion{0, 1},  Motion{-1, 0},
                                           Motion{1, 0}, Motion{-1, 2}, Motion{1, 2}};

void require(bool ok, const std::string& what) {
  if (!ok) {
    throw std::invalid_argument("SID: " + what);
  }
}

}  // namespace

SidWorld::SidWorld(SidConfig config) : config_(config) {
  require(config.lanes >= 1, "lanes must be at least 1");
  require(config.world_width >= config.lanes + 2,
          "world_width must leave a sidewalk column on each side of the lanes");
  require(config.curve_probability >= 0 && config.curve_probability <= 1,
          "curve_probability must be in [0, 1]");
  require(config.obstacle_density >= 0 && config.obstacle_density <= 1,
          "obstacle_density must be in [0, 1]");
  require(config.large_fraction >= 0 && config.large_fraction <= 1,
          "large_fraction must be in [0, 1]");
  // Lights at least light_range + 1 rows apart: at most one is ever in view.
  require(config.light_gap_min >= light_range + 1 && config.light_gap_max >= config.light_gap_min,
          "light gaps must satisfy 4 <= light_gap_min <= light_gap_max");
  require(config.green_steps >= 1 && config.yellow_steps >= 1 && config.red_steps >= 1,
          "each light phase must last at least one step");
  require(config.step_cap >= 1, "step_cap must be at least 1");
  require(config.rules == SidRules::literal || config.rules == SidRules::passing,
          "rules must be literal or passing");

  for (const char* sensor : {"road", "obst"}) {
    for (std::int32_t c = -1; c <= 1; ++c) {
      for (std::int32_t r = 0; r < rows; ++r) {
        std::string name =
            std::string(sensor) + "[" + std::to_string(c) + "][" + std::to_string(r) + "]";
        layout_.push_back(sensor[0] == 'r' ? bool_slot(std::move(name))
                                           : enum_slot(std::move(name), 3));
      }
    }
  }
  layout_.push_back(enum_slot("light", 4));
  layout_.push_back(range_slot("light_dist", 0, light_range));
  observation_.assign(layout_.size(), 0);
  obstacles_.assign(static_cast<std::size_t>(rows * config.world_width), 0);
}

bool SidWorld::is_road(std::int32_t row, std::int32_t column) const {
  const std::int32_t left = road_left_[static_cast<std::size_t>(row)];
  return column >= left && column < left + config_.lanes;
}

SidObstacle SidWorld::obstacle(std::int32_t row, std::int32_t column) const {
  if (column < 0 || column >= config_.world_width) {
    return SidObstacle::none;
  }
  return static_cast<SidObstacle>(
      obstacles_[static_cast<std::size_t>(row * config_.world_width + column)]);
}

SidLight SidWorld::light_color() const {
  if (!config_.lights) {
    return SidLight::none;
  }
  const std::int32_t period = config_.green_steps + config_.yellow_steps + config_.red_steps;
  const std::int32_t phase = (steps_ + light_offset_) % period;
  if (phase < config_.green_steps) {
    return SidLight::green;
  }
  return phase < config_.green_steps + config_.yellow_steps ? SidLight::yellow : SidLight::red;
}

double SidWorld::reward_of(std::span<const std::int32_t> observation, int action, SidRules rules) {
  // The spec's three lets, term by term and in its order, so the sum is the same double.
  constexpr std::size_t own_road = 1 * rows + 0;  // road[0][0]
  constexpr std::size_t own_obst = 9 + own_road;  // obst[0][0]
  // Passing: only a step that advanced the car pays for the road and for a light.
  const bool advanced = action == static_cast<int>(SidAction::forward) ||
                        action == static_cast<int>(SidAction::jump_left) ||
                        action == static_cast<int>(SidAction::jump_right);
  const bool counts = rules == SidRules::literal || advanced;
  const double on_road = observation[own_road] != 0 && counts ? c_road : 0;
  const auto obst = static_cast<SidObstacle>(observation[own_obst]);
  const double obstacle = obst == SidObstacle::large   ? -c_obst
                          : obst == SidObstacle::small ? -c_obst / 2
                                                       : 0;
  const auto light = static_cast<SidLight>(observation[18]);
  double street_light = 0;
  if (observation[19] == 0 && counts) {
    street_light = light == SidLight::green    ? c_light
                   : light == SidLight::yellow ? c_light / 2
                   : light == SidLight::red    ? -c_light
                                               : 0;
  }
  return on_road + obstacle + street_light;
}

std::int32_t SidWorld::drift(std::int32_t left) {
  const bool curve = rng_.uniform() < config_.curve_probability;
  if (!curve) {
    return left;
  }
  const std::int32_t shifted = left + (rng_.below(2) == 0 ? -1 : 1);
  // The road keeps a sidewalk column on each side: a shift past that is dropped.
  return shifted >= 1 && shifted <= config_.world_width - 1 - config_.lanes ? shifted : left;
}

void SidWorld::spawn_obstacles(std::int32_t row) {
  auto* cells = &obstacles_[static_cast<std::size_t>(row * config_.world_width)];
  std::fill(cells, cells + config_.world_width, 0);
  if (!config_.obstacles) {
    return;
  }
  const std::int32_t left = road_left_[static_cast<std::size_t>(row)];
  for (std::int32_t column = left; column < left + config_.lanes; ++column) {
    if (rng_.uniform() < config_.obstacle_density) {
      cells[column] = static_cast<std::int32_t>(
          rng_.uniform() < config_.large_fraction ? SidObstacle::large : SidObstacle::small);
    }
  }
}

void SidWorld::new_light() {
  const auto gaps = static_cast<std::uint64_t>(config_.light_gap_max - config_.light_gap_min + 1);
  light_distance_ += config_.light_gap_min + static_cast<std::int32_t>(rng_.below(gaps));
  const auto period =
      static_cast<std::uint64_t>(config_.green_steps + config_.yellow_steps + config_.red_steps);
  light_offset_ = static_cast<std::int32_t>(rng_.below(period));
}

void SidWorld::observe() {
  std::size_t slot = 0;
  for (std::int32_t c = -1; c <= 1; ++c) {
    const std::int32_t column = car_ + c;
    const bool in_world = column >= 0 && column < config_.world_width;
    for (std::int32_t r = 0; r < rows; ++r) {
      observation_[slot] = in_world && is_road(r, column) ? 1 : 0;
      observation_[slot + 9] = static_cast<std::int32_t>(obstacle(r, column));
      ++slot;
    }
  }
  const bool light_in_view = config_.lights && light_distance_ <= light_range;
  observation_[18] = static_cast<std::int32_t>(light_in_view ? light_color() : SidLight::none);
  observation_[19] = light_in_view ? light_distance_ : light_range;
}

std::span<const std::int32_t> SidWorld::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  steps_ = 0;
  const auto positions = static_cast<std::uint64_t>(config_.world_width - config_.lanes - 1);
  road_left_[0] = 1 + static_cast<std::int32_t>(rng_.below(positions));
  for (std::size_t r = 1; r < rows; ++r) {
    road_left_[r] = drift(road_left_[r - 1]);
  }
  car_ = road_left_[0] +
         static_cast<std::int32_t>(rng_.below(static_cast<std::uint64_t>(config_.lanes)));
  light_distance_ = 0;
  light_offset_ = 0;
  if (config_.lights) {
    new_light();
  }
  for (std::int32_t r = 0; r < rows; ++r) {
    spawn_obstacles(r);
  }
  // The episode starts clear of obstacles under the car.
  obstacles_[static_cast<std::size_t>(car_)] = 0;
  observe();
  started_ = true;
  over_ = false;
  return observation_;
}

StepResult SidWorld::step(int action) {
  check_step("SID", started_, over_, action, action_count());
  const Motion motion = motions[static_cast<std::size_t>(action)];
  // Moves off the world's edge are clamped; the car may drive onto the sidewalk.
  car_ = std::clamp(car_ + motion.lateral, 0, config_.world_width - 1);

  // The road is fixed in the world: it scrolls toward the car by the rows the car advanced,
  // new rows appearing at the far end. Passing rules: a light's row is a stop line that a
  // jump cannot carry the car over; a jump from the row before it ends in it.
  std::int32_t advanced = motion.forward;
  if (config_.rules == SidRules::passing && config_.lights && light_distance_ > 0 &&
      advanced > light_distance_) {
    advanced = light_distance_;
  }
  static_assert(rows > 2, "a jump advances two rows: row 0 always comes from a sensed row");
  for (std::size_t r = 0; r < rows; ++r) {
    const std::size_t from = r + static_cast<std::size_t>(advanced);
    road_left_[r] = from < rows ? road_left_[from] : drift(road_left_[r - 1]);
  }

  if (config_.lights) {
    light_distance_ -= advanced;
    // A jump may pass a light's row without stopping on it.
    if (light_distance_ < 0) {
      new_light();
    }
  }

  // Obstacles scroll with the road, and move toward the car on their own when they move.
  const std::int32_t shift = advanced + (config_.moving_obstacles ? 1 : 0);
  const auto width = static_cast<std::size_t>(config_.world_width);
  for (std::int32_t r = 0; r < rows; ++r) {
    const std::int32_t from = r + shift;
    if (from < rows) {
      std::copy_n(&obstacles_[static_cast<std::size_t>(from) * width], width,
                  &obstacles_[static_cast<std::size_t>(r) * width]);
    } else {
      spawn_obstacles(r);
    }
  }

  ++steps_;
  observe();
  StepResult result;
  result.observation = observation_;
  result.reward = reward_of(observation_, action, config_.rules);
  result.truncated = steps_ >= config_.step_cap;
  over_ = result.truncated;
  return result;
}

void SidWorld::place_obstacle(std::int32_t row, std::int32_t column, SidObstacle kind) {
  if (row < 0 || row >= rows || column < 0 || column >= config_.world_width) {
    return;
  }
  obstacles_[static_cast<std::size_t>(row * config_.world_width + column)] =
      static_cast<std::int32_t>(kind);
  observe();
}

std::string SidWorld::render() const {
  if (!started_) {
    return "sid: no episode yet (call reset)\n";
  }
  // The three rows the car senses, the farthest on top: '.' road, '#' off the road, 'o' a
  // small obstacle, 'O' a large one, '^' the car in its row (row 0, at the bottom).
  std::string text;
  for (std::int32_t row = rows - 1; row >= 0; --row) {
    for (std::int32_t column = 0; column < config_.world_width; ++column) {
      char c = is_road(row, column) ? '.' : '#';
      switch (obstacle(row, column)) {
        case SidObstacle::small:
          c = 'o';
          break;
        case SidObstacle::large:
          c = 'O';
          break;
        case SidObstacle::none:
          break;
      }
      if (row == 0 && column == car_) {
        c = '^';
      }
      text += c;
    }
    text += '\n';
  }
  static constexpr std::array<std::string_view, 4> colors = {"none", "green", "yellow", "red"};
  text += "step " + std::to_string(steps_);
  if (config_.lights) {
    text += ", light " + std::string(colors[static_cast<std::size_t>(light_color())]) + " " +
            std::to_string(light_distance_) + " rows ahead";
  }
  text += over_ ? ", episode over\n" : "\n";
  return text;
}

}  // namespace rewardc
