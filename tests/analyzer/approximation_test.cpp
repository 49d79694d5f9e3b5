// The approximate decomposition: the parts chosen, the least-squares fit, the residual and the
// residual pairs, each against values computed by hand (in the comments), and the splits that
// are refused or not applied.
#include <cmath>

#include <catch2/catch.hpp>

#include "tests/support/analysis.hpp"

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/spec_generator.hpp"

using namespace rewardc;
using namespace rewardc::analyzer;
using rewardc::testing::slot_named;

namespace {

Model model_of(const std::string& text) {
  grammar::SourceFile file("test.rwd", text);
  grammar::Diagnostics diagnostics;
  std::optional<ast::Spec> spec = grammar::parse(file, diagnostics);
  INFO(grammar::format_diagnostics(file, diagnostics));
  REQUIRE(spec);
  std::optional<Model> model = resolve(*spec, {}, diagnostics);
  INFO(grammar::format_diagnostics(file, diagnostics));
  REQUIRE(model);
  return std::move(*model);
}

Approximated approximate(const Model& model, const DecomposeOptions& options = {}) {
  grammar::Diagnostics diagnostics;
  std::optional<Approximated> result = decompose_approximately(model, options, diagnostics);
  REQUIRE(result);
  REQUIRE(!diagnostics.has_errors());
  return std::move(*result);
}

// Equation 6 over three goals: 1 once all three are reached.
const char* const all_three = R"(task all3;
sensor x : 0 .. 4;
sensor visited[3] : bool latched depends on x;
action left, right;
reward = if all(i : 0 .. 2) visited[i] then 1 else 0;
)";

}  // namespace

TEST_CASE("approximate: equation 6 over three goals, fitted by hand") {
  Model model = model_of(all_three);
  Approximated a = approximate(model);
  const Decomposition& d = a.decomposition;
  CHECK(d.approximation.enabled);
  REQUIRE(d.approximation.splits.size() == 1);
  const ApproximateSplit& split = d.approximation.splits[0];
  CHECK(split.applied);
  CHECK(split.rule == "one part per slot: every term reads 3 or more of the group's slots");
  CHECK(!split.sampled);
  CHECK(split.fitted_states == 8);
  // Uniform least squares of x0 x1 x2 by c + a (x0 + x1 + x2): a = E[R | xi = 1] - E[R | xi =
  // 0] = 1/4 - 0, c = E[R] - 3a/2 = 1/8 - 3/8 = -1/4.
  REQUIRE(split.parts.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(split.parts[k].slots ==
          std::vector<SlotId>{slot_named(model, "visited[" + std::to_string(k) + "]")});
    CHECK(split.parts[k].values == std::vector<double>{0.0, 0.25});
    CHECK(split.parts[k].low == 0);
    CHECK(split.parts[k].high == 0.25);
  }
  CHECK(split.constant == -0.25);
  CHECK(d.constant_offset == 0);  // the fit's constant is not the agent's to pay
  // With k goals reached the residual is [k = 3] - (-1/4 + k/4): 1/4 (one state), 0 (three),
  // -1/4 (three), 1/2 (one): not zero in 5 of 8, largest 1/2 where all three are reached, and
  // rms sqrt((1/16 + 3/16 + 1/4) / 8) = 1/4.
  const Residual& r = split.residual;
  CHECK(r.nonzero == 5);
  CHECK(r.nonzero_share == 5.0 / 8.0);
  CHECK(r.max_abs == Approx(0.5));
  CHECK(r.worst_value == Approx(0.5));
  CHECK(r.worst == std::vector<std::int32_t>{1, 1, 1});
  CHECK(r.rms == Approx(0.25));
  CHECK(r.common.empty());
  CHECK(r.where ==
        "not zero in 5 of the 8 states (62.5%); largest, +0.5, at visited[0] = true, visited[1] = "
        "true, visited[2] = true");
  // Every pair of goals sees a non-zero residual at each of its 4 assignments for some value
  // of the third: (0,0) with it 0, (0,1), (1,0) and (1,1) with it 1, 0 and 0.
  REQUIRE(split.pairs.size() == 3);
  for (const ResidualPair& p : split.pairs) {
    CHECK(p.region == std::vector<std::uint64_t>{0, 1, 2, 3});
    CHECK(p.max_abs == Approx(0.5));
  }
  CHECK(split.pairs[0].parts == std::array<std::int32_t, 2>{0, 1});
  CHECK(split.pairs[2].parts == std::array<std::int32_t, 2>{1, 2});
  // Each part is an achievement module over its goal and x (its dependency): 5 x 2 states
  // against the group's 5 x 8.
  REQUIRE(d.modules.size() == 3);
  for (std::size_t k = 0; k < 3; ++k) {
    const Module& m = d.modules[k];
    CHECK(m.split == SplitMethod::approximate);
    CHECK(m.achievement);
    CHECK(m.states == 10);
    CHECK(m.reward_high == 0.25);
    CHECK(split.parts[k].module == static_cast<std::int32_t>(k));
    REQUIRE(m.terms.size() == 1);
    CHECK(d.terms[static_cast<std::size_t>(m.terms[0])].fitted_split == 0);
    CHECK(d.terms[static_cast<std::size_t>(m.terms[0])].fitted_part ==
          static_cast<std::int32_t>(k));
  }
  CHECK(split.exact_states == 40);
  CHECK(split.split_states == 30);
  // The fitted modules compute their tables: the sum of the modules and the fit's constant is
  // the fit.
  TermEvaluator evaluator(a.model, d.terms, d.pin_values);
  std::vector<std::int32_t> observation = {2, 1, 0, 1};
  double sum = d.constant_offset + split.constant;
  for (const Module& m : d.modules) {
    sum += evaluator.module_at(m, observation, 0);
  }
  CHECK(sum == 0.25);                            // -1/4 + 2/4
  CHECK(evaluator.reward(observation, 0) == 0);  // the spec's reward is unchanged
  observation = {2, 1, 1, 1};
  CHECK(evaluator.reward(observation, 0) == 1);
}

TEST_CASE("approximate: a weighted fit, by hand") {
  // x0 x1 with weight 3 on (1, 1): minimizing c^2 + 2 (c + a)^2 + 3 (1 - c - 2a)^2 gives
  // a = -2c and c = -w / (1 + 3w) = -0.3, a = 0.6; the residual is 0.3, -0.3, -0.3, 0.1.
  Model model = model_of(R"(task w;
sensor x : 0 .. 1;
sensor v[2] : bool latched depends on x;
action a, b;
reward = if v[0] and v[1] then 1 else 0;
)");
  DecomposeOptions options;
  FitWeight weight;
  weight.assignment = {{slot_named(model, "v[0]"), 1}, {slot_named(model, "v[1]"), 1}};
  weight.weight = 3;
  weight.text = "3:v=true";
  options.fit_weights = {weight};
  Approximated a = approximate(model, options);
  const ApproximateSplit& split = a.decomposition.approximation.splits.at(0);
  CHECK(split.rule == "one part per slot: every term reads 2 or more of the group's slots");
  CHECK(split.parts.at(0).values.at(1) == Approx(0.6));
  CHECK(split.parts.at(1).values.at(1) == Approx(0.6));
  CHECK(split.constant == Approx(-0.3));
  CHECK(split.residual.max_abs == Approx(0.3));
  CHECK(split.residual.worst == std::vector<std::int32_t>{0, 0});
  // Weighted rms: sqrt((0.09 + 0.09 + 0.09 + 3 x 0.01) / 6) = sqrt(0.05).
  CHECK(split.residual.rms == Approx(std::sqrt(0.05)));
  CHECK(split.residual.nonzero == 4);
  CHECK(a.decomposition.approximation.weights.size() == 1);
  // Unweighted, the residual where both are true is 1/4 (c = -1/4, a = 1/2).
  Approximated plain = approximate(model);
  CHECK(plain.decomposition.approximation.splits.at(0).parts.at(0).values.at(1) == Approx(0.5));
}

TEST_CASE("approximate: a coupled term between two parts, by hand") {
  // road + obstacle + a coupling -5 [large and not road]. Parts by the terms that read one slot
  // each; uniform over the 6 states: road's table is 1 - E[coupling | road = false] = 1 + 5/3,
  // the obstacle's 0, -5, -10 + E[coupling | large] = -12.5, the constant -5/6 and the residual
  // at (not road, large) -5 + 5/3 + 5/2 - 5/6 = -5/3.
  Model model = model_of(R"(task coupled;
sensor road : bool depends on road;
sensor obst : {none, small, large} depends on obst;
action stay, go;
let on_road = if road then 1 else 0;
let obstacle = if obst == large then -10 elif obst == small then -5 else 0;
let crash = if obst == large and not road then -5 else 0;
reward = on_road + obstacle + crash;
)");
  Approximated a = approximate(model);
  const Decomposition& d = a.decomposition;
  const ApproximateSplit& split = d.approximation.splits.at(0);
  CHECK(split.applied);
  CHECK(split.rule ==
        "one part per component of the terms that read fewer than 2 of the group's slots; the 1 "
        "that read more couple the parts");
  REQUIRE(split.parts.size() == 2);
  CHECK(split.parts[0].values[1] == Approx(1 + 5.0 / 3.0));
  CHECK(split.parts[1].values == std::vector<double>{0.0, -5.0, -12.5});
  CHECK(split.constant == Approx(-5.0 / 6.0));
  CHECK(split.residual.max_abs == Approx(5.0 / 3.0));
  CHECK(split.residual.worst_value == Approx(-5.0 / 3.0));
  CHECK(split.residual.worst == std::vector<std::int32_t>{0, 2});
  CHECK(split.residual.nonzero == 6);
  // The parts' modules are named after the lets they stand for.
  REQUIRE(d.modules.size() == 2);
  CHECK(d.modules[0].name == "on_road");
  CHECK(d.modules[1].name == "obstacle");
  REQUIRE(split.pairs.size() == 1);
  CHECK(split.pairs[0].slots == std::vector<SlotId>{0, 1});
  CHECK(split.pairs[0].region.size() == 6);
}

TEST_CASE("approximate: a group the exact analysis splits has nothing to approximate") {
  // The coupling term is the constant 0, so the group is additive: the exact analysis splits
  // it, with proof, and the approximation proposes nothing.
  Model model = model_of(R"(task additive;
sensor a : bool latched depends on a;
sensor b : bool latched depends on b;
action go;
reward = (if a then 1 else 0) + (if b then 1 else 0) + (if a and b then 0 else 0);
)");
  Approximated a = approximate(model);
  CHECK(a.decomposition.approximation.enabled);
  CHECK(a.decomposition.approximation.splits.empty());
  CHECK(a.decomposition.modules.size() == 2);
}

TEST_CASE("approximate: a split that saves no states is not applied, and says why") {
  // light depends on light_dist, so a part over light alone still sees both, 12 states; the
  // part over light_dist fits to 0 (E[R | light_dist] = [light_dist = 0] E[g(light)] = 0) and
  // is no module: 12 states against the group's 12.
  Model model = model_of(R"(task light;
sensor light : {none, green, red} depends on light_dist;
sensor light_dist : 0 .. 3 depends on light_dist;
action stay, go;
reward = if light_dist != 0 then 0 elif light == green then 1 elif light == red then -1 else 0;
)");
  Approximated a = approximate(model);
  const ApproximateSplit& split = a.decomposition.approximation.splits.at(0);
  CHECK(!split.applied);
  CHECK(split.not_applied ==
        "it saves no states: its parts' modules have 12 states, the group's module 12");
  CHECK(split.split_states == 12);
  CHECK(split.parts.at(1).values == std::vector<double>{0, 0, 0, 0});
  CHECK(split.exact_states == 12);
  REQUIRE(a.decomposition.modules.size() == 1);
  CHECK(a.decomposition.modules[0].split != SplitMethod::approximate);
  for (const FittedPart& part : split.parts) {
    CHECK(part.module == -1);
  }
  // Its residual is still reported.
  CHECK(split.residual.max_abs > 0);
}

TEST_CASE("approximate: beyond the enumeration limit the fit samples, seeded") {
  // 21 bools: 2^21 assignments, more than the 2^20 enumerated. (sum v)^2 fitted additively:
  // under the uniform distribution each v's coefficient is 1 + 2 x 20 x 1/2 = 21.
  std::string text = R"(task big;
sensor x : 0 .. 1;
sensor v[21] : bool latched depends on x;
action go;
reward = (sum(i : 0 .. 20) v[i]) * (sum(j : 0 .. 20) v[j]);
)";
  Model model = model_of(text);
  DecomposeOptions options;
  options.seed = 7;
  Approximated a = approximate(model, options);
  const ApproximateSplit& split = a.decomposition.approximation.splits.at(0);
  CHECK(split.sampled);
  CHECK(split.fitted_states == (std::uint64_t{1} << 17));
  CHECK(split.seed == 7);
  CHECK(split.parts.size() == 21);
  for (const FittedPart& part : split.parts) {
    CHECK(part.values.at(1) == Approx(21).margin(0.5));
  }
  CHECK(split.residual.where.find("states sampled") != std::string::npos);
  // The same seed gives the same fit, bit for bit; another seed another sample.
  Approximated again = approximate(model, options);
  CHECK(again.decomposition.approximation.splits.at(0).parts.at(3).values ==
        split.parts.at(3).values);
  options.seed = 8;
  Approximated other = approximate(model, options);
  CHECK(other.decomposition.approximation.splits.at(0).parts.at(3).values !=
        split.parts.at(3).values);
}

TEST_CASE("approximate: groups that read the action are not split") {
  Model model = model_of(R"(task act;
sensor a : bool depends on a;
sensor b : bool depends on b;
action stay, go;
reward = if a and b and action == go then 1 else 0;
)");
  Approximated a = approximate(model);
  CHECK(a.decomposition.approximation.splits.empty());
  CHECK(a.decomposition.modules.size() == 1);
}

TEST_CASE("approximate: the examples gridworld_all and sid_coupled") {
  {
    // Equation 6 over 10 goals: each goal 2^-9, c = 2^-10 - 10 x 2^-10 = -9/1024; with k goals
    // reached the residual is [k = 10] - (2k - 9) / 1024, never 0, largest 1013/1024 with all.
    Model model = model_of(rewardc::testing::read_source_file("examples/gridworld_all.rwd"));
    Approximated a = approximate(model);
    const ApproximateSplit& split = a.decomposition.approximation.splits.at(0);
    CHECK(split.exact_states == 409600);
    CHECK(split.split_states == 8000);  // 10 modules of 20 x 20 x 2 states
    REQUIRE(split.parts.size() == 10);
    CHECK(split.parts[4].values == std::vector<double>{0, 1.0 / 512});
    CHECK(split.constant == -9.0 / 1024);
    CHECK(split.residual.max_abs == Approx(1013.0 / 1024));
    CHECK(split.residual.nonzero == 1024);
    CHECK(split.pairs.size() == 45);
    CHECK(a.decomposition.modules.size() == 10);
    for (const Module& m : a.decomposition.modules) {
      CHECK(m.achievement);
    }
  }
  {
    // The coupled SID: road and obstacles split again (as in the coupled case above, with
    // P(large) = 1/3 and P(off the road) = 1/2); the street light's own split saves nothing.
    Model model = model_of(rewardc::testing::read_source_file("examples/sid_coupled.rwd"));
    Approximated a = approximate(model);
    const auto& splits = a.decomposition.approximation.splits;
    REQUIRE(splits.size() == 2);
    CHECK(splits[0].applied);
    CHECK(splits[0].exact_states == 10077696);
    CHECK(splits[0].split_states == 512 + 19683);
    CHECK(splits[0].residual.max_abs == Approx(5.0 / 3.0));
    CHECK(!splits[1].applied);
    REQUIRE(a.decomposition.modules.size() == 3);
    CHECK(a.decomposition.modules[0].name == "on_road");
    CHECK(a.decomposition.modules[1].name == "obstacle");
    CHECK(a.decomposition.modules[2].name == "street_light");
  }
}

TEST_CASE("approximate: random specs fit consistently", "[approximate][generated]") {
  // Over generated specs: every split applied saves states, its parts' modules read exactly the
  // parts' slots, and where the fit enumerated every state the residual it reports bounds the
  // difference between the group's reward and the fitted modules at any state.
  int applied = 0;
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    std::string text = rewardc::testing::generate_spec(seed, "generated");
    INFO("seed " << seed << "\n" << text);
    grammar::SourceFile file("generated.rwd", text);
    grammar::Diagnostics diagnostics;
    std::optional<ast::Spec> spec = grammar::parse(file, diagnostics);
    REQUIRE(spec);
    std::optional<Model> model = resolve(*spec, {}, diagnostics);
    REQUIRE(model);
    grammar::Diagnostics exact_diagnostics;
    std::optional<Decomposition> exact = decompose(*model, {}, exact_diagnostics);
    grammar::Diagnostics approximate_diagnostics;
    std::optional<Approximated> a = decompose_approximately(*model, {}, approximate_diagnostics);
    if (!exact || !a) {
      continue;  // too large, constant: the two may differ only in what they refuse
    }
    TermEvaluator exact_terms(*model, exact->terms, exact->pin_values);
    TermEvaluator fitted_terms(a->model, a->decomposition.terms, a->decomposition.pin_values);
    rewardc::analyzer::SplitMix64 rng(seed);
    for (const ApproximateSplit& split : a->decomposition.approximation.splits) {
      if (!split.applied) {
        continue;
      }
      ++applied;
      CHECK(split.split_states < split.exact_states);
      const Module& group = exact->modules.at(static_cast<std::size_t>(split.exact_module));
      for (const FittedPart& part : split.parts) {
        if (part.module >= 0) {
          CHECK(a->decomposition.modules.at(static_cast<std::size_t>(part.module)).reward_slots ==
                part.slots);
        }
      }
      if (split.sampled) {
        continue;
      }
      std::vector<std::int32_t> obs;
      for (const Slot& s : model->slots) {
        obs.push_back(s.domain.low);
      }
      for (int k = 0; k < 50; ++k) {
        for (std::size_t s = 0; s < obs.size(); ++s) {
          obs[s] = model->slots[s].domain.low +
                   static_cast<std::int32_t>(rng.below(model->slots[s].domain.size()));
        }
        double fitted = split.constant;
        for (const FittedPart& part : split.parts) {
          if (part.module >= 0) {
            fitted += fitted_terms.module_at(
                a->decomposition.modules.at(static_cast<std::size_t>(part.module)), obs, 0);
          }
        }
        double reward = exact_terms.module_at(group, obs, 0);
        CHECK(std::fabs(reward - fitted) <=
              split.residual.max_abs + 1e-9 * (1 + std::fabs(reward)));
      }
    }
  }
  // The generator draws groups that are not separable often enough for this to test something.
  CHECK(applied >= 10);
}
