// Differential tests: for the examples and the random specs, the generated reward and module
// rewards equal the evaluator's and the dynamic module set's bit for bit, on every state of a
// small spec and on 10^4 random states of a large one, and the modules sum to the reward; each
// module's reward range is the analysis's.
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <catch2/catch.hpp>

#include "tests/support/files.hpp"

#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "tests/differential/agents.hpp"
#include "tests/support/analysis.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::differential_agents;
using rewardc::testing::DifferentialAgent;
using rewardc::testing::read_file;
using rewardc::testing::require_analysis;

namespace {

constexpr std::int64_t enumerated_states = std::int64_t{1} << 16;
constexpr int sampled_states = 10'000;
// The three examples, then the fixed family specs (write_specs.cpp).
constexpr std::size_t example_count = 5;

// Bit for bit, except that any NaN equals any NaN (payloads are not part of the contract).
bool same(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b));
}

std::string describe(const Model& model, const std::vector<std::int32_t>& obs,
                     std::int32_t action) {
  std::string text;
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    text += fmt::format("{}={} ", model.slots[s].name,
                        model.format_value(static_cast<SlotId>(s), obs[s]));
  }
  return text + "action=" + model.actions[static_cast<std::size_t>(action)].name;
}

// Counts disagreements and keeps the first one, for the failure message.
struct Mismatches {
  std::int64_t count = 0;
  std::string first;
  void add(const std::string& what) {
    if (count++ == 0) {
      first = what;
    }
  }
};

struct Outcome {
  std::int64_t points = 0;
  bool sampled = false;
  Mismatches bits;  // generated != evaluator (reward or a module)
  Mismatches sums;  // the modules do not sum to the reward
};

Outcome compare(const DifferentialAgent& agent, const Model& model, const Decomposition& d) {
  Evaluator evaluator(model);
  TermEvaluator terms(model, d.terms, d.pin_values);
  DynamicModules dynamic(model, d);
  // Module k of the header is Decomposition::modules[k], and the dynamic set's groups expand to
  // the same order.
  struct Member {
    std::int32_t group;
    std::int64_t index;
  };
  std::vector<Member> members;
  for (std::int32_t g = 0; g < dynamic.group_count(); ++g) {
    for (std::int64_t i = 0; i < dynamic.family_size(g); ++i) {
      REQUIRE(dynamic.module_index(g, i) == static_cast<std::int32_t>(members.size()));
      members.push_back({g, i});
    }
  }
  REQUIRE(members.size() == d.modules.size());

  Outcome outcome;
  std::vector<std::int32_t> obs(model.slots.size());
  auto check = [&](std::int32_t action) {
    ++outcome.points;
    double expected = evaluator.reward(obs, action);
    double got = agent.reward(obs.data(), action);
    if (!same(got, expected)) {
      outcome.bits.add(fmt::format("reward {:.17g}, evaluator {:.17g} at {}", got, expected,
                                   describe(model, obs, action)));
    }
    double total = d.constant_offset;
    double magnitude = std::fabs(expected) + std::fabs(d.constant_offset);
    for (std::size_t k = 0; k < d.modules.size(); ++k) {
      double reference = terms.module_at(d.modules[k], obs, action);
      double generated = agent.module_reward(static_cast<int>(k), obs.data(), action);
      double interpreted = dynamic.reward(members[k].group, members[k].index, obs, action);
      if (!same(generated, reference) || !same(interpreted, reference)) {
        outcome.bits.add(fmt::format(
            "module {} ({}): generated {:.17g}, dynamic {:.17g}, term evaluator {:.17g} at {}", k,
            d.modules[k].name, generated, interpreted, reference, describe(model, obs, action)));
      }
      total += reference;
      magnitude += std::fabs(reference);
    }
    bool sums = (std::isnan(total) && std::isnan(expected)) ||
                total == Approx(expected).margin(1e-9 * magnitude);
    if (!sums) {
      outcome.sums.add(fmt::format("modules sum to {:.17g}, reward {:.17g} at {}", total, expected,
                                   describe(model, obs, action)));
    }
  };

  std::int64_t states = 1;
  for (const Slot& slot : model.slots) {
    states = states > enumerated_states ? states : states * slot.domain.size();
  }
  const auto actions = static_cast<std::int32_t>(model.actions.size());
  if (states <= enumerated_states) {
    for (std::int64_t p = 0; p < states; ++p) {
      std::int64_t rest = p;
      for (std::size_t s = model.slots.size(); s-- > 0;) {
        const Domain& domain = model.slots[s].domain;
        obs[s] = domain.low + static_cast<std::int32_t>(rest % domain.size());
        rest /= domain.size();
      }
      for (std::int32_t a = 0; a < actions; ++a) {
        check(a);
      }
    }
    return outcome;
  }
  outcome.sampled = true;
  SplitMix64 rng(0xd1ff + static_cast<std::uint64_t>(model.slots.size()));
  for (int n = 0; n < sampled_states; ++n) {
    for (std::size_t s = 0; s < model.slots.size(); ++s) {
      const Domain& domain = model.slots[s].domain;
      obs[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
    }
    check(static_cast<std::int32_t>(rng.below(actions)));
  }
  return outcome;
}

void check_agent(const DifferentialAgent& agent) {
  INFO("spec " << agent.spec);
  auto r = require_analysis(read_file(agent.spec));
  const Decomposition& d = *r.decomposition;
  REQUIRE(agent.module_count == static_cast<std::int32_t>(d.modules.size()));
  REQUIRE(agent.slot_count == static_cast<std::int32_t>(r.model.slots.size()));
  REQUIRE(agent.action_count == static_cast<std::int32_t>(r.model.actions.size()));
  Outcome outcome = compare(agent, r.model, d);
  INFO((outcome.sampled ? "sampled " : "enumerated ") << outcome.points << " points");
  INFO(outcome.bits.first);
  CHECK(outcome.bits.count == 0);
  INFO(outcome.sums.first);
  CHECK(outcome.sums.count == 0);
  CHECK(outcome.points >= (outcome.sampled ? sampled_states : 1));
  // The ranges the arbitration statistics scale by: the header's are the analysis's, which
  // the dynamic module set gives.
  Mismatches ranges;
  for (std::size_t k = 0; k < d.modules.size(); ++k) {
    const rewardc::RewardRange range = agent.module_reward_range(static_cast<int>(k));
    if (!same(range.low, d.modules[k].reward_low) || !same(range.high, d.modules[k].reward_high)) {
      ranges.add(
          fmt::format("module {} ({}): generated {:.17g} .. {:.17g}, analysis {:.17g} .. "
                      "{:.17g}",
                      k, d.modules[k].name, range.low, range.high, d.modules[k].reward_low,
                      d.modules[k].reward_high));
    }
  }
  INFO(ranges.first);
  CHECK(ranges.count == 0);
}

// Random specs [n * count / parts, (n + 1) * count / parts): a few ctest entries instead of
// one long one, so that they run in parallel and each stays far from the timeout.
void check_part(std::size_t n, std::size_t parts) {
  auto agents = differential_agents().subspan(example_count);
  for (std::size_t k = n * agents.size() / parts; k < (n + 1) * agents.size() / parts; ++k) {
    check_agent(agents[k]);
  }
}

}  // namespace

TEST_CASE("the table holds the examples and every random spec", "[differential]") {
  auto agents = differential_agents();
  REQUIRE(agents.size() == example_count + REWARDC_DIFFERENTIAL_COUNT);
  // The whole sweep is at least 100 specs; the sanitizer pass runs a declared sample of it.
  CHECK(REWARDC_DIFFERENTIAL_COUNT >= (REWARDC_DIFFERENTIAL_SAMPLE ? 20 : 100));
  CHECK(std::string(agents[0].spec).ends_with("examples/gridworld.rwd"));
  CHECK(std::string(agents[3].spec).ends_with("family_weighted.rwd"));
  CHECK(std::string(agents[example_count].spec).ends_with("spec_0.rwd"));
}

TEST_CASE("the examples and the family specs", "[differential]") {
  for (std::size_t k = 0; k < example_count; ++k) {
    check_agent(differential_agents()[k]);
  }
}

TEST_CASE("random specs part 1 of 4", "[differential]") {
  check_part(0, 4);
}
TEST_CASE("random specs part 2 of 4", "[differential]") {
  check_part(1, 4);
}
TEST_CASE("random specs part 3 of 4", "[differential]") {
  check_part(2, 4);
}
TEST_CASE("random specs part 4 of 4", "[differential]") {
  check_part(3, 4);
}
