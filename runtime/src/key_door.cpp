// The keys-and-doors world's rules; docs/environments.md states them for readers.
#include <rewardc/key_door.hpp>

#include <stdexcept>
#include <string>
#include <utility>

namespace rewardc {

KeyDoorWorld::KeyDoorWorld(KeyDoorConfig config) : config_(std::move(config)) {
  if (config_.size < 1 || config_.size > 46340) {
    throw std::invalid_argument("key_door: size must be in 1 .. 46340, got " +
                                std::to_string(config_.size));
  }
  const std::int64_t cells = std::int64_t{config_.size} * config_.size;
  if (config_.keys < 1 || 2 * std::int64_t{config_.keys} + 1 > cells) {
    throw std::invalid_argument(
        "key_door: keys must be in 1 .. " + std::to_string((cells - 1) / 2) + " for size " +
        std::to_string(config_.size) + ", got " + std::to_string(config_.keys));
  }
  if (config_.step_cap < 1) {
    throw std::invalid_argument("key_door: step_cap must be at least 1, got " +
                                std::to_string(config_.step_cap));
  }
  config_.key_values.resize(static_cast<std::size_t>(config_.keys), 0.0);
  layout_.push_back(range_slot("x", 0, config_.size - 1));
  layout_.push_back(range_slot("y", 0, config_.size - 1));
  for (std::int32_t k = 0; k < config_.keys; ++k) {
    layout_.push_back(bool_slot(element_name("has_key", k)));
  }
  for (std::int32_t k = 0; k < config_.keys; ++k) {
    layout_.push_back(bool_slot(element_name("opened", k)));
  }
  observation_.assign(layout_.size(), 0);
  keys_.resize(static_cast<std::size_t>(config_.keys));
  doors_.resize(static_cast<std::size_t>(config_.keys));
  shuffle_.resize(static_cast<std::size_t>(cells));
}

std::span<const std::int32_t> KeyDoorWorld::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  // Partial Fisher-Yates: entries 0 .. K-1 are the keys, K .. 2K-1 the doors, 2K the start.
  for (std::size_t i = 0; i < shuffle_.size(); ++i) {
    shuffle_[i] = static_cast<std::int32_t>(i);
  }
  const auto cells = static_cast<std::uint64_t>(shuffle_.size());
  const std::int32_t drawn = 2 * config_.keys + 1;
  for (std::int32_t i = 0; i < drawn; ++i) {
    const auto j = static_cast<std::size_t>(i) +
                   static_cast<std::size_t>(rng_.below(cells - static_cast<std::uint64_t>(i)));
    std::swap(shuffle_[static_cast<std::size_t>(i)], shuffle_[j]);
  }
  const std::int32_t size = config_.size;
  auto cell = [&](std::int32_t i) {
    const std::int32_t c = shuffle_[static_cast<std::size_t>(i)];
    return Cell{c % size, c / size};
  };
  for (std::int32_t k = 0; k < config_.keys; ++k) {
    keys_[static_cast<std::size_t>(k)] = cell(k);
    doors_[static_cast<std::size_t>(k)] = cell(config_.keys + k);
  }
  observation_.assign(observation_.size(), 0);
  const Cell start = cell(2 * config_.keys);
  observation_[0] = start.x;
  observation_[1] = start.y;
  opened_count_ = 0;
  steps_ = 0;
  started_ = true;
  over_ = false;
  return observation_;
}

StepResult KeyDoorWorld::step(int action) {
  check_step("key_door", started_, over_, action, action_count());
  double reward = -config_.step_cost;
  const auto keys = static_cast<std::size_t>(config_.keys);
  if (action == key_door_open) {
    // Opens the door the agent stands at, if it holds that door's key.
    for (std::size_t k = 0; k < keys; ++k) {
      if (doors_[k] == position() && observation_[2 + k] != 0 && observation_[2 + keys + k] == 0) {
        observation_[2 + keys + k] = 1;
        ++opened_count_;
      }
    }
    if (opened_count_ == config_.keys) {
      reward += config_.bonus;
    }
  } else {
    const Cell to = grid_move(position(), action, config_.size);
    observation_[0] = to.x;
    observation_[1] = to.y;
    // Standing on a key's cell picks it up, once.
    for (std::size_t k = 0; k < keys; ++k) {
      if (keys_[k] == to && observation_[2 + k] == 0) {
        observation_[2 + k] = 1;
        reward += config_.key_values[k];
      }
    }
  }
  ++steps_;
  const bool terminated = opened_count_ == config_.keys;
  const bool truncated = !terminated && steps_ >= config_.step_cap;
  over_ = terminated || truncated;
  return {observation_, reward, terminated, truncated};
}

std::string KeyDoorWorld::render() const {
  if (!started_) {
    return "key_door: no episode yet (call reset)\n";
  }
  // @ the agent; key k a lowercase letter until it is picked up, door k the uppercase one
  // while it is locked and '/' once open. Past 26 keys the letters repeat.
  const std::int32_t size = config_.size;
  const auto keys = static_cast<std::size_t>(config_.keys);
  std::string grid(static_cast<std::size_t>(size * size), '.');
  auto at = [&](Cell c) -> char& { return grid[static_cast<std::size_t>(c.y * size + c.x)]; };
  std::string held;
  for (std::size_t k = 0; k < keys; ++k) {
    const char letter = static_cast<char>('a' + k % 26);
    if (observation_[2 + k] == 0) {
      at(keys_[k]) = letter;
    } else {
      held += (held.empty() ? "" : " ") + std::string(1, letter);
    }
    at(doors_[k]) = observation_[2 + keys + k] != 0 ? '/' : static_cast<char>('A' + k % 26);
  }
  std::string text;
  for (std::int32_t y = size - 1; y >= 0; --y) {
    for (std::int32_t x = 0; x < size; ++x) {
      text += position() == Cell{x, y} ? '@' : at(Cell{x, y});
    }
    text += '\n';
  }
  text += "step " + std::to_string(steps_) + ", keys held: " + (held.empty() ? "none" : held) +
          ", doors open " + std::to_string(opened_count_) + "/" + std::to_string(config_.keys) +
          (over_ ? ", episode over" : "") + "\n";
  return text;
}

}  // namespace rewardc
