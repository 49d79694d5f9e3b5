// An approximate decomposition's residual pairs as constexpr data, and preactivate(), which starts
// an agent with their merged modules active.
#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

// An approximate decomposition's residual pairs (docs/merging.md, "Pre-activation"), as data
// and a function that pre-activates an agent with them: the same runtime function, over the
// same regions, as `rewardc run --preactivate`, so both start alike bit for bit. Nothing
// without residual pairs, so that other headers are as before.
void write_residual_data(const HeaderContext& h, std::string& out) {
  if (h.residual_pairs.empty()) {
    return;
  }
  auto list = [](const auto& values, const char* suffix) {
    std::string text;
    for (std::size_t i = 0; i < values.size(); ++i) {
      text += fmt::format("{}{}{}", i == 0 ? "" : ", ", values[i], suffix);
    }
    return text;
  };
  out +=
      "// The approximate decomposition's residual pairs: per pair its two modules, their\n"
      "// sensors' slots, and the region where the residual is not zero (mixed-radix indices\n"
      "// over the pair's slots, the last fastest). An agent pre-activated with them starts "
      "with\n"
      "// those merged modules active there, as `rewardc run --preactivate` does.\n"
      "namespace residual {\n";
  for (std::size_t i = 0; i < h.residual_pairs.size(); ++i) {
    const analyzer::ResidualPairRegion& r = h.residual_pairs[i];
    out += fmt::format(
        "// Split {}, pair {}: modules {} and {}.\n"
        "inline constexpr std::array<std::int32_t, {}> first_sensors_{}{{{}}};\n"
        "inline constexpr std::array<std::int32_t, {}> second_sensors_{}{{{}}};\n"
        "inline constexpr std::array<std::int32_t, {}> slots_{}{{{}}};\n"
        "inline constexpr std::array<std::uint64_t, {}> region_{}{{{}}};\n",
        r.split, r.pair, r.modules[0], r.modules[1], r.first_sensors.size(), i,
        list(r.first_sensors, ""), r.second_sensors.size(), i, list(r.second_sensors, ""),
        r.slots.size(), i, list(r.slots, ""), r.region.size(), i, list(r.region, "ULL"));
  }
  out += fmt::format(
      "}}  // namespace residual\n\n"
      "inline constexpr std::array<rewardc::ResidualRegion, {}> residual_regions{{{{\n",
      h.residual_pairs.size());
  for (std::size_t i = 0; i < h.residual_pairs.size(); ++i) {
    const analyzer::ResidualPairRegion& r = h.residual_pairs[i];
    out += fmt::format(
        "    {{{}, {}, residual::first_sensors_{}, residual::second_sensors_{}, "
        "residual::slots_{},\n     residual::region_{}, {}}},\n",
        r.modules[0], r.modules[1], i, i, i, i, double_literal(r.max_abs));
  }
  out +=
      "}};\n\n"
      "// Pre-activates the residual pairs' merged modules in `agent` (made with merging on),\n"
      "// between episodes: each pair whose states fit what the bound on merged states leaves,\n"
      "// in order; the outcomes say which were skipped.\n"
      "inline std::vector<rewardc::PreactivationOutcome> preactivate(Agent& agent) {\n"
      "  return rewardc::preactivate_residuals(agent, "
      "std::span<const rewardc::ResidualRegion>(residual_regions));\n"
      "}\n\n";
}

}  // namespace rewardc::codegen
