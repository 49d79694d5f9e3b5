#include "analyzer/report/report_sizes.hpp"

#include <cmath>

#include <fmt/format.h>

namespace rewardc::analyzer {

TableSizes table_sizes(const Model& model, const Decomposition& d) {
  TableSizes sizes;
  auto actions = static_cast<std::uint64_t>(model.actions.size());
  std::uint64_t total = 0;
  bool exact = true;
  double sum = 0;
  for (const Module& m : d.modules) {
    std::uint64_t entries = 0;
    exact = exact && !__builtin_mul_overflow(m.states, actions, &entries) &&
            !__builtin_add_overflow(total, entries, &total);
    sum += static_cast<double>(m.states) * static_cast<double>(actions);
  }
  if (exact) {
    sizes.modular_entries = StateCount(total);
  } else {
    sizes.modular_entries = StateCount(std::uint64_t{1} << 63);
    sizes.modular_entries *= StateCount(2);  // past 64 bits; only the logarithm is kept
  }
  sizes.monolithic_entries = d.monolithic_states;
  sizes.monolithic_entries *= actions;
  double modular_log2 = exact ? std::log2(static_cast<double>(total)) : std::log2(sum);
  sizes.ratio_log2 = sizes.monolithic_entries.log2() - modular_log2;
  return sizes;
}

std::string ratio_text(double ratio_log2) {
  if (ratio_log2 > 60) {
    return fmt::format("2^{:.1f}x smaller", ratio_log2);
  }
  double ratio = std::exp2(ratio_log2);
  // What would print as "1.0x smaller" or "1.0x larger" is neither.
  if (std::fabs(ratio - 1) < 0.05) {
    return "the same size";
  }
  if (ratio >= 1) {
    return ratio >= 10 ? fmt::format("{}x smaller",
                                     with_separators(static_cast<std::uint64_t>(std::floor(ratio))))
                       : fmt::format("{:.1f}x smaller", ratio);
  }
  return fmt::format("{:.1f}x larger", 1 / ratio);
}

}  // namespace rewardc::analyzer
