// The approximate split of a group the exact analysis keeps together: the parts, the
// least-squares fit of their local rewards (Eigen), the residual, and the fitted model.
#include "analyzer/decompose/approximation.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <unordered_map>

#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/union_find.hpp"

namespace rewardc::analyzer::decompose_internal {

namespace {

// splitmix64: a seeded sequence that is the same on every platform and standard library.
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

struct Parts {
  std::vector<std::vector<SlotId>> parts;
  std::string rule;
};

// The rule (docs/approximate.md): the components that the group's terms
// form when the terms reading the most of its slots are left out, widest first, until there
// are two or more; left with no term, one part per slot.
Parts choose_parts(const Decomposition& exact, const Module& m) {
  const std::vector<SlotId>& slots = m.reward_slots;
  std::vector<std::vector<std::size_t>> reads;  // positions in `slots`
  for (std::int32_t t : m.terms) {
    std::vector<std::size_t> r;
    for (SlotId s : exact.terms[static_cast<std::size_t>(t)].reads) {
      auto it = std::lower_bound(slots.begin(), slots.end(), s);
      if (it != slots.end() && *it == s) {
        r.push_back(static_cast<std::size_t>(it - slots.begin()));
      }
    }
    if (!r.empty()) {
      reads.push_back(std::move(r));
    }
  }
  std::vector<std::size_t> widths;
  for (const auto& r : reads) {
    widths.push_back(r.size());
  }
  std::sort(widths.begin(), widths.end(), std::greater<>());
  widths.erase(std::unique(widths.begin(), widths.end()), widths.end());
  for (std::size_t k = 0; k <= widths.size(); ++k) {
    // Terms narrower than the k-th widest width are kept.
    std::size_t keep_below = k == 0 ? std::numeric_limits<std::size_t>::max() : widths[k - 1];
    UnionFind components(slots.size());
    std::size_t left_out = 0;
    for (const auto& r : reads) {
      if (r.size() >= keep_below) {
        ++left_out;
        continue;
      }
      for (std::size_t j = 1; j < r.size(); ++j) {
        components.unite(r[0], r[j]);
      }
    }
    std::map<std::size_t, std::size_t> part_of_root;
    Parts result;
    for (std::size_t j = 0; j < slots.size(); ++j) {
      auto [it, fresh] = part_of_root.emplace(components.find(j), result.parts.size());
      if (fresh) {
        result.parts.emplace_back();
      }
      result.parts[it->second].push_back(slots[j]);
    }
    if (result.parts.size() < 2) {
      continue;
    }
    if (k == 0) {
      result.rule = "one part per component of the group's terms";
    } else if (k == widths.size()) {
      result.rule = fmt::format(
          "one part per slot: every term reads {} or more of the group's slots", widths.back());
    } else {
      result.rule = fmt::format(
          "one part per component of the terms that read fewer than {} of the group's slots; "
          "the {} that read more couple the parts",
          keep_below, left_out);
    }
    return result;
  }
  return {};
}

std::string assignment_text(const Model& model, const std::vector<SlotId>& slots,
                            const std::vector<std::int32_t>& values) {
  std::string text;
  constexpr std::size_t shown = 8;
  for (std::size_t j = 0; j < slots.size() && j < shown; ++j) {
    if (j > 0) {
      text += ", ";
    }
    SlotId s = slots[j];
    text += fmt::format("{} = {}", model.slots[static_cast<std::size_t>(s)].name,
                        model.format_value(s, values[j]));
  }
  if (slots.size() > shown) {
    text += fmt::format(", ... ({} slots in all)", slots.size());
  }
  return text;
}

}  // namespace

std::optional<ApproximateSplit> fit_split(const Model& model, const Decomposition& exact,
                                          std::int32_t index, TermEvaluator& evaluator,
                                          const DecomposeOptions& options, std::int64_t& work) {
  const Module& m = exact.modules[static_cast<std::size_t>(index)];
  // A module over the transition (prev, became) is a function of two observations, which a
  // fit over the states reached does not see: it is left as it is.
  if (m.reward_slots.size() < 2 || m.family >= 0 || m.reads_action || !m.previous_slots.empty()) {
    return std::nullopt;
  }
  Parts parts = choose_parts(exact, m);
  if (parts.parts.size() < 2) {
    return std::nullopt;
  }
  ApproximateSplit split;
  split.exact_module = index;
  split.group = m.name;
  split.terms = m.terms;
  split.slots = m.reward_slots;
  split.rule = std::move(parts.rule);
  split.exact_states = m.states;
  split.seed = options.seed;
  const std::vector<SlotId>& slots = split.slots;
  const std::size_t n = slots.size();
  std::vector<std::int64_t> size(n);
  std::vector<std::int32_t> low(n);
  for (std::size_t j = 0; j < n; ++j) {
    const Domain& d = model.slots[static_cast<std::size_t>(slots[j])].domain;
    size[j] = d.size();
    low[j] = d.low;
    split.domain_states *= static_cast<std::uint64_t>(d.size());
  }
  // Each slot's part, and its weight in the part's mixed-radix table index (the last fastest).
  std::vector<std::size_t> part_of(n);
  std::vector<std::uint64_t> radix(n);
  std::vector<std::uint64_t> column_base;  // a part's first unknown, for its index 1
  std::uint64_t unknowns = 1;              // the constant
  for (std::size_t k = 0; k < parts.parts.size(); ++k) {
    FittedPart& part = split.parts.emplace_back();
    part.slots = parts.parts[k];
    std::uint64_t entries = 1;
    for (std::size_t j = part.slots.size(); j-- > 0;) {
      auto pos = static_cast<std::size_t>(
          std::lower_bound(slots.begin(), slots.end(), part.slots[j]) - slots.begin());
      part_of[pos] = k;
      radix[pos] = entries;
      entries *= static_cast<std::uint64_t>(size[pos]);
      if (entries > fit_part_limit) {
        break;
      }
    }
    if (entries > fit_part_limit) {
      split.not_applied =
          fmt::format("part {} has more than {} table entries, more than one fitted table may have",
                      k + 1, fit_part_limit);
      return split;
    }
    column_base.push_back(unknowns);
    unknowns += entries - 1;
    part.values.assign(entries, 0.0);
  }
  if (unknowns > fit_unknown_limit) {
    split.not_applied =
        fmt::format("its parts' tables have {} entries in all; at most {} are fitted at once",
                    unknowns - 1, fit_unknown_limit - 1);
    return split;
  }
  split.sampled =
      !split.domain_states.exact() || split.domain_states.value() > fit_enumeration_limit;
  split.fitted_states = split.sampled ? fit_samples : split.domain_states.value();
  // An expensive reward is fitted on fewer states, drawn at random.
  std::unordered_map<ExprId, std::int64_t> costs;
  std::int64_t cost = 1;
  for (const Piece& piece : m.pieces) {
    cost += expression_cost(model, exact.terms[static_cast<std::size_t>(piece.term)].expr, costs);
    cost = std::min(cost, fit_work_limit);
  }
  const auto affordable = static_cast<std::uint64_t>(fit_work_limit / cost);
  if (split.fitted_states > affordable) {
    split.sampled = true;
    split.fitted_states = std::max(affordable, fit_min_samples);
  }
  const auto needed = static_cast<std::int64_t>(split.fitted_states) * cost * 2;
  if (needed > work) {
    split.not_applied = "not fitted: the fits of this analysis have spent their work budget";
    split.fitted_states = 0;
    return split;
  }
  work -= needed;

  // The states fitted, the same sequence on each pass: every assignment in mixed radix, or
  // uniform draws seeded by the analysis seed and the module.
  std::vector<std::int32_t> observation;
  for (const Slot& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  std::vector<std::int32_t> x(n);
  auto for_each_state = [&](auto&& visit) {
    std::uint64_t random =
        options.seed ^ (0x5851f42d4c957f2dULL * (static_cast<std::uint64_t>(index) + 1));
    for (std::uint64_t i = 0; i < split.fitted_states; ++i) {
      std::uint64_t rest = i;
      for (std::size_t j = n; j-- > 0;) {
        auto count = static_cast<std::uint64_t>(size[j]);
        std::uint64_t digit = split.sampled ? next_random(random) % count : rest % count;
        rest /= count;
        x[j] = low[j] + static_cast<std::int32_t>(digit);
        observation[static_cast<std::size_t>(slots[j])] = x[j];
      }
      visit(evaluator.module(m, observation, 0));
    }
  };
  auto weight_of = [&]() {
    double w = 1;
    for (const FitWeight& fw : options.fit_weights) {
      bool named = false;
      bool holds = true;
      for (const auto& [slot, value] : fw.assignment) {
        auto it = std::lower_bound(slots.begin(), slots.end(), slot);
        if (it == slots.end() || *it != slot) {
          continue;
        }
        named = true;
        holds = holds && x[static_cast<std::size_t>(it - slots.begin())] == value;
      }
      if (named && holds) {
        w *= fw.weight;
      }
    }
    return w;
  };
  std::vector<std::uint64_t> table_index(split.parts.size());
  auto index_parts = [&]() {
    std::fill(table_index.begin(), table_index.end(), 0);
    for (std::size_t j = 0; j < n; ++j) {
      table_index[part_of[j]] += radix[j] * static_cast<std::uint64_t>(x[j] - low[j]);
    }
  };

  // The normal equations of the one-hot design: a constant, and per part one unknown for each
  // table entry but its first (the gauge).
  const auto u = static_cast<Eigen::Index>(unknowns);
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(u, u);
  Eigen::VectorXd right = Eigen::VectorXd::Zero(u);
  std::vector<Eigen::Index> columns;
  double scale = 1;
  std::optional<std::string> not_finite;
  for_each_state([&](double reward) {
    if (!std::isfinite(reward)) {
      if (!not_finite) {
        not_finite = assignment_text(model, slots, x);
      }
      return;
    }
    scale = std::max(scale, std::fabs(reward));
    index_parts();
    columns.assign(1, 0);
    for (std::size_t k = 0; k < split.parts.size(); ++k) {
      if (table_index[k] > 0) {
        columns.push_back(static_cast<Eigen::Index>(column_base[k] + table_index[k] - 1));
      }
    }
    double w = weight_of();
    for (Eigen::Index a : columns) {
      right(a) += w * reward;
      for (Eigen::Index b : columns) {
        normal(a, b) += w;
      }
    }
  });
  if (not_finite) {
    split.not_applied = fmt::format("the group's reward is not finite at {}", *not_finite);
    return split;
  }
  // Minimum-norm least squares: a sampled table entry never drawn gets 0, not noise.
  Eigen::VectorXd solution = normal.completeOrthogonalDecomposition().solve(right);
  const double tolerance = 1e-9 * scale;
  // Rounded to 12 significant decimal digits of the reward's scale, so that a solve's
  // last-bit noise neither shows in the report (0.25, not 0.2500000000000001) nor leaves an
  // exact zero almost zero; the residual is measured on the rounded values.
  const double decimals = std::pow(10.0, 12 - std::ceil(std::log10(scale)));
  auto snap = [&](double v) {
    double rounded = std::nearbyint(v * decimals) / decimals;
    return std::fabs(rounded) < tolerance ? 0.0 : rounded;
  };
  split.constant = snap(solution(0));
  for (std::size_t k = 0; k < split.parts.size(); ++k) {
    FittedPart& part = split.parts[k];
    for (std::size_t e = 1; e < part.values.size(); ++e) {
      part.values[e] = snap(solution(static_cast<Eigen::Index>(column_base[k] + e - 1)));
    }
    part.low = *std::min_element(part.values.begin(), part.values.end());
    part.high = *std::max_element(part.values.begin(), part.values.end());
  }

  // The residual over the same states.
  Residual& residual = split.residual;
  double weighted_square = 0;
  double weight_total = 0;
  std::vector<std::int32_t> common(n);
  std::vector<bool> varies(n, false);
  const std::size_t pair_parts = split.parts.size();
  struct PairRegion {
    std::vector<std::size_t> positions;  // in `slots`
    std::set<std::uint64_t> region;
    double max_abs = 0;
  };
  std::vector<PairRegion> pairs;
  if (pair_parts <= residual_pair_part_limit) {
    for (std::size_t a = 0; a < pair_parts; ++a) {
      for (std::size_t b = a + 1; b < pair_parts; ++b) {
        PairRegion& p = pairs.emplace_back();
        for (std::size_t j = 0; j < n; ++j) {
          if (part_of[j] == a || part_of[j] == b) {
            p.positions.push_back(j);
          }
        }
      }
    }
  }
  for_each_state([&](double reward) {
    index_parts();
    double approximation = split.constant;
    for (std::size_t k = 0; k < split.parts.size(); ++k) {
      approximation += split.parts[k].values[table_index[k]];
    }
    double r = reward - approximation;
    double w = weight_of();
    weighted_square += w * r * r;
    weight_total += w;
    if (std::fabs(r) <= tolerance) {
      return;
    }
    if (residual.nonzero == 0) {
      common = x;
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        varies[j] = varies[j] || common[j] != x[j];
      }
    }
    ++residual.nonzero;
    if (std::fabs(r) > residual.max_abs) {
      residual.max_abs = std::fabs(r);
      residual.worst = x;
      residual.worst_value = r;
    }
    for (PairRegion& p : pairs) {
      std::uint64_t key = 0;
      for (std::size_t j : p.positions) {
        key = key * static_cast<std::uint64_t>(size[j]) + static_cast<std::uint64_t>(x[j] - low[j]);
      }
      if (p.region.size() < residual_region_limit) {
        p.region.insert(key);
      }
      p.max_abs = std::max(p.max_abs, std::fabs(r));
    }
  });
  residual.rms = weight_total > 0 ? std::sqrt(weighted_square / weight_total) : 0;
  residual.nonzero_share =
      static_cast<double>(residual.nonzero) / static_cast<double>(split.fitted_states);
  std::vector<SlotId> common_slots;
  std::vector<std::int32_t> common_values;
  if (residual.nonzero > 0) {
    for (std::size_t j = 0; j < n; ++j) {
      if (!varies[j]) {
        residual.common.emplace_back(slots[j], common[j]);
        common_slots.push_back(slots[j]);
        common_values.push_back(common[j]);
      }
    }
  }
  const char* states = split.sampled ? "states sampled" : "states";
  if (residual.nonzero == 0) {
    residual.where = fmt::format(
        "zero in every one of the {} {}: the parts add up to the group's "
        "reward there",
        split.fitted_states, states);
  } else {
    residual.where =
        fmt::format("not zero in {} of the {} {} ({:.1f}%); largest, {:+.6g}, at {}",
                    residual.nonzero, split.fitted_states, states, 100.0 * residual.nonzero_share,
                    residual.worst_value, assignment_text(model, slots, residual.worst));
    if (!common_slots.empty()) {
      residual.where += fmt::format("; wherever it is not zero, {}",
                                    assignment_text(model, common_slots, common_values));
    }
  }
  std::size_t p = 0;
  for (std::size_t a = 0; a < pair_parts && !pairs.empty(); ++a) {
    for (std::size_t b = a + 1; b < pair_parts; ++b, ++p) {
      if (pairs[p].region.empty()) {
        continue;
      }
      ResidualPair& pair = split.pairs.emplace_back();
      pair.parts = {static_cast<std::int32_t>(a), static_cast<std::int32_t>(b)};
      for (std::size_t j : pairs[p].positions) {
        pair.slots.push_back(slots[j]);
      }
      pair.region.assign(pairs[p].region.begin(), pairs[p].region.end());
      pair.max_abs = pairs[p].max_abs;
    }
  }
  split.applied = true;
  return split;
}

Model fitted_model(const Model& model, std::vector<ApproximateSplit>& splits,
                   std::vector<std::vector<ExprId>>& expressions) {
  Model fitted = model;
  expressions.assign(splits.size(), {});
  auto add = [&](Node node) {
    fitted.nodes.push_back(std::move(node));
    return static_cast<ExprId>(fitted.nodes.size() - 1);
  };
  for (std::size_t s = 0; s < splits.size(); ++s) {
    ApproximateSplit& split = splits[s];
    if (!split.applied) {
      continue;
    }
    Span span = model.node(model.reward).span;
    for (std::size_t k = 0; k < split.parts.size(); ++k) {
      FittedPart& part = split.parts[k];
      part.const_array = static_cast<std::int32_t>(fitted.const_arrays.size());
      ConstArray& array = fitted.const_arrays.emplace_back();
      array.name = fmt::format("fitted_{}_{}", s, k);
      array.span = span;
      array.values = part.values;
      auto constant = [&](double value) {
        Node c;
        c.op = Op::constant;
        c.span = span;
        c.value = value;
        return add(std::move(c));
      };
      // index = sum over the part's slots of (value - low) * radix, the last slot fastest.
      ExprId index = no_expr;
      std::uint64_t radix = 1;
      for (std::size_t j = part.slots.size(); j-- > 0;) {
        const Slot& slot = model.slots[static_cast<std::size_t>(part.slots[j])];
        Node read;
        read.op = Op::slot;
        read.span = span;
        read.index = part.slots[j];
        read.type = slot.domain.kind == DomainKind::boolean ? Type{TypeKind::boolean, -1}
                    : slot.domain.kind == DomainKind::enumeration
                        ? Type{TypeKind::enumeration, slot.domain.enumeration}
                        : Type{TypeKind::number, -1};
        ExprId digit = add(std::move(read));
        auto binary = [&](Op op, ExprId a, ExprId b) {
          Node node;
          node.op = op;
          node.span = span;
          node.operands = {a, b};
          return add(std::move(node));
        };
        if (slot.domain.low != 0) {
          digit = binary(Op::subtract, digit, constant(slot.domain.low));
        }
        if (radix != 1) {
          digit = binary(Op::multiply, digit, constant(static_cast<double>(radix)));
        }
        index = index == no_expr ? digit : binary(Op::add, index, digit);
        radix *= static_cast<std::uint64_t>(slot.domain.size());
      }
      Node element;
      element.op = Op::element;
      element.span = span;
      element.index = part.const_array;
      element.operands = {index};
      expressions[s].push_back(add(std::move(element)));
    }
  }
  return fitted;
}

}  // namespace rewardc::analyzer::decompose_internal
