// A module's table must fit in memory: an oversized one is an error, and the error names the
// sensors that make it large so that the spec's author knows what to shrink.
#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"
#include "analyzer/decompose/state_count.hpp"

namespace rewardc::analyzer::decompose_internal {

bool Decomposer::check_sizes() {
  bool ok = true;
  for (std::size_t i = 0; i < result_.modules.size(); ++i) {
    Module& m = result_.modules[i];
    std::uint64_t states = 1;
    bool overflow = false;
    for (const SensorUse& use : m.sensors) {
      auto size = static_cast<std::uint64_t>(
          model_.slots[static_cast<std::size_t>(use.slot)].domain.size());
      overflow = overflow || __builtin_mul_overflow(states, size, &states);
    }
    m.states = overflow ? 0 : states;
    if (m.family >= 0 && m.member > 0) {
      continue;  // a family's members have its first member's size
    }
    if (!overflow && states <= options_.max_states) {
      continue;
    }
    ok = false;
    // The term that reads the most of the state: the module's first term may be one that
    // reads little (`(x - x) * a` beside the needle over a, b, c and x that makes the size).
    Span where = model_.task_span;
    double widest = -1;
    for (std::int32_t t : m.terms) {
      double log2 = 0;
      for (SlotId r : term(t).reads) {
        log2 +=
            std::log2(static_cast<double>(model_.slots[static_cast<std::size_t>(r)].domain.size()));
      }
      if (log2 > widest) {
        widest = log2;
        where = term(t).span;
      }
    }
    std::string what =
        overflow ? "more than 2^64 states: its state index would not fit 64 bits"
                 : fmt::format("{} states, more than --max-states {} allows",
                               with_separators(states), with_separators(options_.max_states));
    grammar::Diagnostic& d =
        diagnostics_.error(where, fmt::format("the module of this term has {}", what));
    d.notes.push_back({std::nullopt, "its state is " + describe_state(m)});
    d.notes.push_back(
        {std::nullopt, overflow ? "split the term, or give its sensors smaller domains"
                                : "raise --max-states, or give these sensors smaller domains"});
  }
  return ok;
}

// `obst (9 elements, 3 values each)`, per sensor, the largest contribution first.
std::string Decomposer::describe_state(const Module& m) const {
  std::map<std::int32_t, std::pair<std::int64_t, double>> per_sensor;
  for (const SensorUse& use : m.sensors) {
    const Slot& slot = model_.slots[static_cast<std::size_t>(use.slot)];
    auto& [count, log2] = per_sensor[slot.sensor];
    ++count;
    log2 += std::log2(static_cast<double>(slot.domain.size()));
  }
  std::vector<std::pair<double, std::string>> parts;
  for (const auto& [sensor, info] : per_sensor) {
    const Sensor& s = model_.sensors[static_cast<std::size_t>(sensor)];
    std::string text = info.first == 1 ? fmt::format("{} ({} values)", s.name, s.domain.size())
                                       : fmt::format("{} ({} elements, {} values each)", s.name,
                                                     info.first, s.domain.size());
    parts.emplace_back(info.second, std::move(text));
  }
  std::stable_sort(parts.begin(), parts.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string text;
  for (const auto& [log2, part] : parts) {
    text += (text.empty() ? "" : ", ") + part;
  }
  return text;
}

}  // namespace rewardc::analyzer::decompose_internal
