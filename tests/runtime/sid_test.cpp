// Simple driving: its layout against examples/sid.rwd, the road, each action's motion,
// obstacles, the light cycle, the switches, and the reward against the spec's evaluator;
// the passing rules (a light paid once, on arrival; the road paid for progress; no jump over
// a light) against examples/sid_passing.rwd.
#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <vector>

#include <rewardc/rng.hpp>
#include <rewardc/sid.hpp>

#include "analyzer/model/evaluator.hpp"
#include "tests/runtime/environment_support.hpp"

using rewardc::Rng;
using rewardc::SidAction;
using rewardc::SidConfig;
using rewardc::SidLight;
using rewardc::SidObstacle;
using rewardc::SidRules;
using rewardc::SidWorld;
using rewardc::testing::load_example;
using rewardc::testing::random_episode;

namespace {

constexpr int stay = static_cast<int>(SidAction::stay);
constexpr int forward = static_cast<int>(SidAction::forward);
constexpr int turn_left = static_cast<int>(SidAction::turn_left);
constexpr int turn_right = static_cast<int>(SidAction::turn_right);
constexpr int jump_left = static_cast<int>(SidAction::jump_left);
constexpr int jump_right = static_cast<int>(SidAction::jump_right);

// Slot of road[c][r] and obst[c][r], as the spec lays them out.
std::size_t road_slot(int c, int r) {
  return static_cast<std::size_t>((c + 1) * 3 + r);
}
std::size_t obst_slot(int c, int r) {
  return 9 + road_slot(c, r);
}
constexpr std::size_t light_slot = 18;
constexpr std::size_t dist_slot = 19;

SidConfig plain_road() {
  SidConfig config;
  config.obstacles = false;
  config.lights = false;
  config.curve_probability = 0;
  config.step_cap = 10000;
  return config;
}

std::array<std::int32_t, 3> road_rows(const SidWorld& env) {
  return {env.road_left(0), env.road_left(1), env.road_left(2)};
}

}  // namespace

TEST_CASE("sid: the layout is the spec's, slot for slot, under either rules") {
  SidConfig passing;
  passing.rules = SidRules::passing;
  rewardc::testing::require_matches_spec(SidWorld(passing),
                                         load_example("examples/sid_passing.rwd"));
  SidWorld env;
  rewardc::testing::require_matches_spec(env, load_example("examples/sid.rwd"));
  CHECK(env.layout()[0].name == "road[-1][0]");
  CHECK(env.layout()[4].name == "road[0][1]");
  CHECK(env.layout()[9].name == "obst[-1][0]");
  // The switches change the dynamics, never the layout.
  SidConfig off;
  off.obstacles = false;
  off.lights = false;
  rewardc::testing::require_matches_spec(SidWorld(off), load_example("examples/sid.rwd"));
}

TEST_CASE("sid: road cells read true, sidewalk and off-world cells false") {
  SidWorld env(plain_road());
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    auto first = env.reset(seed);
    const std::int32_t left = env.road_left(0);
    CHECK(left >= 1);
    CHECK(left <= 7 - 1 - 3);
    // The car starts on the road.
    CHECK(first[road_slot(0, 0)] == 1);
    CHECK(env.car_column() >= left);
    CHECK(env.car_column() < left + 3);
    // Drive to the left edge of the world, then to the right edge, one column at a time.
    for (int a : {turn_left, turn_right}) {
      for (int i = 0; i < 8; ++i) {
        auto result = env.step(a);
        const std::int32_t col = env.car_column();
        for (int c = -1; c <= 1; ++c) {
          const bool road = col + c >= left && col + c < left + 3;
          for (int r = 0; r < 3; ++r) {
            REQUIRE(result.observation[road_slot(c, r)] == (road ? 1 : 0));
          }
        }
        CHECK(result.reward == (col >= left && col < left + 3 ? 1 : 0));
      }
      CHECK(env.car_column() == (a == turn_left ? 0 : 6));
    }
  }
}

TEST_CASE("sid: the road keeps its width and a sidewalk on each side as it curves") {
  SidConfig config = plain_road();
  config.curve_probability = 0.5;
  SidWorld env(config);
  env.reset(3);
  int shifts = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto before = road_rows(env);
    env.step(forward);
    const auto after = road_rows(env);
    for (int r = 0; r < 3; ++r) {
      REQUIRE(after[static_cast<std::size_t>(r)] >= 1);
      REQUIRE(after[static_cast<std::size_t>(r)] <= 3);
      REQUIRE_FALSE(env.is_road(r, 0));
      REQUIRE_FALSE(env.is_road(r, 6));
    }
    // Consecutive rows differ by at most one column.
    REQUIRE(std::abs(after[1] - after[0]) <= 1);
    REQUIRE(std::abs(after[2] - after[1]) <= 1);
    // The road scrolls: what was row 1 is now row 0.
    REQUIRE(after[0] == before[1]);
    REQUIRE(after[1] == before[2]);
    shifts += after[2] != after[1];
  }
  CHECK(shifts > 300);
}

TEST_CASE("sid: each action's motion") {
  SidConfig config = plain_road();
  config.curve_probability = 0.5;  // rows differ, so scrolling is visible
  config.lights = true;
  SidWorld env(config);
  env.reset(11);
  Rng pick(4);
  for (int i = 0; i < 3000; ++i) {
    const int action = static_cast<int>(pick.below(6));
    const std::int32_t col = env.car_column();
    const auto road = road_rows(env);
    const std::int32_t light = env.light_distance();
    env.step(action);
    const int lateral = action == turn_left || action == jump_left     ? -1
                        : action == turn_right || action == jump_right ? 1
                                                                       : 0;
    const int ahead = action == forward ? 1 : action == jump_left || action == jump_right ? 2 : 0;
    REQUIRE(env.car_column() == std::clamp(col + lateral, 0, 6));
    for (int r = 0; r + ahead < 3; ++r) {
      REQUIRE(env.road_left(r) == road[static_cast<std::size_t>(r + ahead)]);
    }
    if (light - ahead >= 0) {
      REQUIRE(env.light_distance() == light - ahead);
    } else {
      // Passed (or jumped over) the light: the next one is at least 4 rows on.
      REQUIRE(env.light_distance() >= 4);
    }
  }
}

TEST_CASE("sid: moves past the world's edge are clamped, a jump still advances") {
  SidConfig config = plain_road();
  config.lights = true;
  config.light_gap_min = 20;
  config.light_gap_max = 20;
  SidWorld env(config);
  env.reset(1);
  while (env.car_column() > 0) {
    env.step(turn_left);
  }
  const std::int32_t light = env.light_distance();
  env.step(turn_left);
  CHECK(env.car_column() == 0);
  env.step(jump_left);
  CHECK(env.car_column() == 0);
  CHECK(env.light_distance() == light - 2);
  env.step(jump_right);
  CHECK(env.car_column() == 1);
  CHECK(env.light_distance() == light - 4);
}

TEST_CASE("sid: obstacles are sensed where they are and cost 10 (large) or 5 (small)") {
  SidConfig config = plain_road();
  config.obstacles = true;
  config.obstacle_density = 0;  // only the obstacles the test places
  config.moving_obstacles = false;
  SidWorld env(config);
  env.reset(5);
  const std::int32_t col = env.car_column();
  env.place_obstacle(2, col + 1, SidObstacle::large);
  env.place_obstacle(1, col - 1, SidObstacle::small);
  auto observation = env.observation();
  CHECK(observation[obst_slot(1, 2)] == 2);
  CHECK(observation[obst_slot(-1, 1)] == 1);
  int nonzero = 0;
  for (int c = -1; c <= 1; ++c) {
    for (int r = 0; r < 3; ++r) {
      nonzero += observation[obst_slot(c, r)] != 0;
    }
  }
  CHECK(nonzero == 2);
  // Forward: both come one row closer.
  auto result = env.step(forward);
  CHECK(result.observation[obst_slot(1, 1)] == 2);
  CHECK(result.observation[obst_slot(-1, 0)] == 1);
  CHECK(result.reward == 1);
  // Turning right onto the large obstacle's column does not reach it; forward does.
  result = env.step(turn_right);
  CHECK(result.observation[obst_slot(0, 1)] == 2);
  CHECK(result.observation[obst_slot(-1, 0)] == 0);  // the small one is now out of view
  result = env.step(forward);
  CHECK(result.observation[obst_slot(0, 0)] == 2);
  CHECK(result.reward == result.observation[road_slot(0, 0)] - 10);
  // Staying on it costs again: the reward is judged on each state reached.
  result = env.step(stay);
  CHECK(result.observation[obst_slot(0, 0)] == 2);
  CHECK(result.reward == result.observation[road_slot(0, 0)] - 10);
  // A small obstacle two rows ahead, reached by a jump.
  const std::int32_t here = env.car_column();
  env.place_obstacle(2, here - 1, SidObstacle::small);
  result = env.step(jump_left);
  CHECK(env.car_column() == here - 1);
  CHECK(result.observation[obst_slot(0, 0)] == 1);
  CHECK(result.reward == result.observation[road_slot(0, 0)] - 5);
}

TEST_CASE("sid: moving obstacles come toward the car one row per step") {
  SidConfig config = plain_road();
  config.obstacles = true;
  config.obstacle_density = 0;
  config.moving_obstacles = true;
  SidWorld env(config);
  env.reset(8);
  const std::int32_t col = env.car_column();
  env.place_obstacle(2, col, SidObstacle::small);
  auto result = env.step(stay);
  CHECK(result.observation[obst_slot(0, 1)] == 1);
  result = env.step(stay);
  CHECK(result.observation[obst_slot(0, 0)] == 1);
  CHECK(result.reward == 1 - 5);
  result = env.step(stay);
  CHECK(result.observation[obst_slot(0, 0)] == 0);
  CHECK(result.reward == 1);
  // Driving forward closes two rows per step: an obstacle two rows ahead is hit at once.
  env.place_obstacle(2, col, SidObstacle::large);
  result = env.step(forward);
  CHECK(result.observation[obst_slot(0, 0)] == 2);
  CHECK(result.reward == 1 - 10);
}

TEST_CASE("sid: obstacles appear on road cells only, at the configured density") {
  SidConfig config = plain_road();
  config.obstacles = true;
  config.moving_obstacles = false;
  config.obstacle_density = 0.25;
  config.large_fraction = 0.5;
  SidWorld env(config);
  env.reset(21);
  int cells = 0;
  int small = 0;
  int large = 0;
  for (int i = 0; i < 4000; ++i) {
    env.step(forward);
    // Row 2 is new after each forward step.
    for (std::int32_t column = 0; column < 7; ++column) {
      const SidObstacle kind = env.obstacle(2, column);
      if (!env.is_road(2, column)) {
        REQUIRE(kind == SidObstacle::none);
        continue;
      }
      ++cells;
      small += kind == SidObstacle::small;
      large += kind == SidObstacle::large;
    }
  }
  CHECK(cells == 4000 * 3);
  CHECK((small + large) == Approx(0.25 * cells).epsilon(0.05));
  CHECK(small == Approx(large).epsilon(0.1));

  config.obstacle_density = 1;
  config.large_fraction = 1;
  SidWorld full(config);
  full.reset(2);
  full.step(forward);
  for (std::int32_t column = 0; column < 7; ++column) {
    CHECK(full.obstacle(2, column) ==
          (full.is_road(2, column) ? SidObstacle::large : SidObstacle::none));
  }
}

TEST_CASE("sid: an episode starts with no obstacle under the car") {
  SidConfig config;
  config.obstacle_density = 1;
  SidWorld env(config);
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    auto observation = env.reset(seed);
    CHECK(observation[obst_slot(0, 0)] == 0);
    // Density 1 fills every other road cell.
    CHECK((observation[obst_slot(0, 1)] != 0) == env.is_road(1, env.car_column()));
  }
}

TEST_CASE("sid: lights cycle green, yellow, red with the configured lengths") {
  SidConfig config = plain_road();
  config.lights = true;
  config.green_steps = 3;
  config.yellow_steps = 1;
  config.red_steps = 2;
  SidWorld env(config);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    env.reset(seed);
    std::vector<SidLight> colors;
    for (int i = 0; i < 36; ++i) {
      env.step(stay);
      colors.push_back(env.light_color());
    }
    // Period 6, and one period read from a green that follows a red is G G G Y R R.
    for (std::size_t i = 6; i < colors.size(); ++i) {
      REQUIRE(colors[i] == colors[i - 6]);
    }
    std::size_t start = 1;
    while (!(colors[start] == SidLight::green && colors[start - 1] == SidLight::red)) {
      ++start;
    }
    const std::vector<SidLight> period(colors.begin() + static_cast<long>(start),
                                       colors.begin() + static_cast<long>(start) + 6);
    CHECK(period == std::vector<SidLight>{SidLight::green, SidLight::green, SidLight::green,
                                          SidLight::yellow, SidLight::red, SidLight::red});
  }
}

TEST_CASE("sid: a light is seen within 3 rows, and pays at the car's row by its color") {
  SidConfig config = plain_road();
  config.lights = true;
  SidWorld env(config);
  env.reset(30);
  int lights_met = 0;
  int waited = 0;
  std::vector<double> paid_at_light;
  for (int i = 0; i < 600; ++i) {
    const std::int32_t distance = env.light_distance();
    // Approach a light, then wait at distance 1 for green and drive in; stay there a while.
    int action = forward;
    if (distance == 1 && env.light_color() != SidLight::red) {
      action = forward;
    } else if (distance == 1) {
      action = stay;
    } else if (distance == 0 && lights_met % 2 == 0 && waited < 12) {
      action = stay;  // at every other light, stay a while and watch its colors
      ++waited;
    }
    if (distance != 0) {
      waited = 0;
    }
    auto result = env.step(action);
    const auto light = static_cast<SidLight>(result.observation[light_slot]);
    const std::int32_t dist = result.observation[dist_slot];
    if (env.light_distance() <= 3) {
      REQUIRE(dist == env.light_distance());
      REQUIRE(light == env.light_color());
      REQUIRE(light != SidLight::none);
    } else {
      REQUIRE(light == SidLight::none);
      REQUIRE(dist == 3);
    }
    const double street = dist != 0                   ? 0
                          : light == SidLight::green  ? 20
                          : light == SidLight::yellow ? 10
                                                      : -20;
    REQUIRE(result.reward == 1 + street);
    if (dist == 0) {
      paid_at_light.push_back(street);
      if (action == forward) {
        ++lights_met;
      }
    }
    if (distance == 0 && action == forward) {
      // Left the light behind.
      REQUIRE(env.light_distance() >= 4);
    }
  }
  CHECK(lights_met > 10);
  CHECK(std::count(paid_at_light.begin(), paid_at_light.end(), 20) > 0);
  CHECK(std::count(paid_at_light.begin(), paid_at_light.end(), 10) > 0);
  CHECK(std::count(paid_at_light.begin(), paid_at_light.end(), -20) > 0);
}

TEST_CASE("sid: lights are spaced by the configured gaps") {
  SidConfig config = plain_road();
  config.lights = true;
  config.light_gap_min = 5;
  config.light_gap_max = 7;
  SidWorld env(config);
  env.reset(4);
  std::int32_t travelled = 0;
  std::vector<std::int32_t> light_rows{env.light_distance()};
  std::set<std::int32_t> gaps;
  for (int i = 0; i < 2000; ++i) {
    const std::int32_t before = env.light_distance();
    env.step(forward);
    ++travelled;
    if (env.light_distance() != before - 1) {
      light_rows.push_back(travelled + env.light_distance());
      gaps.insert(light_rows.back() - light_rows[light_rows.size() - 2]);
    }
  }
  CHECK(light_rows.front() >= 5);
  CHECK(gaps == std::set<std::int32_t>{5, 6, 7});
}

TEST_CASE("sid: switched off, obstacles and lights never appear") {
  SidConfig config;
  config.obstacles = false;
  config.lights = false;
  SidWorld env(config);
  Rng pick(2);
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    auto t = random_episode(env, seed, Rng(pick.next()));
    for (const auto& observation : t.observations) {
      for (std::size_t s = 9; s < 18; ++s) {
        REQUIRE(observation[s] == 0);
      }
      REQUIRE(observation[light_slot] == 0);
      REQUIRE(observation[dist_slot] == 3);
    }
    for (std::size_t i = 0; i < t.rewards.size(); ++i) {
      REQUIRE(t.rewards[i] == t.observations[i + 1][road_slot(0, 0)]);
    }
  }
  CHECK(env.light_distance() == -1);
  CHECK(env.light_color() == SidLight::none);

  // Lights only: lights appear, obstacles do not.
  config.lights = true;
  SidWorld lights_only(config);
  bool saw_light = false;
  auto t = random_episode(lights_only, 9, Rng(1));
  for (const auto& observation : t.observations) {
    for (std::size_t s = 9; s < 18; ++s) {
      REQUIRE(observation[s] == 0);
    }
    saw_light = saw_light || observation[light_slot] != 0;
  }
  CHECK(saw_light);
}

TEST_CASE("sid: the episode never terminates and is truncated at the step cap") {
  SidConfig config;
  config.step_cap = 50;
  SidWorld env(config);
  auto t = random_episode(env, 1, Rng(1));
  REQUIRE(t.rewards.size() == 50);
  for (std::size_t i = 0; i < 50; ++i) {
    CHECK_FALSE(t.terminated[i]);
    CHECK(t.truncated[i] == (i == 49));
  }
  CHECK_THROWS_AS(env.step(stay), std::logic_error);
}

TEST_CASE("sid: bad use is refused") {
  SidWorld env;
  CHECK_THROWS_AS(env.step(stay), std::logic_error);
  env.reset(0);
  CHECK_THROWS_AS(env.step(6), std::out_of_range);
  SidConfig narrow;
  narrow.world_width = 4;  // 3 lanes leave no sidewalk on one side
  CHECK_THROWS_AS(SidWorld(narrow), std::invalid_argument);
  SidConfig close;
  close.light_gap_min = 3;  // two lights could be in view at once
  CHECK_THROWS_AS(SidWorld(close), std::invalid_argument);
  SidConfig density;
  density.obstacle_density = 1.5;
  CHECK_THROWS_AS(SidWorld(density), std::invalid_argument);
  SidConfig rules;
  rules.rules = static_cast<SidRules>(2);  // neither literal nor passing
  CHECK_THROWS_AS(SidWorld(rules), std::invalid_argument);
}

TEST_CASE("sid: the same seed gives the same trajectory, different seeds differ") {
  SidWorld env;
  auto a = random_episode(env, 123, Rng(7));
  auto b = random_episode(env, 123, Rng(7));
  auto c = random_episode(env, 124, Rng(7));
  CHECK(a == b);
  CHECK_FALSE(a == c);
}

TEST_CASE("sid: the reward is the spec's, evaluated on every step of random runs") {
  const auto model = load_example("examples/sid.rwd");
  rewardc::analyzer::Evaluator evaluator(model);
  Rng pick(77);
  for (bool obstacles : {true, false}) {
    for (bool lights : {true, false}) {
      SidConfig config;
      config.obstacles = obstacles;
      config.lights = lights;
      config.obstacle_density = 0.3;
      config.curve_probability = 0.3;
      SidWorld env(config);
      std::set<double> rewards;
      for (std::uint64_t seed = 0; seed < 20; ++seed) {
        auto t = random_episode(env, seed, Rng(pick.next()));
        for (std::size_t i = 0; i < t.rewards.size(); ++i) {
          REQUIRE(rewardc::testing::within_layout(t.observations[i + 1], env.layout()));
          REQUIRE(t.rewards[i] == evaluator.reward(t.observations[i + 1], t.actions[i]));
          rewards.insert(t.rewards[i]);
        }
      }
      // The runs exercise the terms that are switched on.
      CHECK(rewards.count(0) + rewards.count(1) > 0);
      if (obstacles) {
        CHECK((rewards.count(-9) + rewards.count(-10) + rewards.count(-4) + rewards.count(-5)) > 0);
      }
      if (lights) {
        CHECK((rewards.count(21) + rewards.count(20) + rewards.count(-19) + rewards.count(-20)) >
              0);
      }
    }
  }
}

namespace {

SidConfig passing_lights() {
  SidConfig config = plain_road();
  config.rules = SidRules::passing;
  config.lights = true;
  return config;
}

bool advances(int action) {
  return action == forward || action == jump_left || action == jump_right;
}

}  // namespace

TEST_CASE("sid passing: the road pays only a step that advances the car onto the road") {
  SidConfig config = plain_road();
  config.rules = SidRules::passing;
  SidWorld env(config);
  env.reset(2);
  CHECK(env.step(stay).reward == 0);
  CHECK(env.step(forward).reward == 1);
  // Turns change lane without advancing: nothing, on the road or off it.
  const int toward_edge = env.car_column() <= 3 ? turn_left : turn_right;
  while (env.observation()[road_slot(0, 0)] == 1) {
    CHECK(env.step(toward_edge).reward == 0);
  }
  // Advancing on the sidewalk pays nothing either; advancing back onto the road does.
  CHECK(env.step(forward).reward == 0);
  const int back = toward_edge == turn_left ? jump_right : jump_left;
  auto result = env.step(back);
  CHECK(result.observation[road_slot(0, 0)] == 1);
  CHECK(result.reward == 1);
  CHECK(env.step(stay).reward == 0);
}

TEST_CASE("sid passing: a light pays once, on the step the car arrives in its row") {
  SidWorld env(passing_lights());
  env.reset(30);
  int arrivals = 0;
  int waited_in_row = 0;
  std::set<double> paid;
  Rng pick(9);
  for (int i = 0; i < 3000; ++i) {
    const std::int32_t before = env.light_distance();
    // Drive, and sit a few steps in every light's row (the literal rules pay each of them).
    int action = forward;
    if (before == 0 && pick.below(4) != 0) {
      const std::array<int, 3> sit = {stay, turn_left, turn_right};
      action = sit[static_cast<std::size_t>(pick.below(3))];
    } else if (before > 0 && pick.below(3) == 0) {
      action = static_cast<int>(pick.below(6));
    }
    auto result = env.step(action);
    const std::int32_t dist = result.observation[dist_slot];
    const auto light = static_cast<SidLight>(result.observation[light_slot]);
    const bool arrived = before > 0 && env.light_distance() == 0;
    // The car arrives only by advancing; a light can never be jumped over.
    REQUIRE_FALSE((arrived && !advances(action)));
    if (before > 0 && advances(action)) {
      REQUIRE(env.light_distance() >= 0);
      REQUIRE(env.light_distance() == std::max(0, before - (action == forward ? 1 : 2)));
    }
    const double road = advances(action) && result.observation[road_slot(0, 0)] == 1 ? 1 : 0;
    double street = 0;
    if (arrived) {
      ++arrivals;
      REQUIRE(dist == 0);
      street = light == SidLight::green ? 20 : light == SidLight::yellow ? 10 : -20;
      paid.insert(street);
    } else if (before == 0 && dist == 0) {
      ++waited_in_row;  // still in the row: paid nothing more
    }
    REQUIRE(result.reward == road + street);
  }
  CHECK(arrivals > 50);
  CHECK(waited_in_row > 50);
  CHECK(paid == std::set<double>{-20, 10, 20});
}

TEST_CASE("sid passing: a jump from the row before a light ends in its row") {
  SidConfig config = passing_lights();
  config.light_gap_min = 8;
  config.light_gap_max = 8;
  SidWorld env(config);
  env.reset(5);
  while (env.light_distance() != 1) {
    env.step(forward);
  }
  const std::int32_t column = env.car_column();
  const auto road = road_rows(env);
  auto result = env.step(jump_right);
  // One column aside and one row ahead, into the light's row, and judged there.
  CHECK(env.car_column() == std::min(column + 1, 6));
  CHECK(env.light_distance() == 0);
  CHECK(env.road_left(0) == road[1]);
  CHECK(env.road_left(1) == road[2]);
  CHECK(result.observation[dist_slot] == 0);
  CHECK(result.reward != result.observation[road_slot(0, 0)]);  // the light paid
  // From the row itself, a jump leaves it two rows behind: 8 - 2 rows to the next light.
  env.step(jump_left);
  CHECK(env.light_distance() == 6);
  // The literal rules keep the jump over a light (unjudged).
  SidConfig literal = config;
  literal.rules = SidRules::literal;
  SidWorld old(literal);
  old.reset(5);
  while (old.light_distance() != 1) {
    old.step(forward);
  }
  result = old.step(jump_right);
  CHECK(old.light_distance() == 8 - 1);
  CHECK(result.observation[dist_slot] == 3);
}

TEST_CASE("sid passing: standing still is not free, with obstacles coming toward the car") {
  SidConfig config = plain_road();
  config.rules = SidRules::passing;
  config.obstacles = true;
  SidWorld env(config);
  env.reset(4);
  double standing = 0;
  for (int i = 0; i < 1000; ++i) {
    standing += env.step(stay).reward;
  }
  // Staying earns nothing from the road, and obstacles still come: the sum is negative.
  CHECK(standing < 0);
  // The literal rules pay a standing car 1 per step on the road.
  SidConfig literal = config;
  literal.rules = SidRules::literal;
  SidWorld old(literal);
  old.reset(4);
  CHECK(old.step(stay).reward ==
        old.observation()[road_slot(0, 0)] - (old.observation()[obst_slot(0, 0)] == 2   ? 10
                                              : old.observation()[obst_slot(0, 0)] == 1 ? 5
                                                                                        : 0));
}

TEST_CASE("sid passing: the reward is examples/sid_passing.rwd's, on every step of random runs") {
  const auto model = load_example("examples/sid_passing.rwd");
  rewardc::analyzer::Evaluator evaluator(model);
  const auto literal_model = load_example("examples/sid.rwd");
  rewardc::analyzer::Evaluator literal(literal_model);
  Rng pick(78);
  for (bool obstacles : {true, false}) {
    for (bool lights : {true, false}) {
      SidConfig config;
      config.rules = SidRules::passing;
      config.obstacles = obstacles;
      config.lights = lights;
      config.obstacle_density = 0.3;
      config.curve_probability = 0.3;
      SidWorld env(config);
      rewardc::testing::require_matches_spec(env, model);
      std::set<double> rewards;
      int differs_from_literal = 0;
      for (std::uint64_t seed = 0; seed < 20; ++seed) {
        auto t = random_episode(env, seed, Rng(pick.next()));
        for (std::size_t i = 0; i < t.rewards.size(); ++i) {
          REQUIRE(rewardc::testing::within_layout(t.observations[i + 1], env.layout()));
          REQUIRE(t.rewards[i] == evaluator.reward(t.observations[i + 1], t.actions[i]));
          REQUIRE(t.rewards[i] ==
                  SidWorld::reward_of(t.observations[i + 1], t.actions[i], SidRules::passing));
          differs_from_literal +=
              t.rewards[i] != literal.reward(t.observations[i + 1], t.actions[i]);
          rewards.insert(t.rewards[i]);
        }
      }
      // The runs exercise the terms that are switched on, and the rules differ.
      CHECK(rewards.count(0) > 0);
      CHECK(rewards.count(1) > 0);
      CHECK(differs_from_literal > 0);
      if (obstacles) {
        CHECK((rewards.count(-9) + rewards.count(-10) + rewards.count(-4) + rewards.count(-5)) > 0);
      }
      if (lights) {
        CHECK((rewards.count(21) + rewards.count(-19) + rewards.count(11)) > 0);
      }
    }
  }
}
