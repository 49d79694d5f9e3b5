// The module structs: one per lone module or whole family, with its state index, reward and reward
// range as the runtime's StaticModuleWithRange reads them.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "analyzer/decompose/payment_rules.hpp"
#include "codegen/family_members.hpp"
#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

using analyzer::Module;
using analyzer::SlotId;

namespace {

std::string index_code(const HeaderContext& h, const Module& m, const analyzer::Family* family) {
  if (m.sensors.empty()) {
    return "0";
  }
  std::string text;
  for (std::size_t k = 0; k < m.sensors.size(); ++k) {
    SlotId s = m.sensors[k].slot;
    const analyzer::Domain& domain = h.model.slots[static_cast<std::size_t>(s)].domain;
    std::string offset = family == nullptr ? std::string() : offset_code(*family, k);
    std::string at = offset.empty()
                         ? fmt::format("obs[{}]", s)
                         : fmt::format("obs[static_cast<std::size_t>({} + {})]", s, offset);
    std::string digit = fmt::format("static_cast<std::uint64_t>({} - {})", at, domain.low);
    text = k == 0 ? digit : fmt::format("({} * {}ULL + {})", text, domain.size(), digit);
  }
  return text;
}

// The pieces add left to right, `((p0 + p1) + p2) ...`, as the agent sums them. Written
// opening parentheses first, so that a module of 10^5 pieces is linear work, not a copy of
// the growing text per piece (which took 12 s for one such module).
std::string reward_code(HeaderContext& h, std::size_t first, const analyzer::Family* family) {
  const Module& m = h.d.modules[first];
  std::int64_t size = family == nullptr ? 1 : family->size;
  std::string reward;
  try {
    if (m.pieces.size() > 1) {
      reward.assign(m.pieces.size() - 1, '(');
    }
    for (std::size_t p = 0; p < m.pieces.size(); ++p) {
      std::vector<const std::vector<SlotId>*> pins;
      for (std::int64_t k = 0; k < size; ++k) {
        pins.push_back(&h.d.modules[first + static_cast<std::size_t>(k)].pieces[p].pinned);
      }
      const analyzer::Term& term = h.d.terms[static_cast<std::size_t>(m.pieces[p].term)];
      std::string text = h.emitter.piece(term, m.pieces[p], family, pins);
      if (p == 0) {
        reward += text;
      } else {
        reward += " + ";
        reward += text;
        reward += ')';
      }
    }
  } catch (const std::length_error& e) {
    // Not reached from the analysis: a term long enough to hit the unroll limit makes its
    // group too large to split, and only split terms are unrolled.
    std::optional<analyzer::Span> where;
    if (!m.terms.empty()) {
      where = h.d.terms[static_cast<std::size_t>(m.terms[0])].span;
    }
    throw CodegenError(where, e.what());
  }
  if (m.pieces.empty()) {
    reward = "0.0";
  }
  return reward;
}

// The slots a module reads on the observation before the transition, by name: a family's first
// and last members', as the header's other comments name members.
std::string previous_slots_comment(const HeaderContext& h, std::size_t first,
                                   const analyzer::Family* family) {
  auto names = [&](const Module& m) {
    std::vector<std::string> slots;
    for (SlotId s : m.previous_slots) {
      slots.push_back(h.model.slots[static_cast<std::size_t>(s)].name);
    }
    return fmt::format("{}", fmt::join(slots, ", "));
  };
  const Module& m = h.d.modules[first];
  if (family == nullptr || family->size == 1) {
    return fmt::format(
        "  // Reads {} on the observation before the transition too (prev, became).\n", names(m));
  }
  const Module& last = h.d.modules[first + static_cast<std::size_t>(family->size) - 1];
  return fmt::format(
      "  // Reads on the observation before the transition too (prev, became): {} for member 0,\n"
      "  // {} for member {}.\n",
      names(m), names(last), family->size - 1);
}

// One struct for a lone module or for a whole family; nothing when a family cannot be
// written as one (the caller writes its members one by one). `reads_previous` is set when its
// reward takes the observation before the transition.
std::optional<std::string> module_struct(HeaderContext& h, std::size_t first,
                                         const analyzer::Family* family, const std::string& type,
                                         bool& reads_previous) {
  const Module& m = h.d.modules[first];
  std::string reward;
  (void)h.emitter.take_reads_previous();
  try {
    reward = reward_code(h, first, family);
  } catch (const NonUniformFamily&) {
    (void)h.emitter.take_reads_previous();
    return std::nullopt;
  }
  // The analysis lists what prev reads (previous_slots); the emitter says whether the code
  // names `previous`, which it must then declare. The two agree; either one decides.
  reads_previous = h.emitter.take_reads_previous() || !m.previous_slots.empty();
  std::string name = family ? family->name : m.name;
  std::string text =
      fmt::format("// {} {}\nstruct {} {{\n", family ? "family" : "module", name, type);
  text += fmt::format("  static constexpr std::uint64_t states = {}ULL;\n", m.states);
  text += fmt::format("  static constexpr std::int64_t family_size = {};\n",
                      family == nullptr ? 1 : family->size);
  if (m.achievement && m.achievement_pays_once) {
    // Its reward is c on the transition that achieves it and 0 on every other: nothing to
    // approximate, whenever the episode ends.
    text +=
        "  // Paid c on the transition that achieves it, nothing after (c * became(s)): exact.\n";
  } else if (m.achievement) {
    // The payment's exactness, as the report's `goals` line says it.
    text += analyzer::achievement_payment(h.model).exact
                ? "  // Paid c / (1 - gamma) where achieved: exact ('terminates never').\n"
                : "  // Paid c / (1 - gamma) where achieved, as if the episode went on: "
                  "approximate.\n";
  }
  text += fmt::format("  static constexpr bool achievement = {};\n", m.achievement);
  if (m.achievement) {
    text += member_slot_function(m, family, m.achievement_slot, "achievement_slot");
  }
  if (m.achievement && m.achievement_pays_once) {
    text += "  static constexpr bool pays_once = true;\n";
  }
  if (m.relabel_slot >= 0) {
    // Every member relabels the static slot at the same place of its state (the analysis
    // makes sure), so member m's is member 0's moved as that sensor moves.
    text += "  static constexpr bool relabels = true;\n";
    text += member_slot_function(m, family, m.relabel_slot, "relabel_slot");
  }
  text += reward_range_code(h, first, family);
  text += fmt::format(
      "  static std::uint64_t index([[maybe_unused]] rewardc::Observation obs,\n"
      "                             [[maybe_unused]] std::int64_t m) {{\n"
      "    return {};\n  }}\n",
      index_code(h, m, family));
  std::string member = family != nullptr ? member_binders(*family) : std::string();
  if (reads_previous) {
    text += previous_slots_comment(h, first, family);
    text += "  static constexpr bool reads_previous = true;\n";
  }
  text += fmt::format(
      "  static double reward({}[[maybe_unused]] rewardc::Observation obs,\n"
      "                       [[maybe_unused]] std::int32_t action,\n"
      "                       [[maybe_unused]] std::int64_t m) {{\n"
      "{}    return {};\n  }}\n}};\n\n",
      reads_previous ? "[[maybe_unused]] rewardc::Observation previous,\n                       "
                     : "",
      member, reward);
  return text;
}

}  // namespace

std::vector<ModuleGroup> write_module_structs(HeaderContext& h, std::string& out) {
  std::vector<ModuleGroup> groups;
  for (std::size_t k = 0; k < h.d.modules.size();) {
    const Module& m = h.d.modules[k];
    const analyzer::Family* family =
        m.family >= 0 ? &h.d.families[static_cast<std::size_t>(m.family)] : nullptr;
    std::string type = fmt::format("Module{}", groups.size());
    bool reads_previous = false;
    std::optional<std::string> text = module_struct(h, k, family, type, reads_previous);
    if (text) {
      out += *text;
      groups.push_back(
          {type, k, family ? static_cast<std::size_t>(family->size) : 1, reads_previous});
      k += family ? static_cast<std::size_t>(family->size) : 1;
      continue;
    }
    // Members whose pieces differ in shape: each member is a type of its own.
    for (std::int32_t i = 0; i < family->size; ++i, ++k) {
      std::string member_type = fmt::format("Module{}", groups.size());
      out += *module_struct(h, k, nullptr, member_type, reads_previous);
      groups.push_back({member_type, k, 1, reads_previous});
    }
  }
  return groups;
}

}  // namespace rewardc::codegen
