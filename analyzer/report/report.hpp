// The decomposition report in the three forms `rewardc analyze` writes: text for people,
// JSON for tools (its schema is in docs/report.md) and DOT for a picture.
#pragma once

#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::analyzer {

std::string report_text(const Model& model, const Decomposition& decomposition,
                        const grammar::SourceFile& source);
std::string report_json(const Model& model, const Decomposition& decomposition,
                        const grammar::SourceFile& source);
std::string report_dot(const Model& model, const Decomposition& decomposition,
                       const grammar::SourceFile& source);

// What the reports say about one module or one family: the rows of the report.
struct ModuleView {
  const Module* module = nullptr;  // the module, or a family's first member
  const Family* family = nullptr;
  std::string name;
  std::vector<std::string> sensor_names;  // module->sensors[k], with the binder in a family
  std::vector<std::string> reward_names;  // module->reward_slots[k], likewise
  std::int32_t count = 1;                 // modules it stands for
};

// One view per family and per module outside a family, in module order.
std::vector<ModuleView> module_views(const Model& model, const Decomposition& decomposition);

// The chain of sensor k of a view, link by link, each by its rule: `visited[i] depends on
// x`, `light depends on light_dist, which depends on z`, `visited[i] has no 'depends on', so
// by default depends on x`.
std::string chain_text(const Model& model, const Decomposition& decomposition,
                       const ModuleView& view, std::size_t k);

// The chain of sensor k of a view, as names (with the binder in a family).
std::vector<std::string> chain_names(const Model& model, const Decomposition& decomposition,
                                     const ModuleView& view, std::size_t k);

// `every split is proved (10 modules by construction, ...)`: what the splits rest on, for
// every format.
std::string proof_summary(const Decomposition& decomposition);

// The slots that the module's pieces pin at a value other than their domain's lowest, sorted:
// what the report must name, since the lowest is the documented default.
std::vector<SlotId> moved_pins(const Model& model, const Decomposition& decomposition,
                               const Module& module);

// The text of a span in the source.
std::string span_text(const grammar::SourceFile& source, Span span);

}  // namespace rewardc::analyzer
