// What an expression reads (read_set.hpp), the memo of its last value keyed by that
// (value_memo.hpp), and the agent's memo of the spec's end condition per episode context
// (episode_end.hpp): along walks where few slots change a step, each gives back exactly what
// evaluating afresh gives, and both of its paths (a repeat, a change) are taken.
#include <catch2/catch.hpp>

#include <bit>
#include <string>
#include <vector>

#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/read_set.hpp"
#include "analyzer/model/value_memo.hpp"
#include "rewardc/modular_agent.hpp"
#include "rewardc/rng.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/run_command.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::read_source_file;
using rewardc::testing::require_analysis;

namespace {

std::vector<SlotId> memo_slots_named(const Model& model, std::initializer_list<std::string> names) {
  std::vector<SlotId> slots;
  for (const std::string& name : names) {
    bool found = false;
    for (std::size_t s = 0; s < model.slots.size(); ++s) {
      if (model.slots[s].name == name) {
        slots.push_back(static_cast<SlotId>(s));
        found = true;
      }
    }
    INFO(name);
    REQUIRE(found);
  }
  return slots;
}

std::vector<std::int32_t> memo_lowest(const Model& model) {
  std::vector<std::int32_t> obs;
  for (const Slot& slot : model.slots) {
    obs.push_back(slot.domain.low);
  }
  return obs;
}

// The next observation of a sticky walk: each slot redrawn with probability 1 / `stay`.
void memo_wander(const Model& model, std::vector<std::int32_t>& obs, rewardc::Rng& rng,
                 std::uint64_t stay) {
  for (std::size_t s = 0; s < obs.size(); ++s) {
    if (rng.below(stay) == 0) {
      const Domain& d = model.slots[s].domain;
      obs[s] = d.low + static_cast<std::int32_t>(rng.below(d.size()));
    }
  }
}

const char* const memo_mixed_spec = R"(
task mixed;
sensor x : -2 .. 2;
sensor y : 0 .. 3;
sensor unread : 0 .. 5;
sensor flag[i : 4] : bool;
action left, right;
reward = x + prev(y) * (action == right) + sum(i : 0 .. 3) became(flag[i]) * (i + 1);
terminates when all(i : 0 .. 3) flag[i] or x == -2;
)";

}  // namespace

TEST_CASE("an expression's read set: the slots now, the slots under prev, the action",
          "[value_memo]") {
  auto r = require_analysis(memo_mixed_spec);
  const ReadSet reads = read_set(r.model, r.model.reward);
  CHECK(reads.now == memo_slots_named(r.model, {"x", "flag[0]", "flag[1]", "flag[2]", "flag[3]"}));
  CHECK(reads.before ==
        memo_slots_named(r.model, {"y", "flag[0]", "flag[1]", "flag[2]", "flag[3]"}));
  CHECK(reads.action);
  const ReadSet end = read_set(r.model, r.model.termination);
  CHECK(end.now == r.model.termination_slots);
  CHECK(end.before.empty());
  CHECK_FALSE(end.action);
  CHECK(read_set(r.model, no_expr).now.empty());
}

TEST_CASE("a value memo gives back the expression's value, bit for bit, on sticky walks",
          "[value_memo]") {
  for (const std::string& text :
       {std::string(memo_mixed_spec), read_source_file("examples/fruit.rwd"),
        read_source_file("examples/taxi.rwd")}) {
    auto r = require_analysis(text);
    const Model& model = r.model;
    Evaluator fresh(model);
    Evaluator memoized(model);
    ValueMemo memo(read_set(model, model.reward));
    rewardc::Rng rng(11);
    std::vector<std::int32_t> before = memo_lowest(model);
    std::vector<std::int32_t> obs = before;
    std::size_t computed = 0;
    std::int32_t action = 0;
    const std::size_t steps = 20000;
    for (std::size_t step = 0; step < steps; ++step) {
      before = obs;
      // Mostly calm (a slot or the action changes now and then), with busy stretches.
      const bool calm = step % 500 < 400;
      memo_wander(model, obs, rng, calm ? 300 : 3);
      if (!calm || rng.below(20) == 0) {
        action = static_cast<std::int32_t>(rng.below(model.actions.size()));
      }
      // Sometimes no predecessor, as on an episode's first transition.
      const std::span<const std::int32_t> previous =
          step % 97 == 0 ? std::span<const std::int32_t>{} : std::span<const std::int32_t>(before);
      const double expected = fresh.reward(obs, action, previous);
      const double got = memo.get(obs, previous, action, [&] {
        ++computed;
        return memoized.reward(obs, action, previous);
      });
      INFO(model.task << " step " << step);
      REQUIRE(std::bit_cast<std::uint64_t>(got) == std::bit_cast<std::uint64_t>(expected));
    }
    INFO(model.task);
    CHECK(computed > steps / 50);  // it recomputes where the values change
    CHECK(computed < steps / 2);   // and gives back where they repeat
  }
}

TEST_CASE("the dynamic agent's memo of the end condition: per lane, and never hides a mismatch",
          "[value_memo]") {
  auto r = require_analysis(memo_mixed_spec);
  const Model& model = r.model;
  rewardc::AgentConfig config;
  config.seed = 4;
  rewardc::ModularAgent agent(DynamicModules(model, *r.decomposition), observation_layout(model),
                              config);
  Evaluator condition(model);
  auto ends = [&](const std::vector<std::int32_t>& obs) {
    return condition.evaluate(model.termination, obs, 0) != 0;
  };
  rewardc::Rng rng(5);
  // Two lanes whose observations differ, so that one memo shared by both would be asked about
  // the other lane's state on every step.
  std::vector<std::vector<std::int32_t>> lanes(2, memo_lowest(model));
  for (auto& obs : lanes) {
    obs[static_cast<std::size_t>(memo_slots_named(model, {"x"})[0])] = 1;
  }
  auto other = agent.episode_context();
  agent.begin_episode(lanes[0]);
  agent.swap_episode(other);
  agent.begin_episode(lanes[1]);
  agent.swap_episode(other);
  std::size_t endings = 0;
  for (int step = 0; step < 6000; ++step) {
    const std::size_t k = static_cast<std::size_t>(step % 2);
    if (k == 1) {
      agent.swap_episode(other);
    }
    memo_wander(model, lanes[k], rng, 8);
    const bool terminated = ends(lanes[k]);
    agent.observe(lanes[k], terminated);
    if (terminated) {
      ++endings;
      lanes[k] = memo_lowest(model);
      lanes[k][static_cast<std::size_t>(memo_slots_named(model, {"x"})[0])] = 1;
      agent.begin_episode(lanes[k]);
    }
    if (k == 1) {
      agent.swap_episode(other);
    }
  }
  CHECK(endings > 50);
  CHECK(agent.steps() == 6000);
  // The same observation twice: the second answer comes from the memo, and a flag that
  // disagrees with it is refused as before, the agent unchanged.
  std::vector<std::int32_t> obs = memo_lowest(model);
  obs[static_cast<std::size_t>(memo_slots_named(model, {"x"})[0])] = 0;
  agent.observe(obs, false);
  const std::uint64_t steps = agent.steps();
  CHECK_THROWS_WITH(agent.observe(obs, true),
                    Catch::Contains("'terminates when' condition is false"));
  obs[static_cast<std::size_t>(memo_slots_named(model, {"x"})[0])] = -2;
  CHECK_THROWS_WITH(agent.observe(obs, false), Catch::Contains("condition is true"));
  CHECK(agent.steps() == steps);
  agent.observe(obs, true);
  CHECK(agent.steps() == steps + 1);
}
