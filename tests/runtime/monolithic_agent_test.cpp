// The monolithic baseline: its mixed-radix index, its size refusal, and that it learns exactly
// like a one-module modular agent (the same learning code, bit for bit).
#include <algorithm>
#include <catch2/catch.hpp>

#include <cstring>
#include <string>

#include <rewardc/modular_agent.hpp>
#include <rewardc/monolithic_agent.hpp>

#include "test_mdp.hpp"

using namespace rewardc;
using namespace rewardc::test;

namespace {

std::string refusal(const ObservationLayout& layout, std::int32_t actions, std::uint64_t limit) {
  try {
    MonolithicAgent agent(layout, actions, AgentConfig{}, limit);
  } catch (const std::length_error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("the monolithic index is mixed radix over every slot, slot 0 most significant") {
  const ObservationLayout layout{{"a", 3, -1}, {"b", 2, 0}, {"c", 4, 0}};
  MonolithicAgent agent(layout, 2, AgentConfig{});
  CHECK(agent.states() == 24);
  const std::array<std::int32_t, 3> lowest{-1, 0, 0};
  const std::array<std::int32_t, 3> some{1, 1, 2};
  const std::array<std::int32_t, 3> highest{1, 1, 3};
  CHECK(agent.index(lowest) == 0);
  CHECK(agent.index(some) == 2 * 8 + 1 * 4 + 2);
  CHECK(agent.index(highest) == 23);
  CHECK(agent.tables()[0].rows() == 24);
}

TEST_CASE("the monolithic agent refuses a table that would not fit") {
  // Grid world, N = 10, 20 x 20: 400 * 2^10 = 409600 states, 4 actions, 8 bytes an entry.
  ObservationLayout grid{{"x", 20, 0}, {"y", 20, 0}};
  for (int i = 0; i < 10; ++i) {
    grid.push_back({"visited[" + std::to_string(i) + "]", 2, 0});
  }
  const std::string small = refusal(grid, 4, 1 << 20);
  CHECK(contains(small, "409600 states"));
  CHECK(contains(small, "13107200 bytes"));
  CHECK(contains(small, "limit of 1048576 bytes"));
  CHECK(refusal(grid, 4, default_table_byte_limit).empty());

  // SID: 2^9 * 3^9 * 4 * 4 = 161243136 states, 6 actions: 7.7e9 bytes, over 4 GiB.
  ObservationLayout sid;
  for (int i = 0; i < 9; ++i) {
    sid.push_back({"road" + std::to_string(i), 2, 0});
  }
  for (int i = 0; i < 9; ++i) {
    sid.push_back({"obst" + std::to_string(i), 3, 0});
  }
  sid.push_back({"light", 4, 0});
  sid.push_back({"light_dist", 4, 0});
  const std::string driving = refusal(sid, 6, default_table_byte_limit);
  CHECK(contains(driving, "161243136 states"));
  CHECK(contains(driving, std::to_string(161243136ULL * 6 * 8) + " bytes"));
  CHECK(contains(driving, "limit of 4294967296 bytes"));

  // 70 bools: 2^70 states do not fit in 64 bits at all.
  ObservationLayout huge(70, SensorLayout{"b", 2, 0});
  CHECK(contains(refusal(huge, 2, default_table_byte_limit), "more than 2^64 states"));
  // 2^62 states fit in 64 bits, their bytes do not.
  ObservationLayout wide(62, SensorLayout{"b", 2, 0});
  CHECK(contains(refusal(wide, 2, default_table_byte_limit), "more than 2^64 bytes"));
}

TEST_CASE("the monolithic agent learns Q* on the chain from the environment's reward") {
  const Mdp mdp = chain(6);
  const RewardFn reward = [](int n, int) { return n == 5 ? 1.0 : 0.0; };
  const auto expected = value_iteration(mdp, reward, 0.9);
  AgentConfig c;
  c.learner = {LearnerKind::q_learning, 0.9, StepSizeKind::constant, 0.5};
  c.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  MonolithicAgent agent({{"s", 6, 0}}, 2, c);
  Rng world(1);
  std::int32_t s = 0;
  agent.begin_episode(std::span<const std::int32_t>(&s, 1));
  for (int i = 0; i < 20000; ++i) {
    const std::int32_t a = agent.act();
    s = mdp.sample(s, a, world);
    const bool terminated = mdp.terminal[std::size_t(s)];
    agent.observe(std::span<const std::int32_t>(&s, 1), reward(s, a), terminated);
    if (terminated) {
      s = 0;
      agent.begin_episode(std::span<const std::int32_t>(&s, 1));
    }
  }
  for (int st = 0; st < 5; ++st) {
    for (int a = 0; a < 2; ++a) {
      CHECK(agent.tables()[0].q(0, std::uint64_t(st), a) ==
            Approx(expected[std::size_t(st * 2 + a)]).margin(1e-4));
    }
  }
}

TEST_CASE("monolithic and one-module modular agents learn bit for bit alike") {
  const Mdp mdp = chain(5);
  const RewardFn reward = [](int n, int a) { return (n == 4 ? 1.0 : 0.0) - 0.1 * a; };
  for (LearnerKind kind : {LearnerKind::q_learning, LearnerKind::sarsa, LearnerKind::global_greedy,
                           LearnerKind::mean}) {
    AgentConfig c;
    c.learner = {kind, 0.8, StepSizeKind::inverse_visits, 0};
    c.exploration = ExplorationConfig::boltzmann(Schedule::exponential(2.0, 0.05, 0.999));
    c.seed = 3;
    MonolithicAgent mono({{"s", 5, 0}}, 2, c);
    ModularAgent modular(MdpModules{5, 2, {reward}}, {{"s", 5, 0}}, c);
    Rng world_a(4), world_b(4);
    std::int32_t sa = 0, sb = 0;
    mono.begin_episode(std::span<const std::int32_t>(&sa, 1));
    modular.begin_episode(std::span<const std::int32_t>(&sb, 1));
    for (int i = 0; i < 5000; ++i) {
      REQUIRE(mono.act() == modular.act());
      const std::int32_t a = mono.act();
      sa = mdp.sample(sa, a, world_a);
      sb = mdp.sample(sb, a, world_b);
      const bool terminated = mdp.terminal[std::size_t(sa)];
      mono.observe(std::span<const std::int32_t>(&sa, 1), reward(sa, a), terminated);
      modular.observe(std::span<const std::int32_t>(&sb, 1), terminated);
      if (terminated) {
        sa = sb = 0;
        mono.begin_episode(std::span<const std::int32_t>(&sa, 1));
        modular.begin_episode(std::span<const std::int32_t>(&sb, 1));
      }
    }
    const QTable& x = mono.tables()[0];
    const QTable& y = modular.tables()[0];
    CHECK(std::memcmp(x.values().data(), y.values().data(), 5 * 2 * sizeof(float)) == 0);
    CHECK(std::ranges::equal(x.visit_counts(), y.visit_counts()));
    CHECK(mono.rng() == modular.rng());
  }
}
