// The text report: a summary line, then one block per module or family.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/report/approximation_view.hpp"
#include "analyzer/report/merge_view.hpp"
#include "analyzer/report/report.hpp"
#include "analyzer/report/report_sizes.hpp"

namespace rewardc::analyzer {

namespace {

constexpr std::size_t shown_sensors = 12;
constexpr std::size_t shown_merge_candidates = 12;

const char* sign_text(SignClass sign) {
  switch (sign) {
    case SignClass::non_negative:
      return "non-negative";
    case SignClass::non_positive:
      return "non-positive";
    case SignClass::mixed:
      return "mixed sign";
    case SignClass::undecided:
      return "sign undecided";
  }
  return "";
}

std::string location(const grammar::SourceFile& source, Span span) {
  grammar::LineColumn at = source.locate(span.begin);
  return fmt::format("{}:{}:{}", source.name(), at.line, at.column);
}

// Whether the remainder of one of the module's split terms went to the module `action`, which
// then also comes from the module's group: the count of modules says so.
bool remainder_in_action(const Decomposition& d, const Module& m) {
  for (const Module& other : d.modules) {
    if (other.name == "action" && &other != &m) {
      for (std::int32_t t : other.terms) {
        if (std::find(m.terms.begin(), m.terms.end(), t) != m.terms.end()) {
          return true;
        }
      }
    }
  }
  return false;
}

// What a proof that took a difference as none holds up to, where that was not exactly zero.
std::string rounding_text(double bound) {
  return bound == 0 ? ""
                    : fmt::format(
                          ", up to rounding: each difference taken as none is within the "
                          "rounding bound of its computation (at most {:.3g})",
                          bound);
}

std::string split_text(const Decomposition& d, const Module& m) {
  std::string samples = with_separators(static_cast<std::uint64_t>(m.split_samples));
  const char* remainder = remainder_in_action(d, m)
                              ? " and a remainder that reads only the action, in module 'action'"
                              : "";
  switch (m.split) {
    case SplitMethod::syntactic:
      return "none needed: its terms read only its own sensors";
    case SplitMethod::exact:
    case SplitMethod::classes: {
      const char* how = m.split == SplitMethod::classes ? ", one value per value class" : "";
      return m.split_parts > 1 ? fmt::format(
                                     "split from one group of terms into {} modules{}, proved by "
                                     "enumerating {} points{}{}",
                                     m.split_parts, remainder, samples, how,
                                     rounding_text(m.split_rounding_bound))
                               : fmt::format("not separable: proved by enumerating {} points{}{}",
                                             samples, how, rounding_text(m.split_rounding_bound));
    }
    case SplitMethod::randomized:
      return fmt::format("not separable: random tests found the interactions ({} samples)",
                         samples);
    case SplitMethod::unproved:
      return fmt::format(
          "kept together, not proved separable: too large to enumerate, even by value class, "
          "and no interaction found at {} random points, which proves nothing",
          samples);
    case SplitMethod::too_large:
      return "not tested: its domain is too large; its terms stay together";
    case SplitMethod::not_finite:
      return "not split: at every pin value tried some part could not be shown finite; its "
             "terms stay together";
    case SplitMethod::approximate:
      return fmt::format(
          "approximate: one of {} fitted parts of a group that is not separable; "
          "never proved",
          m.split_parts);
    case SplitMethod::transition:
      return "not tested: its terms read the previous observation (prev, became), and a split "
             "is proved on the state reached alone; its terms stay together";
  }
  return "";
}

// The merge candidates, one line per pair of sides; nothing for a spec of one module, which has
// nothing to merge.
std::string merge_text(const Model& model, const Decomposition& d, std::size_t views) {
  if (views < 2 && d.families.empty()) {
    return "";
  }
  std::string out = "\n";
  if (d.merge_candidates_skipped) {
    return out +
           fmt::format("merge candidates  not looked for: {} families and modules, more than {}\n",
                       views, merge_side_limit);
  }
  if (d.merge_candidates.empty()) {
    return out +
           "merge candidates  none: no two modules have opposite signs or share a sensor, and "
           "the arbiter ignores no module\n";
  }
  out +=
      "merge candidates  (module pairs whose rewards can pull against each other; not proven "
      "conflicts)\n";
  std::vector<MergeView> shown = merge_views(model, d, shown_merge_candidates);
  std::size_t title = 0;
  std::size_t states = 0;
  for (const MergeView& v : shown) {
    title = std::max(title, v.title.size());
    states = std::max(states, v.candidate->states.text().size());
  }
  for (const MergeView& v : shown) {
    out += fmt::format("  {:<{}}  {:>{}} states  {}\n", v.title, title, v.candidate->states.text(),
                       states, merge_reasons_text(v));
  }
  if (d.merge_candidate_count > shown.size()) {
    out += fmt::format("  and {} more (--format json lists {})\n",
                       with_separators(d.merge_candidate_count - shown.size()),
                       d.merge_candidate_count > d.merge_candidates.size()
                           ? fmt::format("the first {}", with_separators(d.merge_candidates.size()))
                           : std::string("them all"));
  }
  return out;
}

// The approximate splits, one block per group the exact analysis keeps together: what was
// fitted, what it costs (the residual) and what it saves; nothing without `--approximate`.
std::string approximation_text(const Model& model, const Decomposition& d,
                               const grammar::SourceFile& source) {
  if (!d.approximation.enabled) {
    return "";
  }
  std::string out = "\n";
  if (d.approximation.splits.empty()) {
    return out +
           "approximate splits  none: no module of the exact analysis is a candidate (one that "
           "reads two or more reward sensors, is no family's member and does not read the "
           "action)\n";
  }
  out +=
      "approximate splits  (least-squares fits of groups the exact analysis keeps together: "
      "approximate, not proved)\n";
  for (const ApproximateSplit& split : d.approximation.splits) {
    out += fmt::format("  group {}\n", split.group);
    std::vector<TermLine> lines = split_term_lines(model, d, source, split);
    for (std::size_t k = 0; k < lines.size() && k < shown_term_lines; ++k) {
      out += fmt::format("    {:<9} {}  ({})\n", k == 0 ? "terms" : "", term_line_text(lines[k]),
                         location(source, lines[k].span));
    }
    if (lines.size() > shown_term_lines) {
      out += fmt::format("    {:<9} and {} more\n", "", lines.size() - shown_term_lines);
    }
    out += fmt::format("    {:<9} {}\n", "rule", split.rule);
    for (std::size_t p = 0; p < split.parts.size(); ++p) {
      const FittedPart& part = split.parts[p];
      // An applied split makes no module of a part whose table is all 0.
      std::string module =
          part.module >= 0
              ? fmt::format(", module {}", d.modules[static_cast<std::size_t>(part.module)].name)
          : split.applied ? ", no module: its table is all 0"
                          : "";
      out += fmt::format("    {:<9} {}: {} .. {}{}\n", fmt::format("part {}", p + 1),
                         slot_names_text(model, part.slots), fit_number(part.low),
                         fit_number(part.high), module);
      std::string table = part_table_text(model, part);
      if (!table.empty()) {
        out += fmt::format("    {:<9} {}\n", "", table);
      }
    }
    out +=
        fmt::format("    {:<9} {}{}\n", "constant", fit_number(split.constant),
                    split.applied ? " (the fit's own: not in the offset, the agent does not pay it)"
                                  : " (not applied)");
    out += fmt::format("    {:<9} {}\n", "fitted", fitted_states_text(split));
    const Residual& r = split.residual;
    out += fmt::format("    {:<9} {}largest {}, RMS {}, not zero on {} of the {} states ({}%)\n",
                       "residual", split.sampled ? "on the sampled states only: " : "",
                       fit_number(r.max_abs), fit_number(r.rms), with_separators(r.nonzero),
                       with_separators(split.fitted_states), fit_number(r.nonzero_share * 100));
    if (!r.where.empty()) {
      out += fmt::format("    {:<9} {}\n", "where", r.where);
    }
    std::uint64_t saved = saved_states(split);
    out += fmt::format(
        "    {:<9} {} exact, {} split: {}\n", "states", with_separators(split.exact_states),
        with_separators(split.split_states),
        saved > 0 ? fmt::format("{} saved", with_separators(saved))
        : split.split_states > split.exact_states
            ? fmt::format("{} more", with_separators(split.split_states - split.exact_states))
            : std::string("none saved"));
    out += fmt::format("    {:<9} {}\n", "applied",
                       split.applied ? fmt::format("yes: {} fitted modules replace module '{}'",
                                                   applied_parts(split), split.group)
                                     : fmt::format("no: {}", split.not_applied));
  }
  return out;
}

}  // namespace

std::string termination_text(const Model& model, const grammar::SourceFile& source) {
  switch (model.termination_kind) {
    case Model::Termination::undeclared:
      return "ends where the environment says (the spec has no 'terminates' declaration)";
    case Model::Termination::never:
      return "never ends ('terminates never'): only a step cap cuts it";
    case Model::Termination::when:
      break;
  }
  // By sensor, so that a condition over a whole family stays one short line.
  std::vector<std::string> sensors;
  for (std::size_t k = 0; k < model.termination_slots.size();) {
    const Slot& slot = model.slots[static_cast<std::size_t>(model.termination_slots[k])];
    const Sensor& sensor = model.sensors[static_cast<std::size_t>(slot.sensor)];
    std::size_t end = k;
    while (end < model.termination_slots.size() &&
           model.slots[static_cast<std::size_t>(model.termination_slots[end])].sensor ==
               slot.sensor) {
      ++end;
    }
    sensors.push_back(
        sensor.slot_count == 1 ? sensor.name
        : end - k == 1         ? slot.name
        : std::int64_t(end - k) == sensor.slot_count
            ? fmt::format("every {}", sensor.name)
            : fmt::format("{} of the {} {}", end - k, sensor.slot_count, sensor.name));
    k = end;
  }
  return fmt::format("ends on the transition to a state where {} (reads {})",
                     span_text(source, model.node(model.termination).span),
                     fmt::join(sensors, ", "));
}

std::string report_text(const Model& model, const Decomposition& d,
                        const grammar::SourceFile& source) {
  std::vector<ModuleView> views = module_views(model, d);
  TableSizes sizes = table_sizes(model, d);
  std::size_t actions = model.actions.size();
  std::string out;
  std::vector<std::string> notes;
  if (!d.families.empty()) {
    notes.push_back(
        fmt::format("{} famil{}", d.families.size(), d.families.size() == 1 ? "y" : "ies"));
  }
  ApproximationCounts approximation = approximation_counts(d);
  if (approximation.fitted_modules > 0) {
    notes.push_back(fmt::format("{} fitted", approximation.fitted_modules));
  }
  std::string noted = notes.empty() ? "" : fmt::format(" ({})", fmt::join(notes, ", "));
  out += fmt::format("{}: {} module{}{} vs 1 monolithic table: {} vs {} entries", model.task,
                     d.modules.size(), d.modules.size() == 1 ? "" : "s", noted,
                     sizes.modular_entries.text(), sizes.monolithic_entries.text());
  out += d.modules.empty() ? "\n" : fmt::format(" ({})\n", ratio_text(sizes.ratio_log2));
  // Said before anything else, so that no one reads an approximate decomposition as proved.
  if (d.approximation.enabled) {
    out += approximation_heading(d) + "\n";
  }

  for (const ModuleView& v : views) {
    const Module& m = *v.module;
    out += "\n";
    if (v.family != nullptr) {
      out += fmt::format("family {}, {}: {} modules\n", v.name, family_axes_text(model, *v.family),
                         v.count);
    } else {
      out += fmt::format("module {}\n", v.name);
    }
    // A fitted term's span is its group's: quoting it would pass the fit off as the spec's.
    const Term* fitted = fitted_term(d, m);
    const ApproximateSplit* split =
        fitted == nullptr ? nullptr
                          : &d.approximation.splits[static_cast<std::size_t>(fitted->fitted_split)];
    std::vector<TermLine> lines =
        fitted == nullptr ? term_lines(model, d, source, v) : std::vector<TermLine>{};
    if (split != nullptr) {
      out += fmt::format(
          "  {:<9} fitted (approximate): part {} of {} of group '{}' (approximate "
          "splits, below)\n",
          "terms", fitted->fitted_part + 1, split->parts.size(), split->group);
    }
    for (std::size_t k = 0; k < lines.size() && k < shown_term_lines; ++k) {
      out += fmt::format("  {:<9} {}  ({})\n", k == 0 ? "terms" : "", term_line_text(lines[k]),
                         location(source, lines[k].span));
    }
    if (lines.size() > shown_term_lines) {
      out += fmt::format("  {:<9} and {} more\n", "", lines.size() - shown_term_lines);
    }
    std::size_t width = 0;
    for (std::size_t k = 0; k < m.sensors.size() && k < shown_sensors; ++k) {
      width = std::max(width, v.sensor_names[k].size());
    }
    for (std::size_t k = 0; k < m.sensors.size() && k < shown_sensors; ++k) {
      const SensorUse& use = m.sensors[k];
      std::string why;
      if (v.reward_of[k] != nullptr) {
        // One member's reward, the others' dependency: no one chain serves them all.
        why = fmt::format(
            "reward for {}; the other members see it as a dependency ({})",
            member_binding_text(model, d, *v.reward_of[k]),
            v.why[k] == Why::depends ? "through 'depends on'" : "by default: no 'depends on'");
      } else {
        switch (use.why) {
          case Why::reward:
            why = "reward";
            break;
          case Why::depends:
            why = "depends: " + chain_text(model, d, v, k);
            break;
          case Why::by_default:
            why = "default: " + chain_text(model, d, v, k);
            break;
        }
      }
      out += fmt::format("  {:<9} {:<{}}  {}\n", k == 0 ? "sensors" : "", v.sensor_names[k], width,
                         why);
    }
    if (m.sensors.size() > shown_sensors) {
      out += fmt::format("  {:<9} and {} more\n", "", m.sensors.size() - shown_sensors);
    }
    if (m.sensors.empty()) {
      out += fmt::format("  {:<9} none\n", "sensors");
    }
    if (!m.previous_slots.empty()) {
      std::vector<std::string> names;
      for (SlotId slot : m.previous_slots) {
        auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                               [&](const SensorUse& u) { return u.slot == slot; });
        names.push_back(v.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())]);
      }
      out += fmt::format(
          "  {:<9} its reward reads {} on the previous observation too (prev, became); {} in "
          "its state, so the state a transition leaves holds {}\n",
          "previous", fmt::join(names, ", "), names.size() == 1 ? "it is" : "they are",
          names.size() == 1 ? "it" : "them");
    }
    std::uint64_t entries = m.states * actions;
    out += fmt::format("  {:<9} {} state{} x {} action{} = {} entries, {} bytes{}\n", "table",
                       with_separators(m.states), m.states == 1 ? "" : "s", actions,
                       actions == 1 ? "" : "s", with_separators(entries),
                       with_separators(entries * 4), v.count > 1 ? " each" : "");
    // Members whose ranges differ: the range over them all, the members that reach its ends,
    // and the narrowest member, so that no member's range is passed off as the family's and
    // no two members read as bounds on the others.
    std::string members;
    if (v.ranges_differ) {
      auto member_range = [&](const Module& member) {
        return fmt::format("{} .. {} at {}", member.reward_low, member.reward_high,
                           member_binding_text(model, d, member));
      };
      members =
          v.lowest == v.highest
              ? fmt::format(" over the members (widest {}; narrowest {})", member_range(*v.lowest),
                            member_range(*v.narrowest))
              : fmt::format(" over the members (lowest {} at {}; highest {} at {}; narrowest {})",
                            v.lowest->reward_low, member_binding_text(model, d, *v.lowest),
                            v.highest->reward_high, member_binding_text(model, d, *v.highest),
                            member_range(*v.narrowest));
    }
    out += fmt::format("  {:<9} {} .. {}{}, {} ({})\n", "reward", v.reward_low, v.reward_high,
                       members, sign_text(v.sign),
                       split != nullptr ? "the fitted table's values"
                       : m.range_method == RangeMethod::enumeration && !m.previous_slots.empty()
                           ? "exact over every pair of previous and reached values, reachable "
                             "or not, by enumeration"
                       : m.range_method == RangeMethod::enumeration ? "exact, by enumeration"
                       : m.range_method == RangeMethod::classes
                           ? "exact, by enumerating one value per value class"
                           : "interval arithmetic, may be wider than the true range");
    if (m.achievement) {
      std::string slot = v.sensor_names[static_cast<std::size_t>(
          std::find_if(m.sensors.begin(), m.sensors.end(),
                       [&](const SensorUse& u) { return u.slot == m.achievement_slot; }) -
          m.sensors.begin())];
      out += m.achievement_pays_once
                 ? fmt::format(
                       "  {:<9} achievement, paid once: its episode ends when {} becomes "
                       "true, the one transition that pays it\n",
                       "kind", slot)
                 : fmt::format("  {:<9} achievement: its episode ends when {} becomes true\n",
                               "kind", slot);
    } else if (!m.achievement_refusal.empty()) {
      out += fmt::format("  {:<9} not an achievement: {}\n", "kind", m.achievement_refusal);
    }
    if (m.relabel_slot >= 0) {
      std::string slot = v.sensor_names[static_cast<std::size_t>(
          std::find_if(m.sensors.begin(), m.sensors.end(),
                       [&](const SensorUse& u) { return u.slot == m.relabel_slot; }) -
          m.sensors.begin())];
      out += fmt::format(
          "  {:<9} {} is static and nothing else it sees evolves with it: with --relabel it "
          "learns from every transition as if {} had each of its other values\n",
          "relabel", slot, slot);
    } else if (!m.relabel_refusal.empty()) {
      out += fmt::format("  {:<9} no: {}\n", "relabel", m.relabel_refusal);
    }
    out += fmt::format(
        "  {:<9} {}\n", "split",
        split == nullptr
            ? split_text(d, m)
            : fmt::format("approximate: fitted by least squares, not proved; with the other "
                          "parts of group '{}' it sums to the group's reward only {}",
                          split->group, residual_phrase(*split)));
    // Pinned slots are at their lowest values unless the pinning had to choose others.
    std::vector<std::string> pins;
    for (SlotId s : moved_pins(model, d, m)) {
      pins.push_back(fmt::format("{} = {}", model.slots[static_cast<std::size_t>(s)].name,
                                 model.format_value(s, d.pin_values[static_cast<std::size_t>(s)])));
    }
    if (!pins.empty()) {
      out += fmt::format(
          "  {:<9} {} (other modules' sensors in its terms; at their lowest values a "
          "part could not be shown finite)\n",
          "pinned", fmt::join(pins, ", "));
    }
  }

  out += approximation_text(model, d, source);
  out += merge_text(model, d, views.size());

  out += "\n";
  const std::string states = d.monolithic_states.text();
  out += fmt::format("{:<12} {} state{} x {} action{} = {} entries\n", "monolithic", states,
                     states == "1" ? "" : "s", actions, actions == 1 ? "" : "s",
                     sizes.monolithic_entries.text());
  out += fmt::format("{:<12} {}\n", "episode", termination_text(model, source));
  if (std::any_of(d.modules.begin(), d.modules.end(),
                  [](const Module& m) { return m.achievement; })) {
    out += fmt::format("{:<12} {}\n", "goals", achievement_payment(model, d).rule);
  }
  if (d.constant_offset != 0) {
    out += fmt::format("{:<12} {} (constant terms, which no module holds; {})\n", "offset",
                       d.constant_offset, constant_payment(d).rule);
  }
  out += fmt::format("{:<12} {} ({}): {}\n", "arbiter", arbiter_name(d.arbiter),
                     d.arbiter_overridden ? fmt::format("set by --arbiter; recommended: {}",
                                                        arbiter_name(d.recommended))
                                          : "recommended",
                     d.arbiter_reason);
  bool reads_action =
      std::any_of(d.terms.begin(), d.terms.end(), [](const Term& t) { return t.reads_action; });
  std::string count = with_separators(static_cast<std::uint64_t>(d.verification_states));
  std::string what = d.verification_over_transitions
                         ? (reads_action ? "transitions (the state reached, the previous values "
                                           "that prev reads and the action)"
                                         : "transitions (the state reached and the previous "
                                           "values that prev reads)")
                     : reads_action ? "state-action pairs"
                                    : "states";
  out += fmt::format("{:<12} {}\n", "proof", proof_summary(d));
  // How closely: equal doubles, or a difference that the rounding of the two computations
  // explains (a larger one is an internal error, and no report is printed).
  std::string agreement =
      d.verification_largest_difference == 0
          ? (d.verification_rounding_bound == 0 ? ", exactly" : ", equal as computed, bit for bit")
          : fmt::format(
                ", up to rounding: differences of at most {:.3g}, each within the rounding bound "
                "of its computation (at most {:.3g})",
                d.verification_largest_difference, d.verification_rounding_bound);
  std::string checked =
      d.verification == VerificationMethod::enumeration
          ? fmt::format("checked      the modules' rewards sum to the reward on all {} {}{}", count,
                        what, agreement)
          : fmt::format(
                "tested       the modules' rewards sum to the reward on {} random {} and on {} "
                "states of a random walk checked group by group (seed {}){}",
                count, what,
                with_separators(static_cast<std::uint64_t>(d.verification_walk_states)),
                d.analysis_seed, agreement);
  // The approximate pass does not verify that the modules sum to the reward (they sum to the
  // fit); it checks the fitted tables, and says only that.
  if (d.approximation.enabled) {
    checked = "checked      " + approximate_check_text(d);
  }
  out += checked + "\n";
  if (!d.warnings.empty()) {
    out += fmt::format("{:<12} {}\n", "warnings", d.warnings.size());
  }
  return out;
}

}  // namespace rewardc::analyzer
