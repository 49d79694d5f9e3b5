// Keys and doors as examples/key_door.rwd describes it: K keys and K locked doors on a
// SIZE x SIZE floor, door k opened (with `open`) only by key k. Rules: docs/environments.md.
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

// The four moves of the grid world, then `open`, in the spec's order.
inline constexpr std::array<std::string_view, 5> key_door_action_names = {"up", "down", "left",
                                                                          "right", "open"};
inline constexpr int key_door_open = 4;

struct KeyDoorConfig {
  std::int32_t size = 8;  // the spec's SIZE
  std::int32_t keys = 3;  // the spec's K; 2K cells hold keys and doors, one more the start
  // The environment's own reward: key k's value when it is picked up (one per key, else 0),
  // the bonus when the last door opens, and a cost on every step.
  std::vector<double> key_values = {0.5, 0.25, 0.25};
  double bonus = 5;
  double step_cost = 0.01;
  std::int32_t step_cap = 1000;  // the episode is truncated after this many steps
};

class KeyDoorWorld {
 public:
  // Throws std::invalid_argument for a configuration that cannot be laid out.
  explicit KeyDoorWorld(KeyDoorConfig config = {});

  std::span<const std::int32_t> reset(std::uint64_t seed);
  StepResult step(int action);

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return static_cast<int>(key_door_action_names.size()); }
  std::span<const std::string_view> action_names() const { return key_door_action_names; }

  // A text view of the world now (before the first reset too), north up, and a line of
  // status: for render() in Python's "ansi" mode and for debugging. Not a stable format.
  std::string render() const;

  const KeyDoorConfig& config() const { return config_; }
  // This episode's cells: key k and door k.
  std::span<const Cell> key_cells() const { return keys_; }
  std::span<const Cell> door_cells() const { return doors_; }
  Cell position() const { return {observation_[0], observation_[1]}; }
  std::int32_t steps() const { return steps_; }

 private:
  KeyDoorConfig config_;
  ObservationLayout layout_;
  Rng rng_;
  std::vector<std::int32_t> observation_;  // x, y, has_key[0 .. K-1], opened[0 .. K-1]
  std::vector<Cell> keys_;
  std::vector<Cell> doors_;
  std::vector<std::int32_t> shuffle_;  // scratch for drawing distinct cells
  std::int32_t opened_count_ = 0;
  std::int32_t steps_ = 0;
  bool started_ = false;
  bool over_ = false;
};

static_assert(Environment<KeyDoorWorld>);

}  // namespace rewardc
