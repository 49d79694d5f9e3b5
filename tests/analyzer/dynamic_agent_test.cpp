// The spec fingerprint that `rewardc run` writes into checkpoints, and the dynamic agent's
// checkpoints in-process: what changes the fingerprint, what does not, and a round trip.
#include <unistd.h>
#include <algorithm>

#include <filesystem>

#include <catch2/catch.hpp>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/modular_agent.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/run_command.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;

namespace {

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

std::uint64_t fingerprint_of(const std::string& text) {
  auto r = require_analysis(text);
  return fingerprint(r.model, *r.decomposition);
}

}  // namespace

TEST_CASE("the fingerprint changes with what gives the tables their meaning", "[fingerprint]") {
  const std::string grid =
      replaced(read_source_file("examples/gridworld_latched.rwd"), "const N = 10;", "const N = 3;");
  const std::uint64_t base = fingerprint_of(grid);
  CHECK(fingerprint_of(grid) == base);  // deterministic
  // The layout: more goals, a larger grid, a renamed sensor.
  CHECK(fingerprint_of(replaced(grid, "const N = 3;", "const N = 4;")) != base);
  CHECK(fingerprint_of(replaced(grid, "const SIZE = 20;", "const SIZE = 21;")) != base);
  CHECK(fingerprint_of(replaced(replaced(grid, "sensor x ", "sensor col "), "depends on x,",
                                "depends on col,")) != base);
  // The actions, by name and order, not only by count.
  CHECK(fingerprint_of(replaced(grid, "action up, down, left, right;",
                                "action down, up, left, right;")) != base);
  // The modules: a sensor less in every module's state. Without a clause y would still be
  // seen (x depends by default on what no other module rewards), so x and y get their own.
  const std::string own =
      replaced(replaced(grid, "sensor x : 0 .. SIZE-1;", "sensor x : 0 .. SIZE-1 depends on x;"),
               "sensor y : 0 .. SIZE-1;", "sensor y : 0 .. SIZE-1 depends on y;");
  CHECK(fingerprint_of(own) == base);
  CHECK(fingerprint_of(replaced(own, "latched depends on x, y;", "latched depends on x;")) != base);
  // What leaves the tables' meaning alone: the task's name, the reward's scale.
  CHECK(fingerprint_of(replaced(grid, "task gridworld;", "task walk;")) == base);
  CHECK(fingerprint_of(replaced(grid, "visited[i] / N;", "visited[i] * 2 / N;")) == base);
  // The three examples all differ.
  const std::uint64_t sid = fingerprint_of(read_source_file("examples/sid.rwd"));
  const std::uint64_t fruit = fingerprint_of(read_source_file("examples/fruit.rwd"));
  CHECK(sid != base);
  CHECK(fruit != base);
  CHECK(sid != fruit);
}

namespace {

std::uint64_t reward_print_of(const std::string& text) {
  auto r = require_analysis(text);
  return reward_fingerprint(r.model);
}

}  // namespace

TEST_CASE("the reward's own fingerprint changes with what the reward computes", "[fingerprint]") {
  const std::string grid =
      replaced(read_source_file("examples/gridworld_latched.rwd"), "const N = 10;", "const N = 3;");
  const std::uint64_t base = reward_print_of(grid);
  CHECK(base != 0);  // 0 is a record's "not recorded"
  CHECK(reward_print_of(grid) == base);
  // What the structure's fingerprint leaves out: the reward's scale, a constant added.
  CHECK(reward_print_of(replaced(grid, "visited[i] / N;", "visited[i] * 2 / N;")) != base);
  CHECK(reward_print_of(replaced(grid, "visited[i] / N;", "visited[i] / N - 0.01;")) != base);
  // The episode's end, which decides what a return sums.
  CHECK(reward_print_of(replaced(grid, "terminates when all(i : 0 .. N-1) visited[i];",
                                 "terminates when any(i : 0 .. N-1) visited[i];")) != base);
  // A constant given on the command line, as the taxi's DELIVERED.
  const std::string taxi = read_source_file("examples/taxi.rwd");
  CHECK(reward_print_of(replaced(taxi, "const DELIVERED = 20;", "const DELIVERED = 40;")) !=
        reward_print_of(taxi));
  // What leaves the reward alone: the task's name, comments and spacing.
  CHECK(reward_print_of(replaced(grid, "task gridworld;", "task walk;")) == base);
  CHECK(reward_print_of(replaced(grid, "reward = sum(i : 0 .. N-1) visited[i] / N;",
                                 "// the same\nreward  =  sum(i : 0 .. N-1)  visited[i]/N;")) ==
        base);
  // A let is its expression written out.
  CHECK(reward_print_of(replaced(grid, "reward = sum(i : 0 .. N-1) visited[i] / N;",
                                 "let share(i) = visited[i] / N;\n"
                                 "reward = sum(i : 0 .. N-1) share(i);")) == base);
  // A rewritten form that computes the same is another fingerprint: it hashes the form.
  CHECK(reward_print_of(replaced(grid, "visited[i] / N;", "(visited[i] + 0) / N;")) != base);
}

TEST_CASE("a dynamic agent's checkpoint restores its tables, steps and RNG", "[fingerprint]") {
  auto r = require_analysis(replaced(
      replaced(read_source_file("examples/gridworld_latched.rwd"), "const N = 10;", "const N = 2;"),
      "const SIZE = 20;", "const SIZE = 5;"));
  const std::uint64_t print = fingerprint(r.model, *r.decomposition);
  rewardc::GridWorld env({.size = 5, .goals = 2, .step_cap = 100});
  rewardc::AgentConfig config;
  config.seed = 3;
  config.stream = 1;
  using Agent = rewardc::ModularAgent<DynamicModules>;
  Agent trained(DynamicModules(r.model, *r.decomposition), env.layout(), config);
  env.reset(0);
  trained.begin_episode(env.observation());
  for (int step = 0; step < 2000; ++step) {
    const rewardc::StepResult s = env.step(trained.act());
    trained.observe(s.observation, s.terminated);
    if (s.terminated || s.truncated) {
      trained.begin_episode(env.reset(0));
    }
  }
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("rewardc_dynamic_agent_" + std::to_string(::getpid()) + ".ckpt"))
                               .string();
  rewardc::save_checkpoint(trained, path, print);

  Agent fresh(DynamicModules(r.model, *r.decomposition), env.layout(), config);
  // Another spec's fingerprint is refused and leaves the agent as it was.
  CHECK_THROWS_AS(rewardc::load_checkpoint(fresh, path, print + 1), rewardc::CheckpointError);
  CHECK(fresh.steps() == 0);
  CHECK(std::ranges::all_of(fresh.tables()[0].values(), [](float q) { return q == 0.0f; }));
  rewardc::load_checkpoint(fresh, path, print);
  std::filesystem::remove(path);
  CHECK(fresh.steps() == trained.steps());
  CHECK(fresh.rng() == trained.rng());
  REQUIRE(fresh.tables().size() == trained.tables().size());
  CHECK(std::ranges::equal(fresh.tables()[0].values(), trained.tables()[0].values()));
  CHECK(std::ranges::equal(fresh.tables()[0].visit_counts(), trained.tables()[0].visit_counts()));
  // From here the two agents act alike.
  for (std::uint64_t seed = 0; seed < 5; ++seed) {
    auto obs = env.reset(seed);
    CHECK(fresh.greedy(obs) == trained.greedy(obs));
  }
}
