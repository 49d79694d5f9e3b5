// What tests read off a Q-table as a whole: how many updates its rows received in all.
#pragma once

#include <cstdint>
#include <numeric>

#include <rewardc/q_table.hpp>

namespace rewardc::test {

inline std::uint64_t total_visits(const QTable& table) {
  const auto counts = table.visit_counts();
  return std::accumulate(counts.begin(), counts.end(), std::uint64_t{0});
}

}  // namespace rewardc::test
