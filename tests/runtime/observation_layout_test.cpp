// The layout check an agent makes against an environment.
#include <catch2/catch.hpp>

#include <rewardc/observation_layout.hpp>

using rewardc::layout_mismatch;
using rewardc::ObservationLayout;

TEST_CASE("equal layouts match") {
  ObservationLayout a{{"x", 20, 0}, {"visited[0]", 2, 0}};
  CHECK_FALSE(layout_mismatch(a, a));
}

TEST_CASE("the first differing sensor is named") {
  ObservationLayout agent{{"x", 20, 0}, {"y", 20, 0}, {"visited[0]", 2, 0}};
  ObservationLayout env{{"x", 20, 0}, {"y", 10, 0}, {"visited[1]", 2, 0}};
  auto message = layout_mismatch(agent, env);
  REQUIRE(message);
  CHECK(*message ==
        "observation slot 1: the agent expects 'y' (0 .. 19), the environment "
        "provides 'y' (0 .. 9)");
  ObservationLayout offset{{"x", 20, -1}, {"y", 20, 0}, {"visited[0]", 2, 0}};
  CHECK(*layout_mismatch(agent, offset) ==
        "observation slot 0: the agent expects 'x' (0 .. 19), the environment provides 'x' "
        "(-1 .. 18)");
}

TEST_CASE("a shorter observation is refused") {
  ObservationLayout agent{{"x", 20, 0}, {"y", 20, 0}};
  ObservationLayout env{{"x", 20, 0}};
  CHECK(*layout_mismatch(agent, env) ==
        "the agent expects 2 observation slots, the environment provides 1");
}
