// The grid world's rules; docs/environments.md states them for readers.
#include <rewardc/gridworld.hpp>

#include <stdexcept>
#include <string>
#include <utility>

namespace rewardc {

GridWorld::GridWorld(GridWorldConfig config) : config_(config) {
  if (config.size < 1 || config.size > 46340) {  // 46340^2 still fits in 32 bits
    throw std::invalid_argument("grid world: size must be in 1 .. 46340, got " +
                                std::to_string(config.size));
  }
  const std::int32_t cells = config.size * config.size;
  if (config.goals < 1 || config.goals > cells - 1) {
    throw std::invalid_argument("grid world: goals must be in 1 .. " + std::to_string(cells - 1) +
                                " for size " + std::to_string(config.size) + ", got " +
                                std::to_string(config.goals));
  }
  if (config.step_cap < 1) {
    throw std::invalid_argument("grid world: step_cap must be at least 1, got " +
                                std::to_string(config.step_cap));
  }
  layout_.push_back(range_slot("x", 0, config.size - 1));
  layout_.push_back(range_slot("y", 0, config.size - 1));
  for (std::int32_t i = 0; i < config.goals; ++i) {
    layout_.push_back(bool_slot(element_name("visited", i)));
  }
  observation_.assign(layout_.size(), 0);
  goals_.resize(static_cast<std::size_t>(config.goals));
  goal_at_.assign(static_cast<std::size_t>(cells), -1);
  shuffle_.resize(static_cast<std::size_t>(cells));
}

std::span<const std::int32_t> GridWorld::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  const std::int32_t size = config_.size;
  for (const Cell& goal : goals_) {
    goal_at_[static_cast<std::size_t>(goal.y * size + goal.x)] = -1;
  }
  // Partial Fisher-Yates: entries 0 .. N-1 become the goals, entry N the start, so the start
  // is uniform over the cells that hold no goal.
  for (std::size_t i = 0; i < shuffle_.size(); ++i) {
    shuffle_[i] = static_cast<std::int32_t>(i);
  }
  const auto cells = static_cast<std::uint64_t>(shuffle_.size());
  for (std::int32_t i = 0; i <= config_.goals; ++i) {
    const auto j = static_cast<std::size_t>(i) +
                   static_cast<std::size_t>(rng_.below(cells - static_cast<std::uint64_t>(i)));
    std::swap(shuffle_[static_cast<std::size_t>(i)], shuffle_[j]);
  }
  for (std::int32_t i = 0; i < config_.goals; ++i) {
    const std::int32_t cell = shuffle_[static_cast<std::size_t>(i)];
    goals_[static_cast<std::size_t>(i)] = {cell % size, cell / size};
    goal_at_[static_cast<std::size_t>(cell)] = i;
  }
  const std::int32_t start = shuffle_[static_cast<std::size_t>(config_.goals)];
  position_ = {start % size, start / size};
  observation_.assign(observation_.size(), 0);
  observation_[0] = position_.x;
  observation_[1] = position_.y;
  visited_count_ = 0;
  steps_ = 0;
  started_ = true;
  over_ = false;
  return observation_;
}

StepResult GridWorld::step(int action) {
  check_step("grid world", started_, over_, action, action_count());
  position_ = grid_move(position_, action, config_.size);
  observation_[0] = position_.x;
  observation_[1] = position_.y;
  ++steps_;
  StepResult result;
  const std::int32_t goal =
      goal_at_[static_cast<std::size_t>(position_.y * config_.size + position_.x)];
  // Achievement semantics: a goal pays 1/N the first time it is reached, never again.
  if (goal >= 0 && observation_[2 + static_cast<std::size_t>(goal)] == 0) {
    observation_[2 + static_cast<std::size_t>(goal)] = 1;
    ++visited_count_;
    result.reward = 1.0 / static_cast<double>(config_.goals);
  }
  result.terminated = visited_count_ == config_.goals;
  result.truncated = !result.terminated && steps_ >= config_.step_cap;
  over_ = result.terminated || result.truncated;
  result.observation = observation_;
  return result;
}

std::string GridWorld::render() const {
  if (!started_) {
    return "grid world: no episode yet (call reset)\n";
  }
  // @ the agent, G a goal not yet visited, g a visited one.
  const std::int32_t size = config_.size;
  std::string text;
  for (std::int32_t y = size - 1; y >= 0; --y) {
    for (std::int32_t x = 0; x < size; ++x) {
      const std::int32_t goal = goal_at_[static_cast<std::size_t>(y * size + x)];
      char c = '.';
      if (position_ == Cell{x, y}) {
        c = '@';
      } else if (goal >= 0) {
        c = visited(goal) ? 'g' : 'G';
      }
      text += c;
    }
    text += '\n';
  }
  text += "step " + std::to_string(steps_) + ", visited " + std::to_string(visited_count_) + "/" +
          std::to_string(config_.goals) + (over_ ? ", episode over" : "") + "\n";
  return text;
}

}  // namespace rewardc
