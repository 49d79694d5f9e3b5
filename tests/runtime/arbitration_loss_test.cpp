// The measures of where arbitration fails, on hand-computed rows: the arbitration loss under
// each arbiter's choice, relevance, who decides, penalties and reward surprises.
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include <rewardc/arbiter.hpp>
#include <rewardc/arbitration_loss.hpp>
#include <rewardc/rng.hpp>

using namespace rewardc;

namespace {

// The arbiter's greedy choice over `rows` (these examples have no ties).
std::int32_t choice(ArbiterKind kind, std::span<const float* const> rows, std::size_t actions) {
  std::vector<double> scores(actions);
  arbiter_scores(kind, rows, scores);
  Rng unused(0);
  return argmax_random_tie(scores, unused);
}

}  // namespace

TEST_CASE("arbitration loss: what each arbiter's choice costs the modules") {
  // Two modules, three actions. Sums: 4, 6.5, 3. Maxima per action: 4, 3.5, 3. Worst losses
  // per action: max(0, 3) = 3, max(0.5, 0) = 0.5, max(4, 0) = 4.
  const std::array<float, 3> q1{4.0f, 3.5f, 0.0f};
  const std::array<float, 3> q2{0.0f, 3.0f, 3.0f};
  const std::array<const float*, 2> rows{q1.data(), q2.data()};
  const std::array<ModuleScale, 2> scales{{{0.8, 8.0}, {0.4, 4.0}}};

  SECTION("greatest mass takes action 1: module 1 gives up 0.5 of its 8, module 2 nothing") {
    REQUIRE(choice(ArbiterKind::greatest_mass, rows, 3) == 1);
    const ArbitrationLoss loss = arbitration_loss(rows, scales, 3, 1, 0.0);
    CHECK(loss.value == 0.5);  // sum_i max_a Q_i - max_a sum_i Q_i = 7 - 6.5
    CHECK(loss.relative == 0.0625);
    CHECK(loss.worst == 0.0625);
    CHECK(loss.relevant == 2);
  }
  SECTION("nearest neighbor takes action 0: its decider loses nothing, module 2 all 3") {
    REQUIRE(choice(ArbiterKind::nearest_neighbor, rows, 3) == 0);
    const ArbitrationLoss loss = arbitration_loss(rows, scales, 3, 0, 0.0);
    CHECK(loss.value == 3.0);
    CHECK(loss.relative == 0.75);
    CHECK(loss.worst == 0.75);
  }
  SECTION("minimum worst loss takes action 1, whose worst single loss is least") {
    REQUIRE(choice(ArbiterKind::min_worst_loss, rows, 3) == 1);
    CHECK(arbitration_loss(rows, scales, 3, 1, 0.0).value == 0.5);
  }
  SECTION("action 2: both lose, the worst is module 1's 4 of 8") {
    const ArbitrationLoss loss = arbitration_loss(rows, scales, 3, 2, 0.0);
    CHECK(loss.value == 4.0);
    CHECK(loss.relative == 0.5);
    CHECK(loss.worst == 0.5);
  }
  SECTION("no voting module, no loss") {
    const ArbitrationLoss loss = arbitration_loss({}, {}, 3, 0, 0.0);
    CHECK(loss.value == 0.0);
    CHECK(loss.relevant == 0);
  }
}

TEST_CASE(
    "arbitration loss: under greatest mass it is sum max - max sum, the least of any action") {
  Rng rng(3);
  for (int trial = 0; trial < 200; ++trial) {
    // Small integers, exact in float and in every sum, so the identity holds exactly.
    constexpr std::size_t modules = 4, actions = 5;
    std::array<std::array<float, actions>, modules> q{};
    std::array<const float*, modules> rows{};
    std::array<ModuleScale, modules> scales{};
    for (std::size_t i = 0; i < modules; ++i) {
      for (float& v : q[i]) {
        v = float(std::int64_t(rng.below(41)) - 20);
      }
      rows[i] = q[i].data();
      scales[i] = {2.0, 20.0};
    }
    std::vector<double> sums(actions);
    arbiter_scores(ArbiterKind::greatest_mass, rows, sums);
    double sum_of_maxima = 0;
    for (const auto& row : q) {
      sum_of_maxima += double(*std::max_element(row.begin(), row.end()));
    }
    const double max_of_sums = *std::max_element(sums.begin(), sums.end());
    const std::int32_t chosen = choice(ArbiterKind::greatest_mass, rows, actions);
    const double loss = arbitration_loss(rows, scales, actions, chosen, 0.0).value;
    CHECK(loss == sum_of_maxima - max_of_sums);
    for (std::int32_t a = 0; a < std::int32_t(actions); ++a) {
      CHECK(loss <= arbitration_loss(rows, scales, actions, a, 0.0).value);
    }
  }
}

TEST_CASE("relevance: a module whose values are all small against its scale takes no part") {
  const std::array<float, 3> strong{4.0f, 3.5f, 0.0f};
  const std::array<float, 3> faint{0.25f, -0.5f, 0.125f};  // largest magnitude 0.5
  const std::array<const float*, 2> rows{strong.data(), faint.data()};
  const std::array<ModuleScale, 2> scales{{{0.8, 8.0}, {1.0, 10.0}}};
  CHECK(is_relevant(faint.data(), 3, 10.0, 0.05));  // 0.5 reaches 0.05 x 10
  CHECK_FALSE(is_relevant(faint.data(), 3, 10.0, 0.06));
  CHECK(is_relevant(faint.data(), 3, 10.0, 0.0));

  // Action 1: the faint module would give up 0.25 - (-0.5) = 0.75 of its 10.
  const ArbitrationLoss with = arbitration_loss(rows, scales, 3, 1, 0.05);
  CHECK(with.relevant == 2);
  CHECK(with.value == 0.5 + 0.75);
  CHECK(with.relative == Approx(0.0625 + 0.075));
  CHECK(with.worst == Approx(0.075));
  const ArbitrationLoss without = arbitration_loss(rows, scales, 3, 1, 0.1);
  CHECK(without.relevant == 1);
  CHECK(without.value == 0.5);
  CHECK(without.relative == 0.0625);

  // A module whose reward is always 0 has scale 0 and never takes part, whatever its values.
  const std::array<ModuleScale, 2> silent{{{0.8, 8.0}, {0.0, 0.0}}};
  CHECK_FALSE(is_relevant(faint.data(), 3, 0.0, 0.0));
  CHECK(arbitration_loss(rows, silent, 3, 1, 0.0).relevant == 1);
}

TEST_CASE("who decides, and whether the deciders foresaw a penalty") {
  // SID in miniature: the road module (pays up to 1) wants action 0, which the obstacle module
  // (pays down to -10) values at -10.
  const std::array<float, 2> road{9.0f, 8.0f};
  const std::array<float, 2> obstacle{-10.0f, -0.5f};
  const std::array<const float*, 2> rows{road.data(), obstacle.data()};
  const std::array<ModuleScale, 2> scales{{{1.0, 10.0}, {10.0, 100.0}}};
  // Under nearest neighbor only the road module decides action 0, and it sees 9 there.
  CHECK_FALSE(deciders_foresee_penalty(ArbiterKind::nearest_neighbor, rows, scales, 0, 0.1));
  // Under the others every module decides: the obstacle module's -10 < -0.1 x 10.
  CHECK(deciders_foresee_penalty(ArbiterKind::greatest_mass, rows, scales, 0, 0.1));
  CHECK(deciders_foresee_penalty(ArbiterKind::min_worst_loss, rows, scales, 0, 0.1));
  // "Low" is strict, and relative to the module's own reward scale.
  CHECK_FALSE(deciders_foresee_penalty(ArbiterKind::greatest_mass, rows, scales, 0, 1.0));
  CHECK(deciders_foresee_penalty(ArbiterKind::greatest_mass, rows, scales, 0, 0.99));
  // A module that pays nothing foresees nothing.
  const std::array<ModuleScale, 2> silent{{{1.0, 10.0}, {0.0, 0.0}}};
  CHECK_FALSE(deciders_foresee_penalty(ArbiterKind::greatest_mass, rows, silent, 0, 0.1));

  // Tied at the top under nearest neighbor, both modules decide: one foreseeing is enough.
  const std::array<float, 2> a{-3.0f, -4.0f};
  const std::array<float, 2> b{-3.0f, -5.0f};
  const std::array<const float*, 2> tied{a.data(), b.data()};
  const std::array<ModuleScale, 2> tied_scales{{{100.0, 1000.0}, {10.0, 100.0}}};
  CHECK(deciders_foresee_penalty(ArbiterKind::nearest_neighbor, tied, tied_scales, 0, 0.1));
  const std::array<ModuleScale, 2> neither{{{100.0, 1000.0}, {100.0, 1000.0}}};
  CHECK_FALSE(deciders_foresee_penalty(ArbiterKind::nearest_neighbor, tied, neither, 0, 0.1));
}

TEST_CASE("penalties and reward surprises against the spec reward's scale") {
  // A spec reward in [-30, 21]: scale 30, so at threshold 0.1 a penalty is below -3.
  CHECK_FALSE(is_penalty(-3.0, 30.0, 0.1));
  CHECK(is_penalty(-3.5, 30.0, 0.1));
  CHECK_FALSE(is_penalty(5.0, 30.0, 0.1));
  CHECK(is_reward_surprise(-9.0, 30.0, 0.1, false));
  CHECK_FALSE(is_reward_surprise(-9.0, 30.0, 0.1, true));
  CHECK_FALSE(is_reward_surprise(-2.0, 30.0, 0.1, false));
  // Threshold 0: any negative reward is a penalty; scale 0: no reward is.
  CHECK(is_penalty(-1e-9, 30.0, 0.0));
  CHECK_FALSE(is_penalty(0.0, 30.0, 0.0));
  CHECK_FALSE(is_penalty(0.0, 0.0, 0.5));
}
