// The compiled evaluation (evaluator_program.hpp) against the recursive tree interpreter it
// replaced, kept here as the reference: every node of every example spec and of the spec
// generator's specs, on random observations, previous observations, actions and binder
// values, must give the same double bit for bit, leave the binders as the tree leaves them,
// and agree with the bounded evaluation the proofs use.
#include <bit>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <rewardc/rng.hpp>

#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/model/evaluator.hpp"
#include "tests/support/analysis.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/sample.hpp"
#include "tests/support/spec_generator.hpp"

using rewardc::analyzer::Binder;
using rewardc::analyzer::Bounded;
using rewardc::analyzer::ConstArray;
using rewardc::analyzer::Dimension;
using rewardc::analyzer::Evaluator;
using rewardc::analyzer::ExprId;
using rewardc::analyzer::Model;
using rewardc::analyzer::no_expr;
using rewardc::analyzer::Node;
using rewardc::analyzer::Op;
using rewardc::analyzer::Sensor;
using rewardc::analyzer::Term;
using rewardc::analyzer::TermEvaluator;

namespace {

// The recursive evaluator as it was before the compiled one, verbatim but for its state
// living here.
struct Reference {
  const Model& model;
  std::vector<std::int32_t> binders;
  std::span<const std::int32_t> observation;
  std::span<const std::int32_t> previous;
  std::int32_t action = 0;

  double eval(ExprId expr) {
    const Node& n = model.node(expr);
    auto operand = [&](std::size_t i) { return eval(n.operands[i]); };
    switch (n.op) {
      case Op::constant:
        return n.value;
      case Op::slot:
        return observation[static_cast<std::size_t>(n.index)];
      case Op::indexed_slot: {
        const Sensor& sensor = model.sensors[static_cast<std::size_t>(n.index)];
        std::int64_t offset = 0;
        for (std::size_t d = 0; d < n.operands.size(); ++d) {
          const Dimension& dim = sensor.dimensions[d];
          auto index = static_cast<std::int64_t>(operand(d));
          offset = offset * dim.size() + (index - dim.low);
        }
        return observation[static_cast<std::size_t>(sensor.first_slot + offset)];
      }
      case Op::binder:
        return binders[static_cast<std::size_t>(n.index)];
      case Op::action:
        return action;
      case Op::negate:
        return -operand(0);
      case Op::logical_not:
        return operand(0) != 0 ? 0.0 : 1.0;
      case Op::add:
        return operand(0) + operand(1);
      case Op::subtract:
        return operand(0) - operand(1);
      case Op::multiply:
        return operand(0) * operand(1);
      case Op::divide:
        return operand(0) / operand(1);
      case Op::equal:
        return operand(0) == operand(1) ? 1.0 : 0.0;
      case Op::not_equal:
        return operand(0) != operand(1) ? 1.0 : 0.0;
      case Op::less:
        return operand(0) < operand(1) ? 1.0 : 0.0;
      case Op::less_equal:
        return operand(0) <= operand(1) ? 1.0 : 0.0;
      case Op::greater:
        return operand(0) > operand(1) ? 1.0 : 0.0;
      case Op::greater_equal:
        return operand(0) >= operand(1) ? 1.0 : 0.0;
      case Op::logical_and:
        return operand(0) != 0 && operand(1) != 0 ? 1.0 : 0.0;
      case Op::logical_or:
        return operand(0) != 0 || operand(1) != 0 ? 1.0 : 0.0;
      case Op::select:
        return operand(0) != 0 ? operand(1) : operand(2);
      case Op::min: {
        double result = operand(0);
        for (std::size_t i = 1; i < n.operands.size(); ++i) {
          double v = operand(i);
          result = v < result ? v : result;
        }
        return result;
      }
      case Op::max: {
        double result = operand(0);
        for (std::size_t i = 1; i < n.operands.size(); ++i) {
          double v = operand(i);
          result = v > result ? v : result;
        }
        return result;
      }
      case Op::abs:
        return std::fabs(operand(0));
      case Op::sum: {
        const Binder& binder = model.binders[static_cast<std::size_t>(n.index)];
        std::int32_t& value = binders[static_cast<std::size_t>(n.index)];
        if (binder.low > binder.high) {
          return 0.0;
        }
        value = binder.low;
        double total = operand(0);
        for (std::int32_t v = binder.low + 1; v <= binder.high; ++v) {
          value = v;
          total += operand(0);
        }
        return total;
      }
      case Op::all:
      case Op::any: {
        const Binder& binder = model.binders[static_cast<std::size_t>(n.index)];
        std::int32_t& value = binders[static_cast<std::size_t>(n.index)];
        const bool deciding = n.op == Op::any;
        for (std::int32_t v = binder.low; v <= binder.high; ++v) {
          value = v;
          if ((operand(0) != 0) == deciding) {
            return deciding ? 1.0 : 0.0;
          }
        }
        return deciding ? 0.0 : 1.0;
      }
      case Op::previous: {
        const std::span<const std::int32_t> reached = observation;
        observation = previous;
        const double value = operand(0);
        observation = reached;
        return value;
      }
      case Op::element: {
        const ConstArray& array = model.const_arrays[static_cast<std::size_t>(n.index)];
        return array.values[static_cast<std::size_t>(operand(0))];
      }
    }
    return 0.0;
  }
};

std::int32_t draw(rewardc::Rng& rng, std::int32_t low, std::int32_t high) {
  const auto size = static_cast<std::uint64_t>(std::int64_t{high} - low + 1);
  return static_cast<std::int32_t>(low + static_cast<std::int64_t>(rng.next() % size));
}

std::vector<std::int32_t> random_observation(const Model& model, rewardc::Rng& rng) {
  std::vector<std::int32_t> observation;
  for (const auto& slot : model.slots) {
    observation.push_back(draw(rng, slot.domain.low, slot.domain.high));
  }
  return observation;
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

// Every node of the model evaluated both ways, one Evaluator for all (its programs compiled
// once and rerun), on `rounds` random transitions; and the reward and the terms through
// TermEvaluator. Counts the comparisons, so that a spec with nothing to compare shows.
std::int64_t compare_all(const Model& model, const std::vector<Term>* terms,
                         const std::vector<std::int32_t>* pins, std::uint64_t seed, int rounds) {
  rewardc::Rng rng(seed);
  Evaluator evaluator(model);
  std::optional<TermEvaluator> term_evaluator;
  if (terms != nullptr) {
    term_evaluator.emplace(model, *terms, *pins);
  }
  const auto action_count = static_cast<std::int32_t>(model.actions.size());
  std::int64_t compared = 0;
  for (int round = 0; round < rounds; ++round) {
    const std::vector<std::int32_t> observation = random_observation(model, rng);
    const std::vector<std::int32_t> before = random_observation(model, rng);
    // An episode's first step has no previous observation: prev reads the one reached.
    const bool first = rng.next() % 4 == 0;
    const std::span<const std::int32_t> previous =
        first ? std::span<const std::int32_t>{} : std::span<const std::int32_t>{before};
    const std::int32_t action = action_count == 0 ? 0 : draw(rng, 0, action_count - 1);
    Reference reference{model, std::vector<std::int32_t>(model.binders.size()), observation,
                        first ? std::span<const std::int32_t>{observation} : previous, action};
    for (ExprId e = 0; e < static_cast<ExprId>(model.nodes.size()); ++e) {
      // Binders at values in their ranges, where every index is proved in range.
      for (std::size_t b = 0; b < model.binders.size(); ++b) {
        const Binder& binder = model.binders[b];
        const std::int32_t value =
            binder.low <= binder.high ? draw(rng, binder.low, binder.high) : binder.low;
        reference.binders[b] = value;
        evaluator.set_binder(static_cast<std::int32_t>(b), value);
      }
      const double expected = reference.eval(e);
      const double fast = evaluator.evaluate(e, observation, action, previous);
      INFO("node " << e << " op " << int(model.node(e).op) << " round " << round);
      REQUIRE(same_bits(fast, expected));
      // The loops leave their binders where the tree leaves them.
      for (std::size_t b = 0; b < model.binders.size(); ++b) {
        REQUIRE(evaluator.binder(static_cast<std::int32_t>(b)) == reference.binders[b]);
      }
      ++compared;
    }
    if (model.reward != no_expr) {
      const double reward = evaluator.reward(observation, action, previous);
      const Bounded bounded = evaluator.reward_bounded(observation, action, previous);
      REQUIRE(same_bits(reward, bounded.value));
      ++compared;
    }
    if (term_evaluator) {
      for (std::size_t t = 0; t < terms->size(); ++t) {
        const auto id = static_cast<std::int32_t>(t);
        const double value = term_evaluator->term(id, observation, action, previous);
        const Bounded bounded = term_evaluator->term_bounded(id, observation, action, previous);
        INFO("term " << t);
        REQUIRE(same_bits(value, bounded.value));
        ++compared;
      }
    }
  }
  return compared;
}

}  // namespace

TEST_CASE("compiled evaluation equals the tree's bit for bit on every example spec",
          "[evaluator]") {
  int specs = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(rewardc::testing::source_path("examples"))) {
    if (entry.path().extension() != ".rwd") {
      continue;
    }
    INFO(entry.path().string());
    auto analysis = rewardc::testing::run_analysis(rewardc::testing::read_file(entry.path()));
    const auto& d = analysis.decomposition;
    CHECK(compare_all(analysis.model, d ? &d->terms : nullptr, d ? &d->pin_values : nullptr,
                      static_cast<std::uint64_t>(specs) + 1, 200) > 0);
    ++specs;
  }
  CHECK(specs >= 10);
}

TEST_CASE("compiled evaluation equals the tree's bit for bit on generated specs",
          "[evaluator][generator]") {
  const auto specs = static_cast<std::uint64_t>(rewardc::testing::sample_count(150));
  for (std::uint64_t seed = 0; seed < specs; ++seed) {
    const std::string text = rewardc::testing::generate_spec(seed, "t" + std::to_string(seed));
    INFO("seed " << seed << "\n" << text);
    auto analysis = rewardc::testing::run_analysis(text);
    const auto& d = analysis.decomposition;
    CHECK(compare_all(analysis.model, d ? &d->terms : nullptr, d ? &d->pin_values : nullptr,
                      seed + 1000, 40) > 0);
  }
}

TEST_CASE("compiled evaluation: any and all stop at the first deciding value", "[evaluator]") {
  // The binder is left at the value that decided, as the tree leaves it; an undecided loop
  // leaves it at the last.
  auto analysis = rewardc::testing::require_analysis(
      "task t;\nsensor x : 0 .. 3;\naction go;\n"
      "reward = (if any(i : 0 .. 3) (i == x) then 10 else 0) + (if all(j : 0 .. 3) (j <= x) then "
      "100 "
      "else 0) + (if x > 1 and x < 3 then 1000 else 0);\n");
  const Model& model = analysis.model;
  REQUIRE(model.binders.size() == 2);
  Evaluator evaluator(model);
  for (std::int32_t x = 0; x <= 3; ++x) {
    const std::vector<std::int32_t> observation{x};
    INFO("x = " << x);
    CHECK(evaluator.reward(observation, 0) == 10 + (x == 3 ? 100 : 0) + (x == 2 ? 1000 : 0));
    CHECK(evaluator.binder(0) == x);
    // all(j) j <= x fails first at j = x + 1.
    CHECK(evaluator.binder(1) == std::min(x + 1, 3));
    CHECK(same_bits(evaluator.reward(observation, 0),
                    evaluator.reward_bounded(observation, 0).value));
  }
}

TEST_CASE("compiled evaluation: a shared let is computed once per run, loops read it back",
          "[evaluator]") {
  // a10 is x * 2^10 through a DAG of 11 nodes; the tree's code would take 2^11 instructions
  // for each of its four places (the loop's body is compiled twice), which the memo makes one
  // computation and three reads. (Deeper, the tree's own evaluation, which the analysis and
  // reward_bounded run, costs more than this test should.)
  std::string text = "task t;\nsensor x : 0 .. 3;\nsensor y : 0 .. 3;\naction go;\nlet a0 = x;\n";
  for (int k = 1; k <= 10; ++k) {
    text += "let a" + std::to_string(k) + " = a" + std::to_string(k - 1) + " + a" +
            std::to_string(k - 1) + ";\n";
  }
  // The loop's body reads a10 on each of its 20 values, and prev(a10) reads the observation
  // before: the same let under prev is a value of its own.
  text += "reward = sum(i : 0 .. 19) (a10 + i * y) + 3 * prev(a10) - a10;\n";
  auto analysis = rewardc::testing::require_analysis(text);
  Evaluator evaluator(analysis.model);
  for (std::int32_t x = 0; x <= 3; ++x) {
    for (std::int32_t y = 0; y <= 3; ++y) {
      for (std::int32_t before = 0; before <= 3; ++before) {
        const std::vector<std::int32_t> observation{x, y};
        const std::vector<std::int32_t> previous{before, 0};
        const double a10 = x * 1024.0;
        const double expected = 20 * a10 + y * (19.0 * 20 / 2) + 3 * before * 1024.0 - a10;
        INFO("x " << x << " y " << y << " previous x " << before);
        CHECK(evaluator.reward(observation, 0, previous) == expected);
        CHECK(same_bits(evaluator.reward(observation, 0, previous),
                        evaluator.reward_bounded(observation, 0, previous).value));
      }
    }
  }
  CHECK(evaluator.program().instructions() < 300);
}

TEST_CASE("compiled evaluation: a let first used where a branch may skip it", "[evaluator]") {
  // d's first uses are in a branch, in the skippable operand of `and`, and in a loop that may
  // stop early: each later use computes it where no earlier one has.
  auto analysis = rewardc::testing::require_analysis(
      "task t;\nsensor x : 0 .. 3;\nsensor y : 0 .. 3;\naction go;\n"
      "let d = x * y + x - y / 2;\n"
      "reward = (if y > 1 then d else 0) + (if x > 1 and d > 2 then d else -d) + (if any(i : 0 .. "
      "3) (i == x and d + i > 3) then d else 1) + (if y == 0 or d > 1 then 5 else d);\n");
  const Model& model = analysis.model;
  Evaluator evaluator(model);
  for (std::int32_t x = 0; x <= 3; ++x) {
    for (std::int32_t y = 0; y <= 3; ++y) {
      const std::vector<std::int32_t> observation{x, y};
      const double d = x * y + x - y / 2.0;
      bool any = false;
      for (int i = 0; i <= 3; ++i) {
        any = any || (i == x && d + i > 3);
      }
      const double expected =
          (y > 1 ? d : 0) + (x > 1 && d > 2 ? d : -d) + (any ? d : 1) + (y == 0 || d > 1 ? 5 : d);
      INFO("x " << x << " y " << y);
      CHECK(same_bits(evaluator.reward(observation, 0), expected));
      CHECK(same_bits(evaluator.reward(observation, 0),
                      evaluator.reward_bounded(observation, 0).value));
    }
  }
}

TEST_CASE("compiled evaluation: became of a slot, an element and an expression, every transition",
          "[evaluator]") {
  // became(b) of a scalar bool, of an array element indexed by a binder (its index range
  // starting below 0) and by a constant, of a 2-D element and of a comparison: the first two
  // forms are one instruction each, the others `b and not prev(b)` as written. All against the
  // tree, on every pair of observations.
  auto analysis = rewardc::testing::require_analysis(
      "task t;\nsensor s : bool;\nsensor v[i : -1 .. 1] : bool;\nsensor g[2][2] : bool;\n"
      "sensor n : 0 .. 2;\naction go;\n"
      "reward = 3 * became(s) + sum(i : -1 .. 1) (i + 2) * became(v[i]) + 10 * became(v[0]) + "
      "sum(j : 0 .. 1) became(g[j][1 - j]) + 100 * became(n > 1) + sum(k : 0 .. 0) "
      "became(v[k]);\n");
  const Model& model = analysis.model;
  REQUIRE(model.slots.size() == 9);
  Evaluator evaluator(model);
  auto observation = [](std::uint32_t bits) {
    std::vector<std::int32_t> o(9);
    for (std::size_t k = 0; k < 8; ++k) {
      o[k] = static_cast<std::int32_t>((bits % 256) >> k & 1);
    }
    o[8] = static_cast<std::int32_t>(bits / 256);
    return o;
  };
  std::int64_t compared = 0;
  for (std::uint32_t now = 0; now < 256 * 3; ++now) {
    for (std::uint32_t before = 0; before < 256 * 3; before += 7) {
      const std::vector<std::int32_t> o = observation(now);
      const std::vector<std::int32_t> p = observation(before);
      const double fast = evaluator.reward(o, 0, p);
      INFO("now " << now << " before " << before);
      REQUIRE(same_bits(fast, evaluator.reward_bounded(o, 0, p).value));
      ++compared;
    }
  }
  CHECK(compared == 768 * 110);
  // An episode's first step reads the observation itself as the one before: nothing became.
  CHECK(same_bits(evaluator.reward(std::vector<std::int32_t>(9, 1), 0), 0.0));
}

TEST_CASE("compiled evaluation: a sum of became over a binder is one instruction, the same sum",
          "[evaluator]") {
  // The latched rewards' form, over a sensor whose range starts below 0, over part of it and
  // over one element, beside a sum whose body is not a became alone (not fused): every
  // transition of 6 flags, against the tree and by hand, and where each loop leaves its binder.
  auto analysis = rewardc::testing::require_analysis(
      "task t;\nsensor v[i : -2 .. 3] : bool;\naction go;\n"
      "reward = sum(i : -2 .. 3) became(v[i]) + 10 * sum(j : 0 .. 2) became(v[j]) + "
      "100 * sum(k : 1 .. 1) became(v[k]) + 1000 * sum(m : -1 .. 0) (became(v[m]) * 2);\n");
  const Model& model = analysis.model;
  REQUIRE(model.slots.size() == 6);
  Evaluator evaluator(model);
  auto flags = [](std::uint32_t bits) {
    std::vector<std::int32_t> o(6);
    for (std::size_t k = 0; k < 6; ++k) {
      o[k] = static_cast<std::int32_t>(bits >> k & 1);
    }
    return o;
  };
  for (std::uint32_t now = 0; now < 64; ++now) {
    for (std::uint32_t before = 0; before < 64; ++before) {
      const std::vector<std::int32_t> o = flags(now);
      const std::vector<std::int32_t> p = flags(before);
      double expected = 0;
      for (std::size_t k = 0; k < 6; ++k) {
        const double b = o[k] != 0 && p[k] == 0 ? 1 : 0;
        expected += b + (k >= 2 && k <= 4 ? 10 * b : 0) + (k == 3 ? 100 * b : 0) +
                    (k == 1 || k == 2 ? 2000 * b : 0);
      }
      const double fast = evaluator.reward(o, 0, p);
      INFO("now " << now << " before " << before);
      REQUIRE(same_bits(fast, evaluator.reward_bounded(o, 0, p).value));
      REQUIRE(fast == expected);
    }
  }
  // Each loop leaves its binder at its last value, as the tree's does.
  for (const char* name : {"i", "j", "k", "m"}) {
    for (std::size_t b = 0; b < model.binders.size(); ++b) {
      if (model.binders[b].name == name) {
        CHECK(evaluator.binder(static_cast<std::int32_t>(b)) == model.binders[b].high);
      }
    }
  }
  // Three sums of one instruction each and one loop.
  CHECK(evaluator.program().instructions() < 25);  // 31 with the loops
}
