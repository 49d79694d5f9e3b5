// The fruit world's rules; docs/environments.md states them for readers.
#include <rewardc/fruit.hpp>

#include <stdexcept>
#include <string>
#include <utility>

namespace rewardc {

FruitWorld::FruitWorld(FruitConfig config) : config_(config) {
  if (config.fruits_present < 1 || config.fruits_present > fruit_count) {
    throw std::invalid_argument("fruit world: fruits_present must be in 1 .. 10, got " +
                                std::to_string(config.fruits_present));
  }
  if (config.step_cap < 1) {
    throw std::invalid_argument("fruit world: step_cap must be at least 1, got " +
                                std::to_string(config.step_cap));
  }
  layout_.push_back(range_slot("x", 0, size - 1));
  layout_.push_back(range_slot("y", 0, size - 1));
  for (std::int32_t i = 0; i < fruit_count; ++i) {
    layout_.push_back(bool_slot(element_name("present", i)));
  }
  for (std::int32_t i = 0; i < fruit_count; ++i) {
    layout_.push_back(
        bool_slot(element_name(config.sensors == FruitSensors::visited ? "visited" : "eaten", i)));
  }
  observation_.assign(layout_.size(), 0);
  fruit_at_.fill(-1);
  for (std::int32_t i = 0; i < fruit_count; ++i) {
    const Cell cell = fruit_cells[static_cast<std::size_t>(i)];
    fruit_at_[static_cast<std::size_t>(cell.y * size + cell.x)] = i;
  }
  for (std::int32_t y = 0; y < size; ++y) {
    for (std::int32_t x = 0; x < size; ++x) {
      if (fruit_at_[static_cast<std::size_t>(y * size + x)] < 0) {
        free_cells_.push_back({x, y});
      }
    }
  }
}

std::span<const std::int32_t> FruitWorld::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  observation_.assign(observation_.size(), 0);
  // Partial Fisher-Yates over the fruit indices: the first `fruits_present` are placed.
  std::array<std::int32_t, fruit_count> order{};
  for (std::int32_t i = 0; i < fruit_count; ++i) {
    order[static_cast<std::size_t>(i)] = i;
  }
  for (std::int32_t i = 0; i < config_.fruits_present; ++i) {
    const auto j =
        static_cast<std::size_t>(i) +
        static_cast<std::size_t>(rng_.below(static_cast<std::uint64_t>(fruit_count - i)));
    std::swap(order[static_cast<std::size_t>(i)], order[j]);
    observation_[2 + static_cast<std::size_t>(order[static_cast<std::size_t>(i)])] = 1;
  }
  return begin(free_cells_[static_cast<std::size_t>(rng_.below(free_cells_.size()))]);
}

std::span<const std::int32_t> FruitWorld::reset(Cell start, std::span<const std::int32_t> fruits) {
  if (start.x < 0 || start.x >= size || start.y < 0 || start.y >= size) {
    throw std::invalid_argument("fruit world: start (" + std::to_string(start.x) + ", " +
                                std::to_string(start.y) + ") is off the 10 x 10 grid");
  }
  if (static_cast<std::int32_t>(fruits.size()) != config_.fruits_present) {
    throw std::invalid_argument(
        "fruit world: a layout places fruits_present = " + std::to_string(config_.fruits_present) +
        " fruits, got " + std::to_string(fruits.size()));
  }
  observation_.assign(observation_.size(), 0);
  for (std::int32_t fruit : fruits) {
    if (fruit < 0 || fruit >= fruit_count || observation_[2 + static_cast<std::size_t>(fruit)]) {
      throw std::invalid_argument("fruit world: fruit " + std::to_string(fruit) +
                                  " is not in 0 .. 9 or is placed twice");
    }
    observation_[2 + static_cast<std::size_t>(fruit)] = 1;
  }
  return begin(start);
}

// The episode's start once its fruits are in the observation: nothing eaten or visited yet,
// whatever the start cell holds.
std::span<const std::int32_t> FruitWorld::begin(Cell start) {
  eaten_.fill(false);
  visited_.fill(false);
  position_ = start;
  observation_[0] = position_.x;
  observation_[1] = position_.y;
  eaten_count_ = 0;
  steps_ = 0;
  started_ = true;
  over_ = false;
  return observation_;
}

StepResult FruitWorld::step(int action) {
  check_step("fruit world", started_, over_, action, action_count());
  position_ = grid_move(position_, action, size);
  observation_[0] = position_.x;
  observation_[1] = position_.y;
  ++steps_;
  StepResult result;
  const std::int32_t fruit = fruit_at_[static_cast<std::size_t>(position_.y * size + position_.x)];
  if (fruit >= 0) {
    const auto f = static_cast<std::size_t>(fruit);
    visited_[f] = true;
    // A fruit is on the board while it is present and not yet eaten; it pays once.
    if (observation_[2 + f] != 0 && !eaten_[f]) {
      eaten_[f] = true;
      ++eaten_count_;
      result.reward = 1;
    }
    observation_[2 + fruit_count + f] =
        config_.sensors == FruitSensors::visited ? visited_[f] : eaten_[f];
  }
  result.terminated = eaten_count_ == config_.fruits_present;
  result.truncated = !result.terminated && steps_ >= config_.step_cap;
  over_ = result.terminated || result.truncated;
  result.observation = observation_;
  return result;
}

std::string FruitWorld::render() const {
  if (!started_) {
    return "fruit world: no episode yet (call reset)\n";
  }
  // @ the agent, F a fruit not yet eaten.
  std::string text;
  for (std::int32_t y = size - 1; y >= 0; --y) {
    for (std::int32_t x = 0; x < size; ++x) {
      const std::int32_t fruit = fruit_at_[static_cast<std::size_t>(y * size + x)];
      char c = '.';
      if (position_ == Cell{x, y}) {
        c = '@';
      } else if (fruit >= 0 && present(fruit) && !eaten(fruit)) {
        c = 'F';
      }
      text += c;
    }
    text += '\n';
  }
  text += "step " + std::to_string(steps_) + ", eaten " + std::to_string(eaten_count_) + "/" +
          std::to_string(config_.fruits_present) + (over_ ? ", episode over" : "") + "\n";
  return text;
}

}  // namespace rewardc
