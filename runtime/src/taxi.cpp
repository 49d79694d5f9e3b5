// The taxi's rules; docs/environments.md states them for readers.
#include <rewardc/taxi.hpp>

#include <stdexcept>
#include <string>

namespace rewardc {

namespace {

// The map, north up (y grows with `north`), as Dietterich draws it:
//   +---------+
//   |R: | : :G|   y = 4
//   | : | : : |   y = 3
//   | : : : : |   y = 2
//   | | : | : |   y = 1
//   |Y| : |B: |   y = 0
//   +---------+
// A wall east of cell (x, y): between x and x + 1 in row y.
bool wall_east_of(std::int32_t x, std::int32_t y) {
  return (x == 1 && y >= 3) || (x == 0 && y <= 1) || (x == 2 && y <= 1);
}

std::int32_t stand_at(Cell c) {
  for (std::int32_t s = 0; s < static_cast<std::int32_t>(taxi_stands.size()); ++s) {
    if (taxi_stands[static_cast<std::size_t>(s)] == c) {
      return s;
    }
  }
  return -1;
}

}  // namespace

bool TaxiWorld::blocked(Cell from, int action) {
  switch (static_cast<TaxiAction>(action)) {
    case TaxiAction::north:
      return from.y + 1 >= taxi_size;
    case TaxiAction::south:
      return from.y == 0;
    case TaxiAction::east:
      return from.x + 1 >= taxi_size || wall_east_of(from.x, from.y);
    case TaxiAction::west:
      return from.x == 0 || wall_east_of(from.x - 1, from.y);
    case TaxiAction::pickup:
    case TaxiAction::dropoff:
      break;
  }
  return true;
}

TaxiWorld::TaxiWorld(TaxiConfig config) : config_(config) {
  if (config.step_cap < 1) {
    throw std::invalid_argument("taxi: step_cap must be at least 1, got " +
                                std::to_string(config.step_cap));
  }
  layout_.push_back(range_slot("taxi_x", 0, taxi_size - 1));
  layout_.push_back(range_slot("taxi_y", 0, taxi_size - 1));
  layout_.push_back(enum_slot("pass", 5));
  layout_.push_back(enum_slot("dest", 4));
  layout_.push_back(bool_slot("illegal"));
  observation_.assign(layout_.size(), 0);
}

std::span<const std::int32_t> TaxiWorld::reset(std::uint64_t seed) {
  rng_ = Rng(seed);
  // The taxi anywhere, the passenger at a stand, the destination another stand.
  const auto cell = static_cast<std::int32_t>(rng_.below(taxi_size * taxi_size));
  const auto pass = static_cast<std::int32_t>(rng_.below(4));
  auto dest = static_cast<std::int32_t>(rng_.below(3));
  dest += dest >= pass ? 1 : 0;
  observation_ = {cell % taxi_size, cell / taxi_size, pass, dest, 0};
  steps_ = 0;
  started_ = true;
  over_ = false;
  return observation_;
}

StepResult TaxiWorld::step(int action) {
  check_step("taxi", started_, over_, action, action_count());
  const Cell at = position();
  std::int32_t& pass = observation_[2];
  const std::int32_t dest = observation_[3];
  bool illegal = false;
  bool delivered = false;
  switch (static_cast<TaxiAction>(action)) {
    case TaxiAction::pickup:
      // Legal only with the passenger waiting at the taxi's stand.
      if (pass != taxi_in_taxi && stand_at(at) == pass) {
        pass = taxi_in_taxi;
      } else {
        illegal = true;
      }
      break;
    case TaxiAction::dropoff: {
      // Legal only with the passenger aboard at a stand, which is then where they are; at
      // their destination that ends the episode.
      const std::int32_t stand = stand_at(at);
      if (pass == taxi_in_taxi && stand >= 0) {
        pass = stand;
        delivered = stand == dest;
      } else {
        illegal = true;
      }
      break;
    }
    default:
      if (!blocked(at, action)) {
        const Cell to = grid_move(at,
                                  action == 0   ? static_cast<int>(GridAction::up)
                                  : action == 1 ? static_cast<int>(GridAction::down)
                                  : action == 2 ? static_cast<int>(GridAction::right)
                                                : static_cast<int>(GridAction::left),
                                  taxi_size);
        observation_[0] = to.x;
        observation_[1] = to.y;
      }
      break;
  }
  observation_[4] = illegal ? 1 : 0;
  ++steps_;
  // The spec's reward: -1 a step, the delivery's pay, the illegal action's cost.
  const double reward = -config_.step_cost + (delivered ? config_.delivered : 0.0) -
                        (illegal ? config_.illegal : 0.0);
  const bool terminated = delivered;
  const bool truncated = !terminated && steps_ >= config_.step_cap;
  over_ = terminated || truncated;
  return {observation_, reward, terminated, truncated};
}

std::string TaxiWorld::render() const {
  if (!started_) {
    return "taxi: no episode yet (call reset)\n";
  }
  // Dietterich's map (above), the taxi '@' over whatever its cell shows.
  static constexpr std::array<char, 4> stand_letters = {'R', 'G', 'Y', 'B'};
  std::string text = "+---------+\n";
  for (std::int32_t y = taxi_size - 1; y >= 0; --y) {
    text += '|';
    for (std::int32_t x = 0; x < taxi_size; ++x) {
      const std::int32_t stand = stand_at({x, y});
      char c = stand >= 0 ? stand_letters[static_cast<std::size_t>(stand)] : ' ';
      if (position() == Cell{x, y}) {
        c = '@';
      }
      text += c;
      if (x + 1 < taxi_size) {
        text += wall_east_of(x, y) ? '|' : ':';
      }
    }
    text += "|\n";
  }
  text += "+---------+\n";
  const std::int32_t pass = observation_[2];
  text += "step " + std::to_string(steps_) + ", passenger " +
          (pass == taxi_in_taxi
               ? std::string("in the taxi")
               : "at " + std::string(1, stand_letters[static_cast<std::size_t>(pass)])) +
          ", destination " + stand_letters[static_cast<std::size_t>(observation_[3])] +
          (observation_[4] != 0 ? ", last action illegal" : "") + (over_ ? ", episode over" : "") +
          "\n";
  return text;
}

}  // namespace rewardc
