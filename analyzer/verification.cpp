#include "analyzer/verification.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "analyzer/separability.hpp"
#include "analyzer/term_evaluator.hpp"

namespace rewardc::analyzer {

namespace {

// Random states are checked up to this many term evaluations in all (about a second), and
// never fewer than `minimum_samples` states however large the spec.
constexpr std::int64_t sampling_budget = std::int64_t{1} << 23;
constexpr std::int64_t wanted_samples = 100'000;
constexpr std::int64_t minimum_samples = 64;

std::string describe(const Model& model, const std::vector<std::int32_t>& observation,
                     std::int32_t action) {
  std::string text;
  for (std::size_t s = 0; s < model.slots.size() && s < 64; ++s) {
    text += fmt::format("{}{}={}", s > 0 ? ", " : "", model.slots[s].name,
                        model.format_value(static_cast<SlotId>(s), observation[s]));
  }
  if (model.slots.size() > 64) {
    text += fmt::format(" and {} more slots", model.slots.size() - 64);
  }
  return text + fmt::format(", action={}", model.actions[static_cast<std::size_t>(action)].name);
}

}  // namespace

bool verify_decomposition(const Model& model, Decomposition& d, grammar::Diagnostics& diagnostics) {
  TermEvaluator evaluator(model, d.terms);
  bool reads_action =
      std::any_of(d.terms.begin(), d.terms.end(), [](const Term& t) { return t.reads_action; });
  std::int64_t actions = reads_action ? static_cast<std::int64_t>(model.actions.size()) : 1;
  std::int64_t points = actions;
  for (const Slot& slot : model.slots) {
    points *= slot.domain.size();
    if (points > exact_points_limit) {
      break;
    }
  }
  std::vector<std::int32_t> observation;
  for (const Slot& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  auto check = [&](std::int32_t action) {
    double reward = evaluator.reward(observation, action);
    double total = d.constant_offset;
    double magnitude = std::fabs(reward) + std::fabs(d.constant_offset);
    for (const Module& m : d.modules) {
      double v = evaluator.module(m, observation, action);
      total += v;
      magnitude += std::fabs(v);
    }
    if (std::fabs(total - reward) <= 1e-9 * magnitude) {
      return true;
    }
    diagnostics.error(fmt::format(
        "internal error: the modules' rewards sum to {} but the reward is {} at {}; please "
        "report this with the spec",
        total, reward, describe(model, observation, action)));
    return false;
  };

  if (points <= exact_points_limit) {
    d.verification = VerificationMethod::enumeration;
    d.verification_states = points;
    for (std::int64_t p = 0; p < points; ++p) {
      std::int64_t rest = p / actions;
      for (std::size_t s = model.slots.size(); s-- > 0;) {
        const Domain& domain = model.slots[s].domain;
        observation[s] = domain.low + static_cast<std::int32_t>(rest % domain.size());
        rest /= domain.size();
      }
      if (!check(static_cast<std::int32_t>(p % actions))) {
        return false;
      }
    }
    return true;
  }
  std::int64_t cost = 1 + static_cast<std::int64_t>(d.terms.size());
  for (const Module& m : d.modules) {
    cost += static_cast<std::int64_t>(m.pieces.size());
  }
  std::int64_t samples = std::clamp(sampling_budget / cost, minimum_samples, wanted_samples);
  d.verification = VerificationMethod::sampling;
  d.verification_states = samples;
  SplitMix64 rng(d.analysis_seed ^ 0x5eed5eed5eed5eedULL);
  for (std::int64_t k = 0; k < samples; ++k) {
    for (std::size_t s = 0; s < model.slots.size(); ++s) {
      const Domain& domain = model.slots[s].domain;
      observation[s] = domain.low + static_cast<std::int32_t>(rng.below(domain.size()));
    }
    if (!check(static_cast<std::int32_t>(rng.below(actions)))) {
      return false;
    }
  }
  return true;
}

}  // namespace rewardc::analyzer
