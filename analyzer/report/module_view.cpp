#include <algorithm>

#include <fmt/format.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/report/report.hpp"

namespace rewardc::analyzer {

std::vector<ModuleView> module_views(const Model& model, const Decomposition& d) {
  std::vector<ModuleView> views;
  for (const Module& m : d.modules) {
    if (m.family >= 0 && m.member > 0) {
      continue;
    }
    ModuleView& v = views.emplace_back();
    v.module = &m;
    if (m.family >= 0) {
      const Family& f = d.families[static_cast<std::size_t>(m.family)];
      const Module& second = d.modules[static_cast<std::size_t>(f.first_module + 1)];
      const std::string& binder = model.binders[static_cast<std::size_t>(f.binder)].name;
      v.family = &f;
      v.name = f.name;
      v.count = f.size;
      for (std::size_t k = 0; k < m.sensors.size(); ++k) {
        v.sensor_names.push_back(
            family_slot_name(model, m.sensors[k].slot, second.sensors[k].slot, binder, f.low));
      }
      for (std::size_t k = 0; k < m.reward_slots.size(); ++k) {
        v.reward_names.push_back(
            family_slot_name(model, m.reward_slots[k], second.reward_slots[k], binder, f.low));
      }
    } else {
      v.name = m.name;
      for (const SensorUse& use : m.sensors) {
        v.sensor_names.push_back(model.slots[static_cast<std::size_t>(use.slot)].name);
      }
      for (SlotId s : m.reward_slots) {
        v.reward_names.push_back(model.slots[static_cast<std::size_t>(s)].name);
      }
    }
  }
  return views;
}

std::vector<std::string> chain_names(const Model& model, const Decomposition&,
                                     const ModuleView& view, std::size_t k) {
  std::vector<std::string> names;
  const Module& m = *view.module;
  for (SlotId s : m.sensors[k].chain) {
    auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                           [&](const SensorUse& use) { return use.slot == s; });
    if (it != m.sensors.end()) {
      names.push_back(view.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())]);
    } else {
      names.push_back(model.slots[static_cast<std::size_t>(s)].name);
    }
  }
  return names;
}

std::string chain_text(const Model& model, const Decomposition& d, const ModuleView& view,
                       std::size_t k) {
  const std::vector<SlotId>& chain = view.module->sensors[k].chain;
  std::vector<std::string> names = chain_names(model, d, view, k);
  std::string text;
  for (std::size_t link = 0; link + 1 < chain.size(); ++link) {
    // A link follows the clause of the slot it starts from, or the default when it has none.
    const Slot& from = model.slots[static_cast<std::size_t>(chain[link])];
    bool clause = model.sensors[static_cast<std::size_t>(from.sensor)].has_depends;
    text += link == 0 ? names[link] : ", which";
    text += clause
                ? fmt::format(" depends on {}", names[link + 1])
                : fmt::format(" has no 'depends on', so by default depends on {}", names[link + 1]);
  }
  return text;
}

std::string span_text(const grammar::SourceFile& source, Span span) {
  const std::string& text = source.text();
  std::uint32_t end = std::min<std::uint32_t>(span.end, static_cast<std::uint32_t>(text.size()));
  std::uint32_t begin = std::min(span.begin, end);
  std::string result;
  bool space = false;
  // Collapses line breaks and runs of blanks, so a multi-line term reads as one line.
  for (std::uint32_t i = begin; i < end; ++i) {
    char c = text[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = !result.empty();
      continue;
    }
    if (space) {
      result += ' ';
      space = false;
    }
    result += c;
  }
  return result;
}

std::vector<SlotId> moved_pins(const Model& model, const Decomposition& d, const Module& m) {
  std::vector<SlotId> slots;
  for (const Piece& p : m.pieces) {
    for (SlotId s : p.pinned) {
      auto i = static_cast<std::size_t>(s);
      if (d.pin_values[i] != model.slots[i].domain.low) {
        slots.push_back(s);
      }
    }
  }
  std::sort(slots.begin(), slots.end());
  slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
  return slots;
}

}  // namespace rewardc::analyzer
