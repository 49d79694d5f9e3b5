// The integer values of command-line options, parsed exactly: seeds, step counts and sizes, as
// `rewardc` and `rewardc_experiments` take them (docs/cli.md). A value is decimal digits and
// nothing else, so that `-1` is not read as 2^64 - 1, `1e6` or ` 5` not as something else,
// and a number too large for its range is refused rather than wrapped or saturated.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

namespace rewardc::command_line {

// The values an option takes: low .. high, both included; with `powers_of_two`, `2^K` is also
// accepted for every power of two in that range (`--max-states 2^26`).
struct IntegerRange {
  std::uint64_t low = 0;
  std::uint64_t high = std::numeric_limits<std::uint64_t>::max();
  bool powers_of_two = false;
};

// The most training steps one run of `rewardc run` takes, and the bound of the experiments'
// step counts. At the examples' 2 to 3 million steps a second this is minutes, not days, and
// the per-episode record a run keeps for its summary stays well inside memory; a longer
// training continues from a checkpoint (docs/run.md).
inline constexpr std::uint64_t max_steps = 1'000'000'000;

// What `range` accepts, as an error message ends: "an integer in 1 .. 1000000000", or with
// powers of two "an integer in 1 .. 18446744073709551615, or 2^K with K in 0 .. 63".
std::string describe(const IntegerRange& range);

// `text` as the value of `option`. Throws UsageError "OPTION TEXT: expected <describe(range)>"
// for anything that is not such a value: empty, a sign, spaces, a fraction or exponent, a
// number outside the range however large.
std::uint64_t parse_integer_option(std::string_view option, std::string_view text,
                                   const IntegerRange& range);

}  // namespace rewardc::command_line
