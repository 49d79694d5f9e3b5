// A module struct's reward_range(m): one expression for the members when one fits them bit for bit,
// else a table (docs/codegen.md, "A family is one type").
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>

#include <fmt/format.h>

#include "codegen/family_members.hpp"
#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

using analyzer::Module;

namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// `v(0)`, or `v(0) + step * m` when that computes every member's value bit for bit (the
// generator and the header both round without contraction: -ffp-contract=off).
template <typename Value>
std::optional<std::string> affine_code(Value value, std::size_t size) {
  const double start = value(0);
  bool constant = true;
  for (std::size_t m = 1; m < size && constant; ++m) {
    constant = same_bits(value(m), start);
  }
  if (constant) {
    return double_literal(start);
  }
  const double step = value(1) - start;
  if (!std::isfinite(start) || !std::isfinite(step)) {
    return std::nullopt;
  }
  for (std::size_t m = 0; m < size; ++m) {
    const double product = step * static_cast<double>(m);
    if (!same_bits(start + product, value(m))) {
      return std::nullopt;
    }
  }
  return fmt::format("{} + {} * static_cast<double>(m)", double_literal(start),
                     double_literal(step));
}

// Members whose one piece differs only in factors that depend on the binder (`visited[i] /
// (i + 1)`): member m's range is one base range through member m's factors, sorted, when
// that gives every member's bounds bit for bit (checked here with the members' own factor
// values, which the emitted factors compute exactly). The base range is read back from a
// member whose factors invert exactly; nothing when none does.
std::optional<std::string> scaled_range_code(HeaderContext& h, std::size_t first,
                                             const analyzer::Family& family) {
  const Module& lead = h.d.modules[first];
  if (lead.pieces.size() != 1) {
    return std::nullopt;
  }
  const analyzer::Term& lead_term = h.d.terms[static_cast<std::size_t>(lead.pieces[0].term)];
  if (std::none_of(lead_term.scale.begin(), lead_term.scale.end(),
                   [](const analyzer::ScaleStep& s) { return s.expr != analyzer::no_expr; })) {
    return std::nullopt;
  }
  const auto size = static_cast<std::size_t>(family.size);
  auto piece_of = [&](std::size_t m) -> const analyzer::Piece& {
    return h.d.modules[first + m].pieces[0];
  };
  auto term_of = [&](std::size_t m) -> const analyzer::Term& {
    return h.d.terms[static_cast<std::size_t>(piece_of(m).term)];
  };
  auto forward = [&](std::size_t m, double x) {
    for (const analyzer::ScaleStep& step : term_of(m).scale) {
      x = step.divide ? x / step.value : x * step.value;
    }
    const double multiplier = piece_of(m).multiplier;
    return multiplier != 1 ? multiplier * x : x;
  };
  auto backward = [&](std::size_t m, double x) {
    const double multiplier = piece_of(m).multiplier;
    x = multiplier != 1 ? x / multiplier : x;
    const std::vector<analyzer::ScaleStep>& scale = term_of(m).scale;
    for (auto step = scale.rbegin(); step != scale.rend(); ++step) {
      x = step->divide ? x * step->value : x / step->value;
    }
    return x;
  };
  // The emitted code's computation: both bounds through the factors, sorted, -0 made 0.
  auto range = [&](std::size_t m, double a, double c) {
    const double p = forward(m, a);
    const double q = forward(m, c);
    return std::array<double, 2>{(q < p ? q : p) + 0.0, (q > p ? q : p) + 0.0};
  };
  for (std::size_t from : {std::size_t{0}, std::size_t{1}, size - 1}) {
    const double a = backward(from, h.d.modules[first + from].reward_low);
    const double c = backward(from, h.d.modules[first + from].reward_high);
    if (!std::isfinite(a) || !std::isfinite(c)) {
      continue;
    }
    bool exact = true;
    for (std::size_t m = 0; m < size && exact; ++m) {
      const std::array<double, 2> r = range(m, a, c);
      exact = same_bits(r[0], h.d.modules[first + m].reward_low) &&
              same_bits(r[1], h.d.modules[first + m].reward_high);
    }
    if (!exact) {
      continue;
    }
    return fmt::format(
        "  static rewardc::RewardRange reward_range(std::int64_t m) {{\n"
        "{}"
        "    const double a = {};\n    const double c = {};\n"
        "    return {{(c < a ? c : a) + 0.0, (c > a ? c : a) + 0.0}};\n  }}\n",
        member_binders(family),
        h.emitter.scaled(lead_term, lead.pieces[0], &family, double_literal(a)),
        h.emitter.scaled(lead_term, lead.pieces[0], &family, double_literal(c)));
  }
  return std::nullopt;
}

}  // namespace

// Member m's reward range as the analysis found it, for the arbitration statistics. Members
// that share one range, or whose ranges are exactly an affine function of m (`visited[i] *
// i`), get an expression, so the header stays the size of the spec; only other families
// get a table of N entries.
std::string reward_range_code(HeaderContext& h, std::size_t first, const analyzer::Family* family) {
  const std::size_t size = family == nullptr ? 1 : static_cast<std::size_t>(family->size);
  auto low = [&](std::size_t m) { return h.d.modules[first + m].reward_low; };
  auto high = [&](std::size_t m) { return h.d.modules[first + m].reward_high; };
  std::optional<std::string> low_code = affine_code(low, size);
  std::optional<std::string> high_code = affine_code(high, size);
  if (low_code && high_code) {
    return fmt::format(
        "  static constexpr rewardc::RewardRange reward_range([[maybe_unused]] std::int64_t m) "
        "{{\n    return {{{}, {}}};\n  }}\n",
        *low_code, *high_code);
  }
  if (family != nullptr) {
    if (std::optional<std::string> code = scaled_range_code(h, first, *family)) {
      return *code;
    }
  }
  std::string table;
  for (std::size_t m = 0; m < size; ++m) {
    table += fmt::format("{}{{{}, {}}}", m == 0 ? "" : ",\n      ", double_literal(low(m)),
                         double_literal(high(m)));
  }
  return fmt::format(
      "  static constexpr std::array<rewardc::RewardRange, {}> reward_ranges = {{{{\n      "
      "{}}}}};\n"
      "  static constexpr rewardc::RewardRange reward_range(std::int64_t m) {{\n"
      "    return reward_ranges[static_cast<std::size_t>(m)];\n  }}\n",
      size, table);
}

}  // namespace rewardc::codegen
