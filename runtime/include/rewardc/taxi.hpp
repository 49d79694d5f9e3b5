// Dietterich's taxi (2000) as examples/taxi.rwd describes it: a 5 x 5 grid with walls and four
// stands, a passenger to pick up at one and drop off at another. Rules: docs/environments.md.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <rewardc/environment.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/rng.hpp>

namespace rewardc {

// The actions in the spec's order.
enum class TaxiAction : int { north = 0, south = 1, east = 2, west = 3, pickup = 4, dropoff = 5 };

inline constexpr std::array<std::string_view, 6> taxi_action_names = {"north", "south",  "east",
                                                                      "west",  "pickup", "dropoff"};

// The stands R, G, Y, B (the members of the spec's enumerations, in order); `pass` has a fifth
// member, in_taxi.
inline constexpr std::int32_t taxi_size = 5;
inline constexpr std::int32_t taxi_in_taxi = 4;
inline constexpr std::array<Cell, 4> taxi_stands = {Cell{0, 4}, Cell{4, 4}, Cell{0, 0}, Cell{3, 0}};

// The spec's constants: what a delivery pays and what an illegal pickup or dropoff costs, on
// top of the step's -1.
struct TaxiConfig {
  double delivered = 20;
  double illegal = 10;
  double step_cost = 1;
  std::int32_t step_cap = 200;  // the episode is truncated after this many steps
};

class TaxiWorld {
 public:
  // Throws std::invalid_argument for a step cap below 1.
  explicit TaxiWorld(TaxiConfig config = {});

  std::span<const std::int32_t> reset(std::uint64_t seed);
  StepResult step(int action);

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return static_cast<int>(taxi_action_names.size()); }
  std::span<const std::string_view> action_names() const { return taxi_action_names; }

  // A text view of the world now (before the first reset too), north up, and a line of
  // status: for render() in Python's "ansi" mode and for debugging. Not a stable format.
  std::string render() const;

  const TaxiConfig& config() const { return config_; }
  Cell position() const { return {observation_[0], observation_[1]}; }
  std::int32_t steps() const { return steps_; }
  // Whether a move from `from` in direction `action` (north .. west) hits a wall or the border.
  static bool blocked(Cell from, int action);

 private:
  TaxiConfig config_;
  ObservationLayout layout_;
  Rng rng_;
  std::vector<std::int32_t> observation_;  // taxi_x, taxi_y, pass, dest, illegal
  std::int32_t steps_ = 0;
  bool started_ = false;
  bool over_ = false;
};

static_assert(Environment<TaxiWorld>);

}  // namespace rewardc
