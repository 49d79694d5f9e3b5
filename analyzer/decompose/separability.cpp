#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/union_find.hpp"
#include "analyzer/decompose/value_classes.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

namespace rewardc::analyzer {

namespace {

// Nodes the value-class analysis of one group may visit (it is linear in the expressions).
constexpr std::int64_t class_work_limit = std::int64_t{1} << 20;

class Separator {
 public:
  Separator(const Model& model, TermEvaluator& evaluator, const GroupFunction& group,
            std::span<std::int32_t> observation, std::uint64_t seed, WorkBudget& budget)
      : model_(model),
        evaluator_(evaluator),
        group_(group),
        observation_(observation),
        rng_(seed),
        budget_(budget) {
    classes_.representatives.resize(group.slots.size());
    for (SlotId s : group.slots) {
      const Domain& d = model.slots[static_cast<std::size_t>(s)].domain;
      low_.push_back(d.low);
      size_.push_back(d.size());
    }
    actions_ = group.reads_action ? static_cast<std::int64_t>(model.actions.size()) : 1;
  }

  ~Separator() {
    for (std::size_t j = 0; j < group_.slots.size(); ++j) {
      observation_[static_cast<std::size_t>(group_.slots[j])] = low_[j];
    }
  }

  Separation run() {
    std::size_t k = group_.slots.size();
    std::int64_t pairs = static_cast<std::int64_t>(k * (k - 1) / 2);
    // Enumerating costs one evaluation of every term per point; a group of many or costly
    // terms over a domain near the point limit would take minutes (found by fuzzing: 300
    // terms over 20 bools), so beyond a work budget the group is tested at random points.
    std::int64_t work = 0;
    for (std::size_t t = 0; t < group_.terms.size() && work <= exact_work_limit; ++t) {
      work = std::min(work + term_cost(group_.terms[t]), exact_work_limit + 1);
    }
    auto try_enumerate = [&] {
      // The number of points, saturating: a product past the limit only needs to be "large".
      std::int64_t points = actions_;
      for (std::int64_t s : size_) {
        points = points > exact_points_limit ? points : points * s;
      }
      if (points <= exact_points_limit && points * std::max<std::int64_t>(pairs, 1) <= (1 << 26) &&
          work <= exact_work_limit / points && budget_.try_spend(work * points)) {
        exact(points);
        return true;
      }
      return false;
    };
    if (!try_enumerate()) {
      // Too large to enumerate whole: collapse each slot to its value classes, where a
      // representative stands for values the group cannot tell apart; enumerating those is
      // as exact, and random tests, on the classes too, hit rare values far more often.
      classes_ =
          value_classes(model_, evaluator_.terms(), group_.terms, group_.slots, class_work_limit);
      for (std::size_t j = 0; j < k; ++j) {
        if (classes_.collapsed(j)) {
          size_[j] = static_cast<std::int64_t>(classes_.representatives[j].size());
          collapsed_ = true;
        }
      }
      if (!collapsed_ || !try_enumerate()) {
        randomized();
      }
    }
    return std::move(result_);
  }

 private:
  // Operations of one evaluation of a term, as the evaluator spends them: a sum counts its
  // body once per binder value. Saturates past the budget; lets are counted at each use.
  std::int64_t term_cost(std::int32_t term) {
    return expression_cost(evaluator_.term_expression(term));
  }
  std::int64_t expression_cost(ExprId id) { return analyzer::expression_cost(model_, id, costs_); }

  Bounded f(const std::vector<std::int64_t>& digits, std::int64_t action) {
    for (std::size_t j = 0; j < digits.size(); ++j) {
      observation_[static_cast<std::size_t>(group_.slots[j])] = value(j, digits[j]);
    }
    ++result_.samples;
    Bounded total;
    bool first = true;
    for (std::int32_t t : group_.terms) {
      Bounded v = evaluator_.term_bounded(t, observation_, static_cast<std::int32_t>(action));
      total = first ? v : rounding::add(total, v);
      first = false;
    }
    return total;
  }

  // Whether a difference the tests computed is none, up to its rounding bound; the largest
  // bound so used is the proof's (Separation::rounding_bound).
  bool none(Bounded difference) {
    if (!rounding::zero_within_bound(difference)) {
      return false;
    }
    result_.rounding_bound = std::max(result_.rounding_bound, difference.error);
    return true;
  }
  bool interacts(Bounded f11, Bounded f01, Bounded f10, Bounded f00) {
    return !none(rounding::mixed_difference(f11, f01, f10, f00));
  }

  // The value of slot j's digit: its class's representative, or low + digit.
  std::int32_t value(std::size_t j, std::int64_t digit) const {
    return classes_.collapsed(j) ? classes_.representatives[j][static_cast<std::size_t>(digit)]
                                 : low_[j] + static_cast<std::int32_t>(digit);
  }

  void exact(std::int64_t points) {
    result_.method = collapsed_ ? SplitMethod::classes : SplitMethod::exact;
    std::size_t k = group_.slots.size();
    // Point p = (((x_0 * d_1 + x_1) * d_2 + ...) * actions + a): the action fastest.
    std::vector<std::int64_t> stride(k);
    std::int64_t s = actions_;
    for (std::size_t j = k; j-- > 0;) {
      stride[j] = s;
      s *= size_[j];
    }
    std::vector<Bounded> table(static_cast<std::size_t>(points));
    std::vector<std::int64_t> digits(k, 0);
    for (std::int64_t p = 0; p < points; ++p) {
      std::int64_t rest = p / actions_;
      for (std::size_t j = k; j-- > 0;) {
        digits[j] = rest % size_[j];
        rest /= size_[j];
      }
      table[static_cast<std::size_t>(p)] = f(digits, p % actions_);
    }
    auto digit = [&](std::int64_t p, std::size_t j) { return (p / stride[j]) % size_[j]; };
    auto at = [&](std::int64_t p) { return table[static_cast<std::size_t>(p)]; };

    std::vector<bool> in_support(k, false);
    for (std::int64_t p = 0; p < points; ++p) {
      for (std::size_t j = 0; j < k; ++j) {
        std::int64_t x = digit(p, j);
        if (!in_support[j] && x != 0 && !none(rounding::subtract(at(p), at(p - x * stride[j])))) {
          in_support[j] = true;
        }
      }
    }
    UnionFind parts(k);
    for (std::size_t j = 0; j < k; ++j) {
      for (std::size_t l = j + 1; l < k; ++l) {
        if (!in_support[j] || !in_support[l] || parts.find(j) == parts.find(l)) {
          continue;
        }
        for (std::int64_t p = 0; p < points; ++p) {
          std::int64_t xj = digit(p, j);
          std::int64_t xl = digit(p, l);
          if (xj == 0 || xl == 0) {
            continue;
          }
          std::int64_t pj = p - xj * stride[j];
          std::int64_t pl = p - xl * stride[l];
          if (interacts(at(p), at(pj), at(pl), at(pj - xl * stride[l]))) {
            parts.unite(j, l);
            break;
          }
        }
      }
    }
    finish(in_support, parts);
    // The identity itself, on every point: the pairwise tests imply it, this makes sure.
    if (result_.components.size() > 1) {
      std::vector<std::vector<std::size_t>> members = component_positions();
      for (std::int64_t p = 0; p < points; ++p) {
        std::int64_t a = p % actions_;
        Bounded total;
        bool first = true;
        for (const auto& component : members) {
          std::int64_t q = a;
          for (std::size_t j : component) {
            q += digit(p, j) * stride[j];
          }
          total = first ? at(q) : rounding::add(total, at(q));
          first = false;
        }
        const Bounded base = at(a);
        total = rounding::subtract(
            total, rounding::multiply({static_cast<double>(members.size() - 1), 0}, base));
        if (!none(rounding::subtract(total, at(p)))) {
          merge_all();
          return;
        }
      }
    }
  }

  // Random points can only refute a split: an interaction found keeps slots together (a
  // witness, so that is proved), but finding none proves nothing (a needle such as
  // `x == 123 and y == 77` on 1,025 x 1,025 values is almost never hit), so a group whose
  // slots were not all found to interact stays one module, marked unproved.
  void randomized() {
    result_.method = SplitMethod::randomized;
    std::size_t k = group_.slots.size();
    // Work: each test evaluates every term of the group; keep it within a budget, fewer
    // samples per pair first, and give up on splitting when even that is too much.
    const std::int64_t budget = std::min(std::int64_t{1} << 24, budget_.remaining());
    // The cost of evaluating the group once, in operations: 200 terms of a 20-way max cost
    // far more per test than two small ones (a fuzzing timeout).
    std::int64_t terms = 0;
    for (std::int32_t t : group_.terms) {
      terms = std::min(terms + term_cost(t), exact_work_limit + 1);
    }
    auto pairs = static_cast<std::int64_t>(k * (k - 1) / 2);
    std::int64_t per_test = 64;
    while (per_test > 4 &&
           (2 * static_cast<std::int64_t>(k) + 4 * pairs) * per_test * terms > budget) {
      per_test /= 2;
    }
    if (!budget_.try_spend((2 * static_cast<std::int64_t>(k) + 4 * pairs) * per_test * terms)) {
      result_.method = SplitMethod::too_large;
      result_.support = group_.slots;
      result_.components = {group_.slots};
      return;
    }
    std::vector<std::int64_t> x(k);
    auto random_point = [&] {
      for (std::size_t j = 0; j < k; ++j) {
        x[j] = rng_.below(size_[j]);
      }
      return rng_.below(actions_);
    };
    auto other_value = [&](std::size_t j) {
      // A value different from x[j]: uniform over the other size-1 values.
      std::int64_t v = rng_.below(size_[j] - 1);
      return v >= x[j] ? v + 1 : v;
    };
    // Sampling cannot prove that f ignores a slot (max over 20 bools changes at 1 point in
    // 2^19, found by fuzzing), so every slot that can vary stays in the support; the
    // identity check below, or the final verification, catches a split that is wrong.
    std::vector<bool> in_support(k, false);
    for (std::size_t j = 0; j < k; ++j) {
      in_support[j] = size_[j] > 1;
    }
    UnionFind parts(k);
    for (std::size_t j = 0; j < k; ++j) {
      for (std::size_t l = j + 1; l < k; ++l) {
        if (!in_support[j] || !in_support[l] || parts.find(j) == parts.find(l)) {
          continue;
        }
        for (std::int64_t t = 0; t < per_test; ++t) {
          std::int64_t a = random_point();
          std::int64_t xj = x[j];
          std::int64_t xl = x[l];
          std::int64_t vj = other_value(j);
          std::int64_t vl = other_value(l);
          Bounded f00 = f(x, a);
          x[j] = vj;
          Bounded f10 = f(x, a);
          x[l] = vl;
          Bounded f11 = f(x, a);
          x[j] = xj;
          Bounded f01 = f(x, a);
          x[l] = xl;
          if (interacts(f11, f01, f10, f00)) {
            parts.unite(j, l);
            break;
          }
        }
      }
    }
    finish(in_support, parts);
    if (result_.components.size() > 1) {
      result_.method = SplitMethod::unproved;
      merge_all();
    }
  }

  void finish(const std::vector<bool>& in_support, UnionFind& parts) {
    std::size_t k = group_.slots.size();
    std::vector<std::int64_t> component_of_root(k, -1);
    for (std::size_t j = 0; j < k; ++j) {
      if (!in_support[j]) {
        continue;
      }
      result_.support.push_back(group_.slots[j]);
      std::size_t root = parts.find(j);
      if (component_of_root[root] < 0) {
        component_of_root[root] = static_cast<std::int64_t>(result_.components.size());
        result_.components.emplace_back();
      }
      result_.components[static_cast<std::size_t>(component_of_root[root])].push_back(
          group_.slots[j]);
    }
  }

  std::vector<std::vector<std::size_t>> component_positions() const {
    std::vector<std::vector<std::size_t>> members;
    for (const auto& component : result_.components) {
      auto& positions = members.emplace_back();
      for (SlotId s : component) {
        for (std::size_t j = 0; j < group_.slots.size(); ++j) {
          if (group_.slots[j] == s) {
            positions.push_back(j);
          }
        }
      }
    }
    return members;
  }

  void merge_all() { result_.components = {result_.support}; }

  const Model& model_;
  TermEvaluator& evaluator_;
  const GroupFunction& group_;
  std::span<std::int32_t> observation_;
  SplitMix64 rng_;
  WorkBudget& budget_;
  std::unordered_map<ExprId, std::int64_t> costs_;
  std::vector<std::int32_t> low_;
  std::vector<std::int64_t> size_;
  std::int64_t actions_ = 1;
  ValueClasses classes_;
  bool collapsed_ = false;
  Separation result_;
};

}  // namespace

std::int64_t expression_cost(const Model& model, ExprId id,
                             std::unordered_map<ExprId, std::int64_t>& memo) {
  // A node's cost does not depend on the bindings (sum ranges are constant), so each shared
  // subtree (a let) is costed once.
  if (auto it = memo.find(id); it != memo.end()) {
    return it->second;
  }
  const Node& node = model.node(id);
  std::int64_t cost = 1;
  for (ExprId operand : node.operands) {
    cost = std::min(cost + expression_cost(model, operand, memo), exact_work_limit + 1);
  }
  if (binds_binder(node.op)) {
    const Binder& binder = model.binders[static_cast<std::size_t>(node.index)];
    std::int64_t count = std::int64_t{binder.high} - binder.low + 1;
    cost = std::min(cost * std::max<std::int64_t>(count, 1), exact_work_limit + 1);
  }
  memo.emplace(id, cost);
  return cost;
}

Separation separate(const Model& model, TermEvaluator& evaluator, const GroupFunction& group,
                    std::span<std::int32_t> observation, std::uint64_t seed, WorkBudget& budget) {
  return Separator(model, evaluator, group, observation, seed, budget).run();
}

}  // namespace rewardc::analyzer
