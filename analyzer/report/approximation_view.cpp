#include "analyzer/report/approximation_view.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace rewardc::analyzer {

const Term* fitted_term(const Decomposition& d, const Module& m) {
  // The exact analysis has no fitted term; its reports need not look at every term for one.
  if (!d.approximation.enabled) {
    return nullptr;
  }
  for (std::int32_t t : m.terms) {
    const Term& term = d.terms[static_cast<std::size_t>(t)];
    if (term.fitted_split >= 0) {
      return &term;
    }
  }
  return nullptr;
}

ApproximationCounts approximation_counts(const Decomposition& d) {
  ApproximationCounts counts;
  counts.splits = d.approximation.splits.size();
  for (const ApproximateSplit& split : d.approximation.splits) {
    if (split.applied) {
      ++counts.applied;
      counts.max_abs = std::max(counts.max_abs, split.residual.max_abs);
      counts.sampled = counts.sampled || split.sampled;
      counts.constant += split.constant;
    }
  }
  for (const Module& m : d.modules) {
    counts.fitted_modules += fitted_term(d, m) != nullptr ? 1 : 0;
  }
  return counts;
}

bool approximate(const Decomposition& d) {
  return d.approximation.enabled && approximation_counts(d).fitted_modules > 0;
}

std::string approximation_heading(const Decomposition& d) {
  ApproximationCounts counts = approximation_counts(d);
  if (counts.fitted_modules == 0) {
    // Nothing was replaced, so the modules are the exact analysis's and its proof stands.
    return counts.splits == 0
               ? "approximate decomposition requested: no split proposed, so every module is the "
                 "exact analysis's"
               : fmt::format(
                     "approximate decomposition requested: {} split{} proposed and none applied, "
                     "so every module is the exact analysis's",
                     counts.splits, counts.splits == 1 ? "" : "s");
  }
  return fmt::format(
      "approximate decomposition: not proved; {} module{} fitted by least squares to {} "
      "group{} that the exact analysis keeps together, and {} {}",
      counts.fitted_modules, counts.fitted_modules == 1 ? " is" : "s are", counts.applied,
      counts.applied == 1 ? "" : "s",
      counts.applied == 1 ? "their sum differs from the group's reward"
                          : "each group's parts differ from its reward",
      residual_phrase(counts));
}

std::string residual_phrase(const ApproximationCounts& counts) {
  if (!counts.sampled) {
    return fmt::format("by up to {}", fit_number(counts.max_abs));
  }
  return fmt::format(
      "by at most {} on the states sampled to fit it, and by an unknown amount "
      "on the others (not a bound)",
      fit_number(counts.max_abs));
}

std::string residual_phrase(const ApproximateSplit& split) {
  if (!split.sampled) {
    return fmt::format("up to a residual of {}", fit_number(split.residual.max_abs));
  }
  return fmt::format("up to a residual of {} on the {} states sampled, unknown on the others",
                     fit_number(split.residual.max_abs), with_separators(split.fitted_states));
}

std::string fit_number(double value) {
  // Zero, -0 included, and not `-0`: a residual of 0 is reported as such.
  if (value == 0 || !std::isfinite(value)) {
    return value == 0 ? "0" : fmt::format("{}", value);
  }
  // Rounded to three significant digits, then written the shortest way (`0.5`, not `0.500`).
  return fmt::format("{}", std::stod(fmt::format("{:.3g}", value)));
}

std::string slot_names_text(const Model& model, const std::vector<SlotId>& slots,
                            std::size_t limit) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < slots.size() && k < limit; ++k) {
    names.push_back(model.slots[static_cast<std::size_t>(slots[k])].name);
  }
  std::string text = fmt::format("{}", fmt::join(names, ", "));
  if (slots.size() > limit) {
    text += fmt::format(" and {} more", slots.size() - limit);
  }
  return text;
}

std::string assignment_text(const Model& model,
                            const std::vector<std::pair<SlotId, std::int32_t>>& assignment,
                            std::size_t limit) {
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < assignment.size() && k < limit; ++k) {
    auto [slot, value] = assignment[k];
    parts.push_back(fmt::format("{} = {}", model.slots[static_cast<std::size_t>(slot)].name,
                                model.format_value(slot, value)));
  }
  std::string text = fmt::format("{}", fmt::join(parts, ", "));
  if (assignment.size() > limit) {
    text += fmt::format(" and {} more", assignment.size() - limit);
  }
  return text;
}

std::vector<std::pair<SlotId, std::int32_t>> worst_assignment(const ApproximateSplit& split) {
  std::vector<std::pair<SlotId, std::int32_t>> assignment;
  for (std::size_t k = 0; k < split.slots.size() && k < split.residual.worst.size(); ++k) {
    assignment.emplace_back(split.slots[k], split.residual.worst[k]);
  }
  return assignment;
}

std::string part_table_text(const Model& model, const FittedPart& part) {
  if (part.values.empty() || part.values.size() > shown_table_entries || part.slots.empty()) {
    return "";
  }
  std::vector<std::string> entries;
  for (std::size_t index = 0; index < part.values.size(); ++index) {
    // Mixed radix over the part's slots, the last fastest.
    std::vector<std::string> digits(part.slots.size());
    std::size_t rest = index;
    for (std::size_t k = part.slots.size(); k-- > 0;) {
      const Slot& slot = model.slots[static_cast<std::size_t>(part.slots[k])];
      auto size = static_cast<std::size_t>(slot.domain.size());
      digits[k] = model.format_value(part.slots[k],
                                     slot.domain.low + static_cast<std::int32_t>(rest % size));
      rest /= size;
    }
    std::string key = digits.size() == 1 ? digits[0] : fmt::format("({})", fmt::join(digits, ", "));
    entries.push_back(fmt::format("{}: {}", key, fit_number(part.values[index])));
  }
  std::string names = slot_names_text(model, part.slots);
  if (part.slots.size() > 1) {
    names = "(" + names + ")";
  }
  return fmt::format("{} = {}", names, fmt::join(entries, ", "));
}

std::string fitted_states_text(const ApproximateSplit& split) {
  std::string domain = split.domain_states.text();
  if (split.sampled) {
    return fmt::format("sampled {} of {} states (seed {})", with_separators(split.fitted_states),
                       domain, split.seed);
  }
  return fmt::format("enumerated {} of {} states", with_separators(split.fitted_states), domain);
}

std::size_t applied_parts(const ApproximateSplit& split) {
  return static_cast<std::size_t>(std::count_if(split.parts.begin(), split.parts.end(),
                                                [](const FittedPart& p) { return p.module >= 0; }));
}

std::uint64_t fitted_entries(const Decomposition& d) {
  std::uint64_t entries = 0;
  for (const ApproximateSplit& split : d.approximation.splits) {
    for (const FittedPart& part : split.parts) {
      entries += part.module >= 0 ? part.values.size() : 0;
    }
  }
  return entries;
}

std::string approximate_check_text(const Decomposition& d) {
  ApproximationCounts counts = approximation_counts(d);
  // The approximate pass replaces the verification by this check, and the exact analysis's
  // own verification is not carried over: `rewardc analyze` without the option reports it.
  if (counts.fitted_modules == 0) {
    return "not repeated here: no split was applied, so the modules are the exact analysis's, "
           "whose verification `rewardc analyze` without --approximate reports";
  }
  return fmt::format(
      "each of the {} fitted modules computes its table exactly, on all {} entries; the modules "
      "sum to the fit, not to the reward (the residuals under approximate splits are the "
      "difference), and the exact analysis's verification is not repeated here",
      counts.fitted_modules, with_separators(fitted_entries(d)));
}

std::uint64_t saved_states(const ApproximateSplit& split) {
  return split.split_states > 0 && split.split_states < split.exact_states
             ? split.exact_states - split.split_states
             : 0;
}

std::vector<TermLine> split_term_lines(const Model& model, const Decomposition& d,
                                       const grammar::SourceFile& source,
                                       const ApproximateSplit& split) {
  // The group as the exact analysis's module held it, outside any family: its terms' own
  // binder values are then quoted, as a lone module's are.
  Module group;
  group.terms = split.terms;
  ModuleView view;
  view.module = &group;
  view.name = split.group;
  return term_lines(model, d, source, view);
}

}  // namespace rewardc::analyzer
