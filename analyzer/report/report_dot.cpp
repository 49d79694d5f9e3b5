// The DOT report: sensors and modules as a graph, edges saying why a module sees a sensor, and
// dashed edges between modules that are merge candidates; an approximate decomposition's fitted
// modules dashed, in one cluster per split that names its residual.
#include <algorithm>
#include <map>

#include <fmt/format.h>

#include "analyzer/decompose/payment_rules.hpp"
#include "analyzer/report/approximation_view.hpp"
#include "analyzer/report/merge_view.hpp"
#include "analyzer/report/report.hpp"

namespace rewardc::analyzer {

namespace {

std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\n') {
      out += "\\n";  // DOT's line break inside a label
      continue;
    }
    if (c == '"' || c == '\\') {
      out += '\\';
    }
    out += c;
  }
  return out + "\"";
}

}  // namespace

std::string report_dot(const Model& model, const Decomposition& d,
                       const grammar::SourceFile& source) {
  std::string out = fmt::format("digraph {} {{\n  rankdir=LR;\n", quoted(model.task));
  out += "  node [fontname=\"Helvetica\"];\n";
  std::string label = proof_summary(d);
  label += "\nepisode: " + termination_text(model, source);
  if (std::any_of(d.modules.begin(), d.modules.end(),
                  [](const Module& m) { return m.achievement; })) {
    label += "\nachievements: " + achievement_payment(model, d).rule;
  }
  if (d.constant_offset != 0) {
    label += fmt::format("\nconstant terms {}: {}", d.constant_offset, constant_payment(d).rule);
  }
  out += fmt::format("  label={};\n", quoted(label));
  std::map<std::string, int> sensor_ids;
  std::string edges;
  std::string nodes;
  int module_id = 0;
  // Per split, the boxes of its fitted modules.
  std::map<std::int32_t, std::vector<int>> split_boxes;
  for (const ModuleView& v : module_views(model, d)) {
    const Module& m = *v.module;
    std::string label = v.count > 1
                            ? fmt::format("{}\n{} modules x {} states", v.name, v.count, m.states)
                            : fmt::format("{}\n{} states", v.name, m.states);
    // A fitted term's span is its group's, so a fitted box quotes no term.
    const Term* fitted = fitted_term(d, m);
    if (fitted != nullptr) {
      split_boxes[fitted->fitted_split].push_back(module_id);
      nodes += fmt::format("  m{} [shape=box, style=dashed, label={}];\n", module_id,
                           quoted(label + "\nfitted (approximate)"));
    }
    std::vector<TermLine> lines =
        fitted == nullptr ? term_lines(model, d, source, v) : std::vector<TermLine>{};
    for (std::size_t k = 0; k < lines.size() && k < shown_term_lines; ++k) {
      label += "\n" + term_line_text(lines[k]);
    }
    if (lines.size() > shown_term_lines) {
      label += fmt::format("\nand {} more", lines.size() - shown_term_lines);
    }
    if (fitted == nullptr) {
      nodes += fmt::format("  m{} [shape=box, style=bold, label={}];\n", module_id, quoted(label));
    }
    for (std::size_t k = 0; k < m.sensors.size(); ++k) {
      const std::string& name = v.sensor_names[k];
      auto [it, fresh] = sensor_ids.emplace(name, static_cast<int>(sensor_ids.size()));
      if (fresh) {
        nodes += fmt::format("  s{} [shape=ellipse, label={}];\n", it->second, quoted(name));
      }
      // A sensor that is one member's reward and the others' dependency is drawn as the
      // dependency it is for most of them, and labelled so.
      const Why reason = v.why[k];
      const char* style = reason == Why::reward    ? "solid"
                          : reason == Why::depends ? "dashed"
                                                   : "dotted";
      const std::string why =
          v.reward_of[k] != nullptr
              ? "reward for " + member_binding_text(model, d, *v.reward_of[k]) +
                    (reason == Why::depends ? ", else depends" : ", else default")
          : reason == Why::reward  ? "reward"
          : reason == Why::depends ? "depends"
                                   : "default";
      edges += fmt::format("  s{} -> m{} [style={}, label={}];\n", it->second, module_id, style,
                           quoted(why));
    }
    ++module_id;
  }
  // Merge candidates join module boxes (a family's box to itself for two of its members). They
  // leave the layout alone: it reads left to right, from sensors to modules.
  for (const MergeView& v : merge_views(model, d)) {
    edges += fmt::format(
        "  m{} -> m{} [dir=none, style=dashed, color=\"firebrick\", constraint=false, "
        "label={}];\n",
        v.views[0], v.views[1],
        quoted(fmt::format("merge: {} states\n{}", v.candidate->states.text(),
                           merge_reasons_text(v))));
  }
  // A cluster per applied split around its parts' boxes, naming what the fit costs.
  for (const auto& [index, boxes] : split_boxes) {
    const ApproximateSplit& split = d.approximation.splits[static_cast<std::size_t>(index)];
    nodes += fmt::format(
        "  subgraph cluster_split{} {{\n    style=dashed;\n    label={};\n", index,
        quoted(fmt::format("approximate split of {}\nresidual {}{}, RMS {}", split.group,
                           split.sampled ? "on the sampled states " : "up to ",
                           fit_number(split.residual.max_abs), fit_number(split.residual.rms))));
    for (int box : boxes) {
      nodes += fmt::format("    m{};\n", box);
    }
    nodes += "  }\n";
  }
  return out + nodes + edges + "}\n";
}

}  // namespace rewardc::analyzer
