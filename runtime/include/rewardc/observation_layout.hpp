// The contract between an environment and an agent: the sensors of a flat observation, in
// slot order, with their domain sizes. Agents check it when they are built.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rewardc {

struct SensorLayout {
  std::string name;         // `visited[3]`
  std::int64_t values = 0;  // domain size: the slot holds 0 .. values-1 after its offset
  std::int32_t lowest = 0;  // the smallest value the slot holds
};

using ObservationLayout = std::vector<SensorLayout>;

// Why `actual` cannot feed an agent built for `expected`, naming the first sensor that
// differs; nothing when they agree.
inline std::optional<std::string> layout_mismatch(const ObservationLayout& expected,
                                                  const ObservationLayout& actual) {
  auto describe = [](const SensorLayout& s) {
    return "'" + s.name + "' (" + std::to_string(s.lowest) + " .. " +
           std::to_string(s.lowest + s.values - 1) + ")";
  };
  std::size_t common = expected.size() < actual.size() ? expected.size() : actual.size();
  for (std::size_t i = 0; i < common; ++i) {
    const SensorLayout& e = expected[i];
    const SensorLayout& a = actual[i];
    if (e.name != a.name || e.values != a.values || e.lowest != a.lowest) {
      return "observation slot " + std::to_string(i) + ": the agent expects " + describe(e) +
             ", the environment provides " + describe(a);
    }
  }
  if (expected.size() != actual.size()) {
    return "the agent expects " + std::to_string(expected.size()) +
           " observation slots, the environment provides " + std::to_string(actual.size());
  }
  return std::nullopt;
}

}  // namespace rewardc
