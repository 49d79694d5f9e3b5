// Replay (AgentConfig::replay): an episode's updates made again when it ends, last first,
// checked against the same arithmetic written out by hand; when an episode ends (terminal,
// truncated, abandoned), logs that fill, lanes, and what it refuses.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include <rewardc/checkpoint.hpp>
#include <rewardc/modular_agent.hpp>

using namespace rewardc;
using Catch::Matchers::Contains;

namespace {

// A corridor x in 0 .. 5, actions left and right; the one module is paid 1 on reaching x = 5.
struct Corridor {
  static constexpr std::uint64_t states = 6;
  static constexpr std::int64_t family_size = 1;
  static constexpr bool achievement = false;
  static std::uint64_t index(Observation obs, std::int64_t) { return std::uint64_t(obs[0]); }
  static double reward(Observation obs, std::int32_t, std::int64_t) {
    return obs[0] == 5 ? 1.0 : 0.0;
  }
};
struct CorridorTask {
  static constexpr std::int32_t action_count = 2;
  static ObservationLayout layout() { return {{"x", 6, 0}}; }
};
using CorridorModules = StaticModules<CorridorTask, Corridor>;
using CorridorAgent = ModularAgent<CorridorModules>;

constexpr std::int32_t right = 1;

AgentConfig corridor_config(double alpha, std::int32_t replay) {
  AgentConfig c;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, alpha};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.0));
  c.seed = 1;
  c.replay = replay;
  return c;
}

// Walks right from x = 0 to x = to, the last step terminal when `terminal`.
void walk_right(CorridorAgent& agent, std::int32_t to, bool terminal) {
  std::array<std::int32_t, 1> obs{0};
  agent.begin_episode(obs);
  for (std::int32_t x = 1; x <= to; ++x) {
    agent.override_action(right);
    obs[0] = x;
    agent.observe(obs, terminal && x == to);
  }
}

float q_right(const CorridorAgent& agent, std::int32_t x) {
  return agent.tables()[0].q(0, std::uint64_t(x), right);
}
std::uint32_t visits_right(const CorridorAgent& agent, std::int32_t x) {
  return agent.tables()[0].visits(0, std::uint64_t(x), right);
}

// The same updates by hand: Q-learning on the corridor's "right" entries (left stays 0, so
// the max over a row is its right entry when that is positive).
struct HandCorridor {
  std::array<float, 6> q{};
  double alpha;
  void update(std::int32_t x, bool terminal) {
    const double reward = x + 1 == 5 ? 1.0 : 0.0;
    const double bootstrap = terminal ? 0.0 : 0.9 * std::max(0.0, double(q[std::size_t(x + 1)]));
    const double old = q[std::size_t(x)];
    q[std::size_t(x)] = float(old + alpha * (reward + bootstrap - old));
  }
};

}  // namespace

TEST_CASE("replay: one backward pass carries an episode's end to its first state") {
  CorridorAgent plain(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 0));
  CorridorAgent replayed(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
  walk_right(plain, 5, true);
  walk_right(replayed, 5, true);
  // Without replay only the step onto the goal has learned; with one pass every step has, the
  // value discounted by the steps still to go.
  CHECK(q_right(plain, 4) == 1.0f);
  for (std::int32_t x = 0; x < 4; ++x) {
    CHECK(q_right(plain, x) == 0.0f);
  }
  HandCorridor hand{{}, 1.0};
  for (std::int32_t x = 0; x < 5; ++x) {
    hand.update(x, x == 4);
  }
  for (std::int32_t x = 4; x >= 0; --x) {
    hand.update(x, x == 4);
  }
  for (std::int32_t x = 0; x < 5; ++x) {
    INFO("x = " << x);
    CHECK(q_right(replayed, x) == hand.q[std::size_t(x)]);
    CHECK(visits_right(replayed, x) == 2);  // the step and its replay
  }
  CHECK(q_right(replayed, 0) == Approx(0.9 * 0.9 * 0.9 * 0.9).epsilon(1e-6));
  // Replay draws nothing and counts no step.
  CHECK(replayed.steps() == plain.steps());
  CHECK(replayed.rng().state() == plain.rng().state());
}

TEST_CASE("replay: n passes, each from the last update to the first") {
  for (std::int32_t passes : {1, 2, 3}) {
    INFO(passes << " passes");
    CorridorAgent agent(CorridorModules{}, CorridorTask::layout(), corridor_config(0.5, passes));
    HandCorridor hand{{}, 0.5};
    for (int episode = 0; episode < 3; ++episode) {
      walk_right(agent, 5, true);
      for (std::int32_t x = 0; x < 5; ++x) {
        hand.update(x, x == 4);
      }
      for (std::int32_t p = 0; p < passes; ++p) {
        for (std::int32_t x = 4; x >= 0; --x) {
          hand.update(x, x == 4);
        }
      }
    }
    for (std::int32_t x = 0; x < 5; ++x) {
      INFO("x = " << x);
      CHECK(q_right(agent, x) == hand.q[std::size_t(x)]);
      CHECK(visits_right(agent, x) == std::uint32_t(3 * (1 + passes)));
    }
  }
}

TEST_CASE("replay: a truncated episode is replayed when the next begins or when abandoned") {
  for (bool abandon : {false, true}) {
    INFO((abandon ? "abandoned" : "the next episode begun"));
    CorridorAgent agent(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
    walk_right(agent, 5, false);  // reaches the goal, but the episode goes on
    CHECK(q_right(agent, 4) == 1.0f);
    CHECK(q_right(agent, 3) == 0.0f);  // not replayed yet
    if (abandon) {
      agent.abandon_episode();
    } else {
      const std::array<std::int32_t, 1> start{0};
      agent.begin_episode(start);
    }
    CHECK(q_right(agent, 3) == Approx(0.9).epsilon(1e-6));
    CHECK(q_right(agent, 0) == Approx(0.9 * 0.9 * 0.9 * 0.9).epsilon(1e-6));
    CHECK(visits_right(agent, 0) == 2);
  }
}

TEST_CASE("replay: loading a checkpoint mid-episode discards the updates pending") {
  // The agent without merging loads mid-episode; the one with it refuses, changing nothing.
  using Lean = ModularAgent<CorridorModules, learning_only>;
  Lean agent(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
  const Lean untrained(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
  const std::vector<unsigned char> bytes =
      checkpoint_bytes(untrained, 7, training_record(untrained.config()));
  std::array<std::int32_t, 1> obs{0};
  agent.begin_episode(obs);
  for (std::int32_t x = 1; x <= 5; ++x) {  // five updates pending
    agent.override_action(right);
    obs[0] = x;
    agent.observe(obs, false);
  }
  load_checkpoint_bytes(agent, bytes, 7);
  obs[0] = 0;
  agent.begin_episode(obs);
  // Replayed on the loaded tables, the step onto the goal would have made Q(4, right) 1 again.
  for (std::int32_t x = 0; x < 5; ++x) {
    INFO("x = " << x);
    CHECK(agent.tables()[0].q(0, std::uint64_t(x), right) == 0.0f);
    CHECK(agent.tables()[0].visits(0, std::uint64_t(x), right) == 0);
  }

  CorridorAgent full(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
  walk_right(full, 5, false);
  const std::uint64_t steps = full.steps();
  CHECK_THROWS_WITH(load_checkpoint_bytes(full, bytes, 7),
                    Contains("an episode is in progress: this agent loads a checkpoint between "
                             "episodes only"));
  CHECK(full.steps() == steps);
  CHECK(q_right(full, 4) == 1.0f);  // the tables as they were
  full.abandon_episode();           // and the episode's replay still to come
  CHECK(q_right(full, 3) == Approx(0.9).epsilon(1e-6));
}

TEST_CASE("replay: a log smaller than the episode is replayed in chunks as it fills") {
  AgentConfig config = corridor_config(1.0, 1);
  config.replay_capacity = 2;
  CorridorAgent agent(CorridorModules{}, CorridorTask::layout(), config);
  walk_right(agent, 5, true);
  // Updates 1 and 2 are replayed before update 3, 3 and 4 before 5, and 5 at the end: each
  // chunk before the goal's value reached it, so only the last step knows the goal.
  HandCorridor hand{{}, 1.0};
  for (std::int32_t x : {0, 1, 1, 0, 2, 3, 3, 2, 4, 4}) {
    hand.update(x, x == 4);
  }
  for (std::int32_t x = 0; x < 5; ++x) {
    INFO("x = " << x);
    CHECK(q_right(agent, x) == hand.q[std::size_t(x)]);
    CHECK(visits_right(agent, x) == 2);
  }
  CHECK(q_right(agent, 3) == 0.0f);  // 0.9 with a log that holds the episode
}

TEST_CASE("replay: each lane replays its own episode") {
  CorridorAgent agent(CorridorModules{}, CorridorTask::layout(), corridor_config(1.0, 1));
  auto other = agent.episode_context();
  std::array<std::int32_t, 1> obs{0};
  // Lane A walks to x = 2 and waits in its context while lane B walks the whole corridor.
  agent.begin_episode(obs);
  for (std::int32_t x = 1; x <= 2; ++x) {
    agent.override_action(right);
    obs[0] = x;
    agent.observe(obs, false);
  }
  agent.swap_episode(other);
  walk_right(agent, 5, true);
  // B's end replayed B's five updates, not A's two: A's steps are counted once each.
  CHECK(visits_right(agent, 0) == 3);
  CHECK(visits_right(agent, 1) == 3);
  CHECK(visits_right(agent, 2) == 2);
  agent.swap_episode(other);
  for (std::int32_t x = 3; x <= 5; ++x) {
    agent.override_action(right);
    obs[0] = x;
    agent.observe(obs, x == 5);
  }
  for (std::int32_t x = 0; x < 5; ++x) {
    INFO("x = " << x);
    CHECK(visits_right(agent, x) == 4);
  }
}

TEST_CASE("replay: what it refuses, with messages that say why") {
  AgentConfig c = corridor_config(0.5, 1);
  CHECK_FALSE(c.conflict());
  for (LearnerKind learner : {LearnerKind::sarsa, LearnerKind::global_greedy}) {
    c.learner.kind = learner;
    REQUIRE(c.conflict());
    CHECK(c.conflict()->setting == Setting::replay);
    CHECK(c.conflict()->rule == SettingRule::needs_q_or_mean);
    CHECK_THROWS_WITH(CorridorAgent(CorridorModules{}, CorridorTask::layout(), c),
                      Contains("replay needs the q or the mean learner"));
  }
  c.learner.kind = LearnerKind::mean;
  CHECK_FALSE(c.conflict());
  c.arbitration.enabled = true;
  CHECK(c.conflict()->rule == SettingRule::excludes_statistics);
  CHECK_THROWS_WITH(c.validate(), Contains("replay with the arbitration statistics on"));
  c.merge.enabled = true;
  CHECK(c.conflict()->rule == SettingRule::excludes_merge);
  CHECK_THROWS_WITH(c.validate(), Contains("merged modules are not replayed"));
  c = corridor_config(0.5, -1);
  CHECK_THROWS_WITH(c.validate(), Contains("replay must be in 0 .. 100 passes, not -1"));
  c.replay = 101;
  CHECK_THROWS_WITH(c.validate(), Contains("not 101"));
  c.replay = 1;
  c.replay_capacity = 0;
  CHECK_THROWS_WITH(c.validate(), Contains("replay_capacity must be in 1 .. 2^24 updates (32 "
                                           "bytes each, per episode context), not 0"));
  // 2^32 updates were 128 GiB, refused only as std::bad_alloc when the agent was built.
  c.replay_capacity = std::int64_t(1) << 32;
  CHECK_THROWS_WITH(c.validate(), Contains("not 4294967296"));
  c.replay_capacity = AgentConfig::max_replay_capacity + 1;
  CHECK_THROWS_WITH(c.validate(), Contains("not 16777217"));
  c.replay_capacity = AgentConfig::max_replay_capacity;
  CHECK_NOTHROW(c.validate());
  c.replay = 0;  // the capacity means nothing without replay
  CHECK_NOTHROW(c.validate());
  CHECK(setting_name(Setting::replay) == "replay");
}
