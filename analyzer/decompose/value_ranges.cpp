// Each module's reward bounds and sign, which the arbiter's recommendation rests on: exact by
// enumeration while the work budget allows, a sound interval enclosure otherwise.
#include <algorithm>
#include <cmath>
#include <vector>

#include "analyzer/decompose/decomposer.hpp"
#include "analyzer/decompose/interval.hpp"
#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/decompose/value_classes.hpp"

namespace rewardc::analyzer::decompose_internal {

namespace {
constexpr int seen_points = 256;
}  // namespace

// Rewards the module does reach, beside its enclosure: every reward slot at its lowest, every
// one at its highest, and random points (seeded by the analysis seed and the module's first
// reward slot, so that the same spec and seed see the same points), each action.
void Decomposer::see_rewards(Module& m) {
  std::vector<std::int32_t>& obs = lowest_;
  std::vector<std::int32_t> previous = lowest_;
  SplitMix64 rng(result_.analysis_seed ^ 0x5ee15ee15ee15ee1ULL ^
                 (m.reward_slots.empty() ? 0 : std::uint64_t(m.reward_slots[0]) << 32));
  const auto actions = m.reads_action ? static_cast<std::int32_t>(model_.actions.size()) : 1;
  bool first = true;
  for (int p = 0; p < seen_points; ++p) {
    for (SlotId s : m.reward_slots) {
      const Domain& d = model_.slots[static_cast<std::size_t>(s)].domain;
      const std::int32_t v = p == 0   ? d.low
                             : p == 1 ? d.high
                                      : d.low + static_cast<std::int32_t>(rng.below(d.size()));
      obs[static_cast<std::size_t>(s)] = v;
      previous[static_cast<std::size_t>(s)] = v;
    }
    for (SlotId s : m.previous_slots) {
      const Domain& d = model_.slots[static_cast<std::size_t>(s)].domain;
      previous[static_cast<std::size_t>(s)] =
          d.low + static_cast<std::int32_t>(rng.below(d.size()));
    }
    for (std::int32_t a = 0; a < actions; ++a) {
      const double v = evaluator_->module(m, obs, a, previous);
      if (!std::isfinite(v)) {
        continue;
      }
      m.seen_low = first ? v : std::min(m.seen_low, v);
      m.seen_high = first ? v : std::max(m.seen_high, v);
      first = false;
    }
  }
  for (SlotId s : m.reward_slots) {
    obs[static_cast<std::size_t>(s)] = model_.slots[static_cast<std::size_t>(s)].domain.low;
  }
}

void Decomposer::find_range(Module& m) {
  std::int64_t actions = m.reads_action ? static_cast<std::int64_t>(model_.actions.size()) : 1;
  // Each reward slot's values to enumerate: its whole domain, or one value per value class
  // when that is what makes the enumeration fit (the reward is constant on each class, so
  // the range is still exact).
  std::vector<std::vector<std::int32_t>> values(m.reward_slots.size());
  auto count_points = [&] {
    std::int64_t points = actions;
    for (std::size_t k = 0; k < m.reward_slots.size() && points <= exact_points_limit; ++k) {
      points *= values[k].empty()
                    ? model_.slots[static_cast<std::size_t>(m.reward_slots[k])].domain.size()
                    : static_cast<std::int64_t>(values[k].size());
    }
    return points;
  };
  // A transition reward (prev) is enumerated over the previous values of the slots it reads
  // through prev as well, each its whole domain: value classes are found for one observation.
  const std::vector<SlotId>& before = m.previous_slots;
  auto count_previous = [&](std::int64_t points) {
    for (std::size_t k = 0; k < before.size() && points <= exact_points_limit; ++k) {
      points *= model_.slots[static_cast<std::size_t>(before[k])].domain.size();
    }
    return points;
  };
  std::int64_t points = count_previous(count_points());
  bool by_classes = false;
  if (points > exact_points_limit && before.empty()) {
    std::vector<std::int32_t> terms;
    for (const Piece& p : m.pieces) {
      terms.push_back(p.term);
    }
    ValueClasses classes =
        value_classes(model_, result_.terms, terms, m.reward_slots, std::int64_t{1} << 20);
    values = classes.representatives;
    by_classes = true;
    points = count_points();
  }
  std::int64_t cost = 1;
  for (const Piece& p : m.pieces) {
    cost =
        std::min(cost + expression_cost(model_, term(p.term).expr, costs_), exact_work_limit + 1);
  }
  // Enumerating costs every piece per point: bounded like the separability proofs.
  if (points <= exact_points_limit && cost <= exact_work_limit / points &&
      budget_.try_spend(cost * points)) {
    m.range_method = by_classes ? RangeMethod::classes : RangeMethod::enumeration;
    std::vector<std::int32_t>& obs = lowest_;
    std::vector<std::int32_t> previous = before.empty() ? std::vector<std::int32_t>{} : lowest_;
    bool first = true;
    for (std::int64_t p = 0; p < points; ++p) {
      std::int64_t rest = p / actions;
      for (std::size_t k = before.size(); k-- > 0;) {
        const Domain& d = model_.slots[static_cast<std::size_t>(before[k])].domain;
        previous[static_cast<std::size_t>(before[k])] =
            d.low + static_cast<std::int32_t>(rest % d.size());
        rest /= d.size();
      }
      for (std::size_t k = m.reward_slots.size(); k-- > 0;) {
        const Domain& d = model_.slots[static_cast<std::size_t>(m.reward_slots[k])].domain;
        std::int64_t size =
            values[k].empty() ? d.size() : static_cast<std::int64_t>(values[k].size());
        std::int64_t digit = rest % size;
        obs[static_cast<std::size_t>(m.reward_slots[k])] =
            values[k].empty() ? d.low + static_cast<std::int32_t>(digit)
                              : values[k][static_cast<std::size_t>(digit)];
        rest /= size;
      }
      double v = evaluator_->module(m, obs, static_cast<std::int32_t>(p % actions), previous);
      m.reward_low = first ? v : std::min(m.reward_low, v);
      m.reward_high = first ? v : std::max(m.reward_high, v);
      first = false;
    }
    for (SlotId s : m.reward_slots) {
      obs[static_cast<std::size_t>(s)] = model_.slots[static_cast<std::size_t>(s)].domain.low;
    }
  } else {
    m.range_method = RangeMethod::interval;
    Interval total{0, 0};
    for (const Piece& p : m.pieces) {
      Interval i = term_interval(model_, term(p.term), p.pinned, result_.pin_values);
      double a = p.multiplier * i.low;
      double b = p.multiplier * i.high;
      total = {total.low + std::min(a, b), total.high + std::max(a, b)};
    }
    m.reward_low = total.low;
    m.reward_high = total.high;
    see_rewards(m);
  }
  // + 0.0 turns -0 into 0: a range `-5 .. -0` reads as if the bound were below zero.
  m.reward_low += 0.0;
  m.reward_high += 0.0;
  m.sign =
      sign_of(m.reward_low, m.reward_high, range_exact(m), proved_negative(m), proved_positive(m));
}

}  // namespace rewardc::analyzer::decompose_internal
