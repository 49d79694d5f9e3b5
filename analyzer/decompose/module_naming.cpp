// The report, the diagnostics and the generated code refer to modules and families by name, so
// names are readable (a let's name, else the sensors read) and never shared.
#include <algorithm>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

std::string Decomposer::slot_list_name(
    const std::vector<SlotId>& slots,
    const std::function<std::string(std::size_t)>& element) const {
  // Whole sensors by their name, other elements one by one, at most three items.
  std::vector<std::string> items;
  for (std::size_t k = 0; k < slots.size();) {
    const Slot& slot = model_.slots[static_cast<std::size_t>(slots[k])];
    const Sensor& sensor = model_.sensors[static_cast<std::size_t>(slot.sensor)];
    std::size_t n = static_cast<std::size_t>(sensor.slot_count);
    if (sensor.slot_count > 1 && slots[k] == sensor.first_slot && k + n <= slots.size() &&
        slots[k + n - 1] == sensor.first_slot + sensor.slot_count - 1) {
      items.push_back(sensor.name);
      k += n;
    } else {
      items.push_back(element(k));
      ++k;
    }
  }
  std::string text;
  for (std::size_t k = 0; k < items.size() && k < 3; ++k) {
    text += (k > 0 ? ", " : "") + items[k];
  }
  if (items.size() > 3) {
    text += fmt::format(" and {} more", items.size() - 3);
  }
  return text;
}

void Decomposer::name_modules() {
  std::vector<std::string> family_names(result_.families.size());
  for (std::size_t f = 0; f < result_.families.size(); ++f) {
    Family& family = result_.families[f];
    const Module& first = result_.modules[static_cast<std::size_t>(family.first_module)];
    family.name = base_name(first, [&](std::size_t k) {
      return family_slot_name(model_, family, [&](std::int64_t m) {
        return result_.modules[static_cast<std::size_t>(family.first_module + m)].reward_slots[k];
      });
    });
  }
  std::map<std::string, int> used;
  for (Module& m : result_.modules) {
    if (m.name.empty()) {
      m.name = base_name(m, [&](std::size_t k) {
        return model_.slots[static_cast<std::size_t>(m.reward_slots[k])].name;
      });
    }
  }
  // Two modules never share a name: later ones get a number.
  for (Module& m : result_.modules) {
    int n = ++used[m.name];
    if (n > 1 && m.family < 0) {
      m.name += fmt::format(" ({})", n);
    }
  }
  for (Family& f : result_.families) {
    int n = ++used[f.name];
    if (n > 1) {
      f.name += fmt::format(" ({})", n);
    }
  }
}

std::string Decomposer::base_name(const Module& m,
                                  const std::function<std::string(std::size_t)>& element) const {
  if (!m.terms.empty() && std::all_of(m.terms.begin(), m.terms.end(), [&](std::int32_t t) {
        return term(t).let >= 0 && term(t).let == term(m.terms[0]).let;
      })) {
    return model_.lets[static_cast<std::size_t>(term(m.terms[0]).let)].name;
  }
  if (m.reward_slots.empty()) {
    return "action";
  }
  return slot_list_name(m.reward_slots, element);
}

}  // namespace rewardc::analyzer::decompose_internal
