// The JSON report; docs/report.md documents every field, and changes to it are additions.
#include <algorithm>
#include <optional>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/report/approximation_view.hpp"
#include "analyzer/report/merge_view.hpp"
#include "analyzer/report/report.hpp"
#include "analyzer/report/report_sizes.hpp"

namespace rewardc::analyzer {

namespace {

using Json = nlohmann::ordered_json;

// Exact counts are numbers; counts past 64 bits are strings such as "about 2^100008.6".
Json count_json(const StateCount& count) {
  if (count.exact()) {
    return count.value();
  }
  return count.text();
}

Json location_json(const grammar::SourceFile& source, Span span) {
  grammar::LineColumn at = source.locate(span.begin);
  return Json{{"line", at.line}, {"column", at.column}};
}

const char* why_name(Why why) {
  switch (why) {
    case Why::reward:
      return "reward";
    case Why::depends:
      return "depends";
    case Why::by_default:
      return "default";
  }
  return "";
}

const char* split_name(SplitMethod method) {
  switch (method) {
    case SplitMethod::syntactic:
      return "syntactic";
    case SplitMethod::exact:
      return "exact";
    case SplitMethod::classes:
      return "classes";
    case SplitMethod::randomized:
      return "randomized";
    case SplitMethod::unproved:
      return "unproved";
    case SplitMethod::too_large:
      return "too_large";
    case SplitMethod::not_finite:
      return "not_finite";
    case SplitMethod::approximate:
      return "approximate";
    case SplitMethod::transition:
      return "transition";
  }
  return "";
}

const char* sign_name(SignClass sign) {
  switch (sign) {
    case SignClass::non_negative:
      return "non_negative";
    case SignClass::non_positive:
      return "non_positive";
    case SignClass::mixed:
      return "mixed";
    case SignClass::undecided:
      return "undecided";
  }
  return "";
}

std::string domain_text(const Model& model, const Domain& d) {
  switch (d.kind) {
    case DomainKind::boolean:
      return "bool";
    case DomainKind::integer:
      return fmt::format("{} .. {}", d.low, d.high);
    case DomainKind::enumeration:
      return fmt::format(
          "{{{}}}",
          fmt::join(model.enumerations[static_cast<std::size_t>(d.enumeration)].members, ", "));
  }
  return "";
}

Json term_lines_json(const grammar::SourceFile& source, const std::vector<TermLine>& lines) {
  Json terms = Json::array();
  for (const TermLine& line : lines) {
    Json entry = location_json(source, line.span);
    entry["text"] = line.text;
    entry["factor"] = line.factor;
    Json binders = Json::array();
    for (const BinderRange& b : line.binders) {
      binders.push_back(Json{{"name", b.name}, {"lo", b.lo}, {"hi", b.hi}});
    }
    entry["binders"] = std::move(binders);
    entry["count"] = line.count;
    terms.push_back(std::move(entry));
  }
  return terms;
}

Json slots_json(const Model& model, const std::vector<SlotId>& slots) {
  Json out = Json::array();
  for (SlotId s : slots) {
    out.push_back(Json{{"name", model.slots[static_cast<std::size_t>(s)].name}, {"id", s}});
  }
  return out;
}

// `{"a": "true", "c": "2"}`: an assignment by slot name, each value as the spec writes it.
Json assignment_json(const Model& model,
                     const std::vector<std::pair<SlotId, std::int32_t>>& assignment) {
  Json out = Json::object();
  for (auto [slot, value] : assignment) {
    out[model.slots[static_cast<std::size_t>(slot)].name] = model.format_value(slot, value);
  }
  return out;
}

// Region indices listed at most per residual pair; past it only `region_size` is given, since
// a pair of large parts can have millions.
constexpr std::size_t listed_region = 4096;

// `approximation`: null for the exact analysis, else every field of every split.
Json approximation_json(const Model& model, const Decomposition& d,
                        const grammar::SourceFile& source) {
  if (!d.approximation.enabled) {
    return nullptr;
  }
  ApproximationCounts counts = approximation_counts(d);
  Json out;
  out["enabled"] = true;
  out["proved"] = counts.fitted_modules == 0;
  out["summary"] = approximation_heading(d);
  out["fitted_modules"] = counts.fitted_modules;
  out["applied"] = counts.applied;
  out["max_abs"] = counts.max_abs;
  // Whether max_abs bounds the residual on every state (every applied split enumerated), or is
  // only what sampled states showed.
  out["max_abs_sampled"] = counts.sampled;
  out["fit_constant"] = counts.constant;
  Json weights = Json::array();
  for (const FitWeight& w : d.approximation.weights) {
    weights.push_back(Json{{"text", w.text},
                           {"weight", w.weight},
                           {"assignment", assignment_json(model, w.assignment)}});
  }
  out["weights"] = std::move(weights);
  Json splits = Json::array();
  for (const ApproximateSplit& split : d.approximation.splits) {
    Json entry;
    entry["group"] = split.group;
    entry["exact_module"] = split.exact_module;
    entry["terms"] = term_lines_json(source, split_term_lines(model, d, source, split));
    entry["term_indices"] = split.terms;
    entry["slots"] = slots_json(model, split.slots);
    entry["rule"] = split.rule;
    Json parts = Json::array();
    for (const FittedPart& part : split.parts) {
      parts.push_back(Json{
          {"slots", slots_json(model, part.slots)},
          {"values", part.values},
          {"range", Json::array({part.low, part.high})},
          {"module", part.module >= 0 ? Json(d.modules[static_cast<std::size_t>(part.module)].name)
                                      : Json(nullptr)},
          {"module_index", part.module >= 0 ? Json(part.module) : Json(nullptr)},
          {"const_array", part.const_array >= 0 ? Json(part.const_array) : Json(nullptr)}});
    }
    entry["parts"] = std::move(parts);
    entry["constant"] = split.constant;
    entry["sampled"] = split.sampled;
    entry["fitted_states"] = split.fitted_states;
    entry["domain_states"] = count_json(split.domain_states);
    entry["domain_states_log2"] = split.domain_states.log2();
    entry["seed"] = split.seed;
    const Residual& r = split.residual;
    entry["residual"] = Json{{"max_abs", r.max_abs},
                             {"rms", r.rms},
                             {"nonzero", r.nonzero},
                             {"nonzero_share", r.nonzero_share},
                             {"worst", assignment_json(model, worst_assignment(split))},
                             {"worst_value", r.worst_value},
                             {"common", assignment_json(model, r.common)},
                             {"where", r.where}};
    entry["exact_states"] = split.exact_states;
    entry["split_states"] = split.split_states;
    entry["saved_states"] = saved_states(split);
    entry["applied"] = split.applied;
    entry["not_applied"] = split.applied ? Json(nullptr) : Json(split.not_applied);
    Json pairs = Json::array();
    for (const ResidualPair& pair : split.pairs) {
      pairs.push_back(
          Json{{"parts", pair.parts},
               {"slots", slots_json(model, pair.slots)},
               {"region_size", pair.region.size()},
               {"region", pair.region.size() <= listed_region ? Json(pair.region) : Json(nullptr)},
               {"max_abs", pair.max_abs}});
    }
    entry["pairs"] = std::move(pairs);
    splits.push_back(std::move(entry));
  }
  out["splits"] = std::move(splits);
  return out;
}

}  // namespace

std::string report_json(const Model& model, const Decomposition& d,
                        const grammar::SourceFile& source) {
  Json out;
  out["task"] = model.task;
  Json sensors = Json::array();
  for (const Sensor& s : model.sensors) {
    Json dims = Json::array();
    for (const Dimension& dim : s.dimensions) {
      dims.push_back(Json{{"low", dim.low}, {"high", dim.high}});
    }
    sensors.push_back(Json{{"name", s.name},
                           {"domain", domain_text(model, s.domain)},
                           {"values", s.domain.size()},
                           {"dimensions", dims},
                           {"elements", s.slot_count},
                           {"latched", s.latched},
                           {"static", s.is_static},
                           {"depends_on", s.has_depends}});
  }
  out["sensors"] = sensors;
  Json actions = Json::array();
  for (const Action& a : model.actions) {
    actions.push_back(a.name);
  }
  out["actions"] = actions;

  Json modules = Json::array();
  for (const ModuleView& v : module_views(model, d)) {
    const Module& m = *v.module;
    Json module;
    module["name"] = v.name;
    module["family_size"] = v.count;
    // `binders[]`: a family's axes, outermost first (members numbered with the last fastest);
    // `binder`, as before there were several: a 1-D family's one axis, else null.
    Json binders = Json::array();
    if (v.family != nullptr) {
      for (const FamilyAxis& axis : v.family->axes) {
        binders.push_back(Json{{"name", model.binders[static_cast<std::size_t>(axis.binder)].name},
                               {"lo", axis.low},
                               {"hi", axis.high}});
      }
    }
    module["binder"] = binders.size() == 1 ? binders[0] : Json(nullptr);
    module["binders"] = std::move(binders);
    module["reward_sensors"] = v.reward_names;
    Json seen = Json::array();
    for (std::size_t k = 0; k < m.sensors.size(); ++k) {
      Json use{{"name", v.sensor_names[k]}, {"why", why_name(v.why[k])}};
      if (v.reward_of[k] != nullptr) {
        // One member's reward, the others' dependency (`why`): which member.
        use["reward_of"] = member_binding_text(model, d, *v.reward_of[k]);
      } else if (m.sensors[k].why != Why::reward) {
        use["chain"] = chain_names(model, d, v, k);
      }
      seen.push_back(std::move(use));
    }
    module["sensors"] = seen;
    module["reads_action"] = m.reads_action;
    // The sensors its reward also reads on the previous observation (prev, became): each is
    // among its sensors, so its state before a transition holds them.
    Json previous = Json::array();
    for (SlotId slot : m.previous_slots) {
      auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                             [&](const SensorUse& u) { return u.slot == slot; });
      previous.push_back(v.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())]);
    }
    module["previous_sensors"] = std::move(previous);
    module["states"] = m.states;
    module["table_entries"] = m.states * model.actions.size();
    module["table_bytes"] = m.states * model.actions.size() * 4;
    module["reward_range"] = Json::array({v.reward_low, v.reward_high});
    // Null when every member has the family's range; else the members at its two ends.
    if (v.ranges_differ) {
      auto member = [&](const Module& x) {
        return Json{{"binders", member_binding_text(model, d, x)},
                    {"reward_range", Json::array({x.reward_low, x.reward_high})}};
      };
      module["member_ranges"] = Json{{"lowest", member(*v.lowest)},
                                     {"highest", member(*v.highest)},
                                     {"narrowest", member(*v.narrowest)}};
    } else {
      module["member_ranges"] = nullptr;
    }
    module["range_method"] = m.range_method == RangeMethod::enumeration ? "enumeration"
                             : m.range_method == RangeMethod::classes   ? "classes"
                                                                        : "interval";
    module["sign"] = sign_name(v.sign);
    // Beside an enclosure, the rewards seen at points of its state space (reachable or not), which
    // prove its sign where the enclosure cannot.
    module["reward_seen"] =
        range_exact(m) ? Json(nullptr) : Json::array({m.seen_low + 0.0, m.seen_high + 0.0});
    module["achievement"] = m.achievement;
    if (m.achievement) {
      auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                             [&](const SensorUse& u) { return u.slot == m.achievement_slot; });
      module["achievement_sensor"] =
          v.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())];
      module["achievement_paid"] = m.achievement_pays_once ? "once" : "latched";
    }
    if (m.relabel_slot >= 0) {
      auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                             [&](const SensorUse& u) { return u.slot == m.relabel_slot; });
      module["relabel_sensor"] = v.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())];
    } else {
      module["relabel_sensor"] = nullptr;
    }
    if (!m.achievement_refusal.empty()) {
      module["achievement_refusal"] = m.achievement_refusal;
    }
    module["relabel_refusal"] = m.relabel_refusal.empty() ? Json(nullptr) : Json(m.relabel_refusal);
    // A fitted module's split method is `approximate`, which decides nothing.
    const Term* fitted = fitted_term(d, m);
    module["fitted"] = fitted != nullptr;
    module["fitted_part"] =
        fitted != nullptr ? Json{{"split", fitted->fitted_split}, {"part", fitted->fitted_part}}
                          : Json(nullptr);
    module["split"] = Json{{"method", split_name(m.split)},
                           {"decided", split_decided(m.split)},
                           {"samples", m.split_samples},
                           {"parts", m.split_parts},
                           {"rounding_bound", m.split_rounding_bound}};
    Json pins = Json::array();
    for (SlotId s : moved_pins(model, d, m)) {
      pins.push_back(Json{{"sensor", model.slots[static_cast<std::size_t>(s)].name},
                          {"value", d.pin_values[static_cast<std::size_t>(s)]}});
    }
    if (!pins.empty()) {
      module["split"]["pins"] = std::move(pins);
    }
    // A fitted term's span is its group's, which the split quotes; the module quotes nothing.
    module["terms"] = fitted != nullptr ? Json::array()
                                        : term_lines_json(source, term_lines(model, d, source, v));
    modules.push_back(std::move(module));
  }
  out["modules"] = modules;

  TableSizes sizes = table_sizes(model, d);
  out["modular"] = Json{{"modules", d.modules.size()},
                        {"families", d.families.size()},
                        {"entries", count_json(sizes.modular_entries)}};
  out["monolithic"] = Json{{"states", count_json(d.monolithic_states)},
                           {"states_log2", d.monolithic_states.log2()},
                           {"entries", count_json(sizes.monolithic_entries)}};
  out["ratio_log2"] = d.modules.empty() ? Json(nullptr) : Json(sizes.ratio_log2);
  {
    Json termination;
    switch (model.termination_kind) {
      case Model::Termination::undeclared:
        termination["declared"] = "undeclared";
        break;
      case Model::Termination::never:
        termination["declared"] = "never";
        break;
      case Model::Termination::when:
        termination["declared"] = "when";
        termination["condition"] = span_text(source, model.node(model.termination).span);
        termination["slots"] = slots_json(model, model.termination_slots);
        break;
    }
    out["termination"] = std::move(termination);
  }
  if (std::any_of(d.modules.begin(), d.modules.end(),
                  [](const Module& m) { return m.achievement; })) {
    const PaymentRule payment = achievement_payment(model, d);
    out["achievement_payment"] = Json{{"exact", payment.exact}, {"rule", payment.rule}};
  }
  out["constant_offset"] = d.constant_offset;
  if (d.constant_offset != 0) {
    const PaymentRule payment = constant_payment(d);
    out["constant_payment"] =
        Json{{"exact", payment.exact},
             {"rule", payment.rule},
             {"payer", d.constant_payer >= 0
                           ? Json(d.modules[static_cast<std::size_t>(d.constant_payer)].name)
                           : Json(nullptr)}};
  }
  out["arbiter"] = Json{{"recommended", arbiter_name(d.recommended)},
                        {"reason", d.arbiter_reason},
                        {"chosen", arbiter_name(d.arbiter)},
                        {"overridden", d.arbiter_overridden}};
  Json merge = Json::array();
  for (const MergeView& v : merge_views(model, d)) {
    const MergeCandidate& c = *v.candidate;
    Json reasons = Json::array();
    for (MergeReason r : c.reasons) {
      reasons.push_back(merge_reason_name(r));
    }
    Json values = Json::array();
    // Per side: null outside a family, the value for a 1-D family, else one value per axis.
    for (const std::vector<std::int32_t>& value : v.binder_values) {
      values.push_back(value.empty()       ? Json(nullptr)
                       : value.size() == 1 ? Json(value[0])
                                           : Json(value));
    }
    merge.push_back(Json{{"modules", v.sides},
                         {"within_family", c.within_family},
                         {"pairs", c.pairs},
                         {"binder_values", values},
                         {"reasons", reasons},
                         {"shared_sensors", v.shared},
                         {"discarded", v.discarded},
                         {"sensors", v.sensors},
                         {"states", count_json(c.states)},
                         {"states_log2", c.states.log2()}});
  }
  out["merge_candidates"] = merge;
  out["merge_candidate_count"] = d.merge_candidate_count;
  out["merge_candidates_skipped"] = d.merge_candidates_skipped;
  out["proof"] = proof_summary(d);
  out["approximation"] = approximation_json(model, d, source);
  out["verification"] = Json{
      {"method", d.verification == VerificationMethod::enumeration ? "enumeration" : "sampling"},
      // Enumeration checks every state; sampling only tests, and proves nothing.
      {"claim", d.verification == VerificationMethod::enumeration ? "checked" : "tested"},
      {"states", d.verification_states},
      // With prev, each one a transition: the state reached and the previous values read.
      {"over_transitions", d.verification_over_transitions},
      {"walk_states", d.verification_walk_states},
      {"largest_difference", d.verification_largest_difference},
      {"rounding_bound", d.verification_rounding_bound},
      {"seed", d.analysis_seed}};
  // The approximate pass checks the fitted tables instead (approximate_check_text), and the
  // exact analysis's counts are not carried over: no field may claim them.
  if (d.approximation.enabled) {
    bool fitted = approximation_counts(d).fitted_modules > 0;
    out["verification"] = Json{{"method", fitted ? "fitted_tables" : "none"},
                               {"claim", fitted ? "checked" : "none"},
                               {"states", 0},
                               {"walk_states", 0},
                               {"entries", fitted_entries(d)},
                               {"seed", d.analysis_seed},
                               {"text", approximate_check_text(d)}};
  }
  Json warnings = Json::array();
  for (const Warning& w : d.warnings) {
    Json entry{{"message", w.message}};
    if (w.span) {
      entry.update(location_json(source, *w.span));
    }
    warnings.push_back(std::move(entry));
  }
  out["warnings"] = warnings;
  return out.dump(2) + "\n";
}

}  // namespace rewardc::analyzer
