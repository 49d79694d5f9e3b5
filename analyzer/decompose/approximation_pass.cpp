// The approximate decomposition: the exact analysis, the fit of every group it keeps together,
// and a second pass in which each applied split's parts are modules of their own.
#include <fmt/format.h>

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "analyzer/decompose/approximation.hpp"
#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

void Decomposer::apply_splits() {
  result_.approximation.enabled = true;
  result_.approximation.weights = options_.fit_weights;
  result_.approximation.splits = *splits_;
  std::vector<ApproximateSplit>& splits = result_.approximation.splits;
  // Last first, so that the modules of the splits still to apply keep their numbers.
  for (std::size_t s = splits.size(); s-- > 0;) {
    ApproximateSplit& split = splits[s];
    if (!split.applied) {
      continue;
    }
    auto index = static_cast<std::size_t>(split.exact_module);
    if (index >= result_.modules.size() || result_.modules[index].terms != split.terms) {
      // The fitted model's reward is the spec's, so its exact modules are the same.
      throw std::logic_error("approximate split of a module the second pass does not have");
    }
    const Module group = result_.modules[index];
    std::vector<Module> parts;
    for (std::size_t k = 0; k < split.parts.size(); ++k) {
      FittedPart& part = split.parts[k];
      if (std::all_of(part.values.begin(), part.values.end(), [](double v) { return v == 0; })) {
        continue;  // a part that adds nothing is no module
      }
      Term& t = result_.terms.emplace_back();
      t.expr = (*split_expressions_)[s][k];
      t.span = result_.terms[static_cast<std::size_t>(split.terms.front())].span;
      t.reads = part.slots;
      t.fitted_split = static_cast<std::int32_t>(s);
      t.fitted_part = static_cast<std::int32_t>(k);
      Module& m = parts.emplace_back();
      auto id = static_cast<std::int32_t>(result_.terms.size() - 1);
      m.pieces.push_back(Piece{id, 1, {}});
      m.terms.push_back(id);
      m.reward_slots = part.slots;
      m.split = SplitMethod::approximate;
      m.split_samples = static_cast<std::int64_t>(split.fitted_states);
      m.split_parts = static_cast<std::int32_t>(split.parts.size());
      // Named after the `let` of the group's terms that it stands for, when there is one.
      std::int32_t let = -1;
      bool one_let = true;
      for (std::int32_t term_id : group.terms) {
        const Term& g = result_.terms[static_cast<std::size_t>(term_id)];
        bool inside =
            !g.reads.empty() && std::all_of(g.reads.begin(), g.reads.end(), [&](SlotId r) {
              return std::binary_search(part.slots.begin(), part.slots.end(), r);
            });
        if (inside) {
          one_let = one_let && g.let >= 0 && (let < 0 || let == g.let);
          let = g.let;
        }
      }
      if (one_let && let >= 0) {
        m.name = model_.lets[static_cast<std::size_t>(let)].name;
      }
    }
    // The fit's constant stays in the split, out of the constant offset that the agent pays
    // on each step: it is an artifact of the fit, not a cost or bonus the spec asked for, and
    // paid it makes the agent hurry or linger (docs/approximate.md).
    auto count = static_cast<std::int32_t>(parts.size());
    std::int32_t next = 0;
    for (std::size_t k = 0; k < split.parts.size(); ++k) {
      if (!std::all_of(split.parts[k].values.begin(), split.parts[k].values.end(),
                       [](double v) { return v == 0; })) {
        split.parts[k].module = static_cast<std::int32_t>(index) + next++;
      }
    }
    result_.modules.erase(result_.modules.begin() + static_cast<std::ptrdiff_t>(index));
    result_.modules.insert(result_.modules.begin() + static_cast<std::ptrdiff_t>(index),
                           parts.begin(), parts.end());
    // Later modules moved by count - 1: so do the families among them, and the parts of the
    // splits after this one (applied already).
    for (Family& f : result_.families) {
      if (f.first_module > split.exact_module) {
        f.first_module += count - 1;
      }
    }
    for (std::size_t later = s + 1; later < splits.size(); ++later) {
      for (FittedPart& part : splits[later].parts) {
        if (part.module >= 0) {
          part.module += count - 1;
        }
      }
    }
  }
}

void Decomposer::count_split_states() {
  for (ApproximateSplit& split : result_.approximation.splits) {
    if (!split.applied) {
      continue;
    }
    split.split_states = 0;
    for (const FittedPart& part : split.parts) {
      if (part.module >= 0) {
        split.split_states += result_.modules[static_cast<std::size_t>(part.module)].states;
      }
    }
  }
}

void Decomposer::check_fitted_modules() {
  std::vector<std::int32_t> observation = lowest_;
  for (const ApproximateSplit& split : result_.approximation.splits) {
    for (const FittedPart& part : split.parts) {
      if (part.module < 0) {
        continue;
      }
      const Module& m = result_.modules[static_cast<std::size_t>(part.module)];
      for (std::size_t e = 0; e < part.values.size(); ++e) {
        std::uint64_t rest = e;
        for (std::size_t j = part.slots.size(); j-- > 0;) {
          const Domain& d = model_.slots[static_cast<std::size_t>(part.slots[j])].domain;
          observation[static_cast<std::size_t>(part.slots[j])] =
              d.low + static_cast<std::int32_t>(rest % static_cast<std::uint64_t>(d.size()));
          rest /= static_cast<std::uint64_t>(d.size());
        }
        if (evaluator_->module_at(m, observation, 0) != part.values[e]) {
          throw std::logic_error("a fitted module does not compute its table");
        }
      }
      for (SlotId s : part.slots) {
        observation[static_cast<std::size_t>(s)] = lowest_[static_cast<std::size_t>(s)];
      }
    }
  }
}

}  // namespace rewardc::analyzer::decompose_internal

namespace rewardc::analyzer {

std::optional<Approximated> decompose_approximately(const Model& model,
                                                    const DecomposeOptions& options,
                                                    grammar::Diagnostics& diagnostics) {
  using namespace decompose_internal;
  // The groups to split may be larger than the bound: only the modules the agent will have
  // must keep to it, which the last pass checks.
  DecomposeOptions exact_options = options;
  exact_options.max_states = std::numeric_limits<std::uint64_t>::max();
  std::optional<Decomposition> exact;
  {
    grammar::Diagnostics quiet;
    exact = decompose(model, exact_options, quiet);
  }
  if (!exact) {
    // Once more, to report its errors (the successful passes' warnings are the last pass's).
    decompose(model, exact_options, diagnostics);
    return std::nullopt;
  }
  TermEvaluator evaluator(model, exact->terms, exact->pin_values);
  std::vector<ApproximateSplit> splits;
  std::int64_t work = fits_work_limit;
  for (std::size_t m = 0; m < exact->modules.size(); ++m) {
    if (auto split =
            fit_split(model, *exact, static_cast<std::int32_t>(m), evaluator, options, work)) {
      splits.push_back(std::move(*split));
    }
  }
  // A split is kept where it saves states; dropping one changes no other split's states, so
  // a second attempt settles it.
  for (int attempt = 0;; ++attempt) {
    std::vector<std::vector<ExprId>> expressions;
    Model fitted = fitted_model(model, splits, expressions);
    grammar::Diagnostics pass;
    std::optional<Decomposition> result =
        Decomposer(fitted, options, pass, splits, expressions).run();
    bool dropped = false;
    if (result && attempt == 0) {
      for (std::size_t s = 0; s < splits.size(); ++s) {
        const ApproximateSplit& done = result->approximation.splits[s];
        if (done.applied && done.split_states >= done.exact_states) {
          splits[s].applied = false;
          splits[s].split_states = done.split_states;
          splits[s].not_applied = fmt::format(
              "it saves no states: its parts' modules have {} states, the group's module {}",
              done.split_states, done.exact_states);
          dropped = true;
        }
      }
    }
    if (!dropped) {
      for (const grammar::Diagnostic& d : pass.all()) {
        if (d.span) {
          auto& copy = d.severity == grammar::Severity::error
                           ? diagnostics.error(*d.span, d.message)
                           : diagnostics.warning(*d.span, d.message);
          copy.notes = d.notes;
        } else {
          diagnostics.error(d.message).notes = d.notes;
        }
      }
      if (!result) {
        return std::nullopt;
      }
      for (ApproximateSplit& split : result->approximation.splits) {
        if (!split.applied) {
          for (FittedPart& part : split.parts) {
            part.module = -1;
            part.const_array = -1;
          }
        }
      }
      return Approximated{std::move(fitted), std::move(*result)};
    }
  }
}

}  // namespace rewardc::analyzer
