// Fruit collection "mini" (van Seijen et al. 2017, Hybrid Reward Architecture) as
// examples/fruit.rwd describes it: eat the fruits of a 10 x 10 grid. Rules: docs/environments.md.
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

// The sensors after present[0 .. 9]: eaten[i] (the spec's, examples/fruit.rwd), or
// visited[i], latched when the agent first stands on fruit i's cell whether or not the fruit
// is there. present[i] && visited[i] is eaten[i]; the visited variant is the one whose
// dynamics do not depend on present, so that a module may relabel present[i] (HRA's "learn
// as if the fruit were there"; AgentConfig::relabel).
enum class FruitSensors : std::uint8_t { eaten, visited };

struct FruitConfig {
  std::int32_t fruits_present = 5;  // how many of the 10 cells hold a fruit in an episode
  std::int32_t step_cap = 300;      // the episode is truncated after this many steps
  FruitSensors sensors = FruitSensors::eaten;
};

class FruitWorld {
 public:
  static constexpr std::int32_t size = 10;
  static constexpr std::int32_t fruit_count = 10;
  // Fruit i's cell, as in the HRA paper's public environment; slot `present[i]` and
  // `eaten[i]` (or `visited[i]`) refer to this cell.
  static constexpr std::array<Cell, fruit_count> fruit_cells = {
      Cell{0, 0}, Cell{0, 9}, Cell{1, 2}, Cell{3, 6}, Cell{4, 4},
      Cell{5, 7}, Cell{6, 2}, Cell{7, 7}, Cell{8, 8}, Cell{9, 0}};

  // Throws std::invalid_argument for a configuration that cannot be laid out.
  explicit FruitWorld(FruitConfig config = {});

  std::span<const std::int32_t> reset(std::uint64_t seed);
  // An episode on a given layout (an evaluation set shared by every agent, or another
  // environment's draws): the agent on `start`, fruits `fruits` (indices into fruit_cells,
  // exactly fruits_present of them, distinct) placed. The start may be a fruit cell, as Hybrid
  // Reward Architecture's generator allows: a fruit there is not eaten by the reset, only on a
  // step that ends on its cell (a move back, or a move into the border). Throws
  // std::invalid_argument for a start off the grid or a wrong fruit list.
  std::span<const std::int32_t> reset(Cell start, std::span<const std::int32_t> fruits);
  StepResult step(int action);

  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return static_cast<int>(grid_action_names.size()); }
  std::span<const std::string_view> action_names() const { return grid_action_names; }

  // A text view of the world now (before the first reset too), north up, and a line of
  // status: for render() in Python's "ansi" mode and for debugging. Not a stable format.
  std::string render() const;

  const FruitConfig& config() const { return config_; }
  Cell position() const { return position_; }
  // Fruit i was placed this episode (stays true after it is eaten).
  bool present(std::int32_t fruit) const { return observation_[2 + fruit] != 0; }
  // In either variant; the eaten variant's observation shows it, the visited one's does not.
  bool eaten(std::int32_t fruit) const { return eaten_[static_cast<std::size_t>(fruit)]; }
  // The agent has stood on fruit i's cell this episode, fruit or none (either variant).
  bool visited(std::int32_t fruit) const { return visited_[static_cast<std::size_t>(fruit)]; }
  std::int32_t eaten_count() const { return eaten_count_; }
  std::int32_t steps() const { return steps_; }
  bool episode_over() const { return over_; }

 private:
  FruitConfig config_;
  ObservationLayout layout_;
  Rng rng_;
  std::vector<std::int32_t> observation_;  // x, y, present[0 .. 9], eaten or visited[0 .. 9]
  std::vector<Cell> free_cells_;           // the 90 cells that can never hold a fruit
  std::array<std::int32_t, size * size> fruit_at_{};  // per cell (y * 10 + x): fruit or -1
  std::array<bool, fruit_count> eaten_{};
  std::array<bool, fruit_count> visited_{};
  Cell position_;
  std::int32_t eaten_count_ = 0;
  std::int32_t steps_ = 0;
  bool started_ = false;
  bool over_ = false;

  std::span<const std::int32_t> begin(Cell start);
};

static_assert(Environment<FruitWorld>);

}  // namespace rewardc
