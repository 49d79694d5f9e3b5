// The integer values of command-line options: exactly the digits, in range, never wrapped or
// saturated, with the range in the message.
#include <catch2/catch.hpp>

#include <cstdint>
#include <limits>
#include <string>

#include "command_line/integer_option.hpp"
#include "command_line/usage_error.hpp"

using rewardc::command_line::describe;
using rewardc::command_line::IntegerRange;
using rewardc::command_line::max_steps;
using rewardc::command_line::parse_integer_option;
using rewardc::command_line::UsageError;

namespace {

constexpr std::uint64_t u64_max = std::numeric_limits<std::uint64_t>::max();

// The message parse_integer_option throws, or "accepted" when it does not throw.
std::string refusal(std::string_view text, const IntegerRange& range) {
  try {
    parse_integer_option("--n", text, range);
  } catch (const UsageError& e) {
    return e.message;
  }
  return "accepted";
}

}  // namespace

TEST_CASE("integer options: decimal digits within the range") {
  const IntegerRange steps{1, max_steps};
  CHECK(parse_integer_option("--steps", "1", steps) == 1);
  CHECK(parse_integer_option("--steps", "1000000000", steps) == 1'000'000'000);
  CHECK(parse_integer_option("--steps", "007", steps) == 7);  // leading zeros are still decimal
  const IntegerRange any{};
  CHECK(parse_integer_option("--seed", "0", any) == 0);
  CHECK(parse_integer_option("--seed", "18446744073709551615", any) == u64_max);
}

TEST_CASE("integer options: the bounds are included, one past them is refused") {
  const IntegerRange range{3, 10};
  CHECK(parse_integer_option("--n", "3", range) == 3);
  CHECK(parse_integer_option("--n", "10", range) == 10);
  CHECK(refusal("2", range) == "--n 2: expected an integer in 3 .. 10");
  CHECK(refusal("11", range) == "--n 11: expected an integer in 3 .. 10");
  CHECK(refusal("0", IntegerRange{1, max_steps}) ==
        "--n 0: expected an integer in 1 .. 1000000000");
  CHECK(refusal("1000000001", IntegerRange{1, max_steps}) ==
        "--n 1000000001: expected an integer in 1 .. 1000000000");
}

TEST_CASE("integer options: overflow is refused, not wrapped or saturated") {
  const IntegerRange any{};
  const std::string message = " expected an integer in 0 .. 18446744073709551615";
  CHECK(refusal("18446744073709551616", any) == "--n 18446744073709551616:" + message);
  CHECK(refusal("99999999999999999999", any) == "--n 99999999999999999999:" + message);
  const std::string huge(300, '9');
  CHECK(refusal(huge, any) == "--n " + huge + ":" + message);
  CHECK(refusal("99999999999999999999", IntegerRange{1, max_steps}) ==
        "--n 99999999999999999999: expected an integer in 1 .. 1000000000");
}

TEST_CASE("integer options: signs, spaces, fractions, exponents and empty are refused") {
  const IntegerRange any{};
  const std::string expected = ": expected an integer in 0 .. 18446744073709551615";
  for (const char* text : {"-1", "+1", "-0", "+0", "1.0", "1.", ".5", "1e6", "1E6", "0x10", "10k",
                           "1,000", "1_000", "abc", "inf", "nan", "2^3", "1/2"}) {
    INFO(text);
    CHECK(refusal(text, any) == "--n " + std::string(text) + expected);
  }
  // Whitespace and the empty value are quoted, so that the message shows them.
  CHECK(refusal("", any) == "--n ''" + expected);
  CHECK(refusal(" 5", any) == "--n ' 5'" + expected);
  CHECK(refusal("5 ", any) == "--n '5 '" + expected);
  CHECK(refusal("\t5", any) == "--n '\t5'" + expected);
  CHECK(refusal("5\n", any) == "--n '5\n'" + expected);
}

TEST_CASE("integer options: 2^K only where the range allows powers of two") {
  const IntegerRange states{.low = 1, .powers_of_two = true};
  CHECK(parse_integer_option("--max-states", "2^0", states) == 1);
  CHECK(parse_integer_option("--max-states", "2^26", states) == std::uint64_t{1} << 26);
  CHECK(parse_integer_option("--max-states", "2^63", states) == std::uint64_t{1} << 63);
  CHECK(parse_integer_option("--max-states", "16777216", states) == 16777216);
  const std::string expected =
      ": expected an integer in 1 .. 18446744073709551615, or 2^K with K in 0 .. 63";
  for (const char* text : {"2^64", "2^", "2^x", "2^-1", "2^+3", "2^3.0", "3^2", "2^^3", "0",
                           "2^99999999999999999999"}) {
    INFO(text);
    CHECK(refusal(text, states) == "--n " + std::string(text) + expected);
  }
  CHECK(refusal("2^ 3", states) == "--n '2^ 3'" + expected);
  // A power outside a narrower range is refused like the integer it stands for.
  const IntegerRange narrow{.low = 3, .high = 100, .powers_of_two = true};
  CHECK(parse_integer_option("--n", "2^2", narrow) == 4);
  CHECK(parse_integer_option("--n", "2^6", narrow) == 64);
  CHECK(refusal("2^1", narrow) ==
        "--n 2^1: expected an integer in 3 .. 100, or 2^K with K in 2 .. 6");
  CHECK(refusal("2^7", narrow) ==
        "--n 2^7: expected an integer in 3 .. 100, or 2^K with K in 2 .. 6");
}

TEST_CASE("integer options: describe() prints the range as integers") {
  CHECK(describe(IntegerRange{}) == "an integer in 0 .. 18446744073709551615");
  CHECK(describe(IntegerRange{1, max_steps}) == "an integer in 1 .. 1000000000");
  CHECK(describe(IntegerRange{.low = 1, .powers_of_two = true}) ==
        "an integer in 1 .. 18446744073709551615, or 2^K with K in 0 .. 63");
  CHECK(describe(IntegerRange{.low = 0, .high = 1, .powers_of_two = true}) ==
        "an integer in 0 .. 1, or 2^K with K in 0 .. 0");
  // No power of two in 5 .. 7: only the integers are offered.
  CHECK(describe(IntegerRange{.low = 5, .high = 7, .powers_of_two = true}) ==
        "an integer in 5 .. 7");
}
