// The text report: a summary line, then one block per module or family.
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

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
      return m.split_parts > 1
                 ? fmt::format(
                       "split from one group of terms into {} modules{}, proved by "
                       "enumerating {} points{}",
                       m.split_parts, remainder, samples, how)
                 : fmt::format("not separable: proved by enumerating {} points{}", samples, how);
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
      return fmt::format("approximate: one of {} fitted parts of a group that is not separable; "
                         "never proved",
                         m.split_parts);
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

}  // namespace

std::string report_text(const Model& model, const Decomposition& d,
                        const grammar::SourceFile& source) {
  std::vector<ModuleView> views = module_views(model, d);
  TableSizes sizes = table_sizes(model, d);
  std::size_t actions = model.actions.size();
  std::string out;
  std::string families = d.families.empty() ? ""
                                            : fmt::format(" ({} famil{})", d.families.size(),
                                                          d.families.size() == 1 ? "y" : "ies");
  out += fmt::format("{}: {} module{}{} vs 1 monolithic table: {} vs {} entries", model.task,
                     d.modules.size(), d.modules.size() == 1 ? "" : "s", families,
                     sizes.modular_entries.text(), sizes.monolithic_entries.text());
  out += d.modules.empty() ? "\n" : fmt::format(" ({})\n", ratio_text(sizes.ratio_log2));

  for (const ModuleView& v : views) {
    const Module& m = *v.module;
    out += "\n";
    if (v.family != nullptr) {
      out += fmt::format("family {}, {}: {} modules\n", v.name, family_axes_text(model, *v.family),
                         v.count);
    } else {
      out += fmt::format("module {}\n", v.name);
    }
    std::vector<TermLine> lines = term_lines(model, d, source, v);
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
      out += fmt::format("  {:<9} {:<{}}  {}\n", k == 0 ? "sensors" : "", v.sensor_names[k], width,
                         why);
    }
    if (m.sensors.size() > shown_sensors) {
      out += fmt::format("  {:<9} and {} more\n", "", m.sensors.size() - shown_sensors);
    }
    if (m.sensors.empty()) {
      out += fmt::format("  {:<9} none\n", "sensors");
    }
    std::uint64_t entries = m.states * actions;
    out += fmt::format("  {:<9} {} state{} x {} action{} = {} entries, {} bytes{}\n", "table",
                       with_separators(m.states), m.states == 1 ? "" : "s", actions,
                       actions == 1 ? "" : "s", with_separators(entries),
                       with_separators(entries * 4), v.count > 1 ? " each" : "");
    // Members whose ranges differ: the range over them all, then the members that reach its
    // ends, so that no member's range is passed off as the family's.
    std::string members;
    if (v.ranges_differ) {
      auto member_range = [&](const Module& member) {
        return fmt::format("{} .. {} for {}", member.reward_low, member.reward_high,
                           member_binding_text(model, d, member));
      };
      members = v.lowest == v.highest
                    ? fmt::format(" over the members, widest {}", member_range(*v.lowest))
                    : fmt::format(" over the members, from {} to {}", member_range(*v.lowest),
                                  member_range(*v.highest));
    }
    out += fmt::format("  {:<9} {} .. {}{}, {} ({})\n", "reward", v.reward_low, v.reward_high,
                       members, sign_text(v.sign),
                       m.range_method == RangeMethod::enumeration ? "exact, by enumeration"
                       : m.range_method == RangeMethod::classes
                           ? "exact, by enumerating one value per value class"
                           : "interval arithmetic, may be wider than the true range");
    if (m.achievement) {
      std::string slot = v.sensor_names[static_cast<std::size_t>(
          std::find_if(m.sensors.begin(), m.sensors.end(),
                       [&](const SensorUse& u) { return u.slot == m.achievement_slot; }) -
          m.sensors.begin())];
      out +=
          fmt::format("  {:<9} achievement: its episode ends when {} becomes true\n", "kind", slot);
    }
    out += fmt::format("  {:<9} {}\n", "split", split_text(d, m));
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

  out += merge_text(model, d, views.size());

  out += "\n";
  const std::string states = d.monolithic_states.text();
  out += fmt::format("{:<12} {} state{} x {} action{} = {} entries\n", "monolithic", states,
                     states == "1" ? "" : "s", actions, actions == 1 ? "" : "s",
                     sizes.monolithic_entries.text());
  if (d.constant_offset != 0) {
    out += fmt::format(
        "{:<12} {} (constant terms: no module holds them; paid where an episode terminates)\n",
        "offset", d.constant_offset);
  }
  out += fmt::format("{:<12} {} ({}): {}\n", "arbiter", arbiter_name(d.arbiter),
                     d.arbiter_overridden ? fmt::format("set by --arbiter; recommended: {}",
                                                        arbiter_name(d.recommended))
                                          : "recommended",
                     d.arbiter_reason);
  bool reads_action =
      std::any_of(d.terms.begin(), d.terms.end(), [](const Term& t) { return t.reads_action; });
  std::string count = with_separators(static_cast<std::uint64_t>(d.verification_states));
  std::string what = reads_action ? "state-action pairs" : "states";
  out += fmt::format("{:<12} {}\n", "proof", proof_summary(d));
  std::string checked =
      d.verification == VerificationMethod::enumeration
          ? fmt::format("checked      the modules' rewards sum to the reward on all {} {}", count,
                        what)
          : fmt::format(
                "tested       the modules' rewards sum to the reward on {} random {} and on {} "
                "states of a random walk checked group by group (seed {})",
                count, what,
                with_separators(static_cast<std::uint64_t>(d.verification_walk_states)),
                d.analysis_seed);
  out += checked + "\n";
  if (!d.warnings.empty()) {
    out += fmt::format("{:<12} {}\n", "warnings", d.warnings.size());
  }
  return out;
}

}  // namespace rewardc::analyzer
