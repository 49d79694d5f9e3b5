#include "command_line/integer_option.hpp"

#include <algorithm>
#include <bit>
#include <cassert>
#include <charconv>
#include <optional>
#include <system_error>

#include <fmt/format.h>

#include "command_line/usage_error.hpp"

namespace rewardc::command_line {

namespace {

// Decimal digits only: from_chars alone would still take a leading minus for a signed type and
// stop quietly before a trailing `e6` if its end were not checked.
std::optional<std::uint64_t> decimal(std::string_view text) {
  if (text.empty() ||
      !std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  std::uint64_t value = 0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size()) {
    return std::nullopt;  // too large for 64 bits: refused, never saturated
  }
  return value;
}

struct Exponents {
  unsigned low = 0;
  unsigned high = 0;
};

// The K with 2^K in the range; nothing when no power of two lies in it.
std::optional<Exponents> exponents(const IntegerRange& range) {
  if (range.high == 0 || range.low > range.high) {
    return std::nullopt;
  }
  const unsigned high = static_cast<unsigned>(std::bit_width(range.high)) - 1;
  const unsigned low = range.low <= 1 ? 0u : static_cast<unsigned>(std::bit_width(range.low - 1));
  if (low > high) {
    return std::nullopt;
  }
  return Exponents{low, high};
}

// The value as the user typed it, quoted where it would otherwise be invisible or ambiguous.
std::string shown(std::string_view text) {
  const bool plain = !text.empty() && std::none_of(text.begin(), text.end(), [](char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\'';
  });
  return plain ? std::string(text) : fmt::format("'{}'", text);
}

}  // namespace

std::string describe(const IntegerRange& range) {
  assert(range.low <= range.high);
  std::string text = fmt::format("an integer in {} .. {}", range.low, range.high);
  if (range.powers_of_two) {
    if (std::optional<Exponents> k = exponents(range)) {
      text += fmt::format(", or 2^K with K in {} .. {}", k->low, k->high);
    }
  }
  return text;
}

std::uint64_t parse_integer_option(std::string_view option, std::string_view text,
                                   const IntegerRange& range) {
  std::optional<std::uint64_t> value;
  if (range.powers_of_two && text.starts_with("2^")) {
    std::optional<std::uint64_t> k = decimal(text.substr(2));
    if (k && *k < 64) {
      value = std::uint64_t{1} << *k;
    }
  } else {
    value = decimal(text);
  }
  if (!value || *value < range.low || *value > range.high) {
    throw UsageError{fmt::format("{} {}: expected {}", option, shown(text), describe(range))};
  }
  return *value;
}

}  // namespace rewardc::command_line
