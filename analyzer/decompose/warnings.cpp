// Signs of a likely mistake in the spec that do not stop the analysis: sensors nothing uses,
// latched sensors that mark no achievement, modules that gain nothing from decomposing.
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

void Decomposer::warn() {
  std::vector<bool> seen(model_.sensors.size(), false);
  std::vector<bool> read(model_.sensors.size(), false);
  for (const Module& m : result_.modules) {
    for (const SensorUse& use : m.sensors) {
      seen[static_cast<std::size_t>(model_.slots[static_cast<std::size_t>(use.slot)].sensor)] =
          true;
    }
  }
  for (const Term& t : result_.terms) {
    for (SlotId s : t.reads) {
      read[static_cast<std::size_t>(model_.slots[static_cast<std::size_t>(s)].sensor)] = true;
    }
  }
  for (std::size_t s = 0; s < model_.sensors.size(); ++s) {
    const Sensor& sensor = model_.sensors[s];
    if (!seen[s] && !read[s]) {
      warning(sensor.span,
              fmt::format("sensor '{}' is unused: no reward term reads it and no module "
                          "depends on it",
                          sensor.name));
    }
    if (sensor.latched && !read[s]) {
      warning(sensor.span, fmt::format("latched sensor '{}' is read by no reward term, so it "
                                       "marks no achievement",
                                       sensor.name));
    }
  }
  for (const Module& m : result_.modules) {
    if (m.family >= 0 && m.member > 0) {
      continue;
    }
    // With one module the report's first line already says the sizes are the same; the
    // warning is for the module that defeats a decomposition that splits the rest.
    if (result_.modules.size() > 1 && m.sensors.size() == model_.slots.size()) {
      std::string name =
          m.family >= 0 ? result_.families[static_cast<std::size_t>(m.family)].name : m.name;
      Span where = m.terms.empty() ? model_.task_span : term(m.terms[0]).span;
      warning(where, fmt::format("module '{}' sees every sensor: its table is as large as a "
                                 "monolithic one, so decomposing gains nothing for it",
                                 name));
    }
  }
}

}  // namespace rewardc::analyzer::decompose_internal
