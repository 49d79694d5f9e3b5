// What `rewardc` and `rewardc_experiments` share about their command lines (docs/cli.md):
// options whose values are checked exactly as they are parsed, and every usage error, CLI11's
// own included, as one line `PROGRAM: error: ...` naming the bad word, with the closest
// subcommand or option suggested, and exit status 2.
#pragma once

#include <cassert>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <CLI/CLI.hpp>

#include "command_line/integer_option.hpp"
#include "command_line/usage_error.hpp"

namespace rewardc::command_line {

namespace detail {

CLI::Option* add_integer_option(CLI::App& app, const std::string& name, const IntegerRange& range,
                                bool many,
                                std::function<void(const std::vector<std::uint64_t>&)> store,
                                const std::string& description);

template <class T>
struct IntegerTarget;
template <std::integral T>
struct IntegerTarget<T> {
  using Value = T;
  static constexpr bool many = false;
  static void store(T& target, const std::vector<std::uint64_t>& values) {
    target = static_cast<T>(values.front());
  }
};
template <std::integral T>
struct IntegerTarget<std::optional<T>> {
  using Value = T;
  static constexpr bool many = false;
  static void store(std::optional<T>& target, const std::vector<std::uint64_t>& values) {
    target = static_cast<T>(values.front());
  }
};
template <std::integral T>
struct IntegerTarget<std::vector<T>> {
  using Value = T;
  static constexpr bool many = true;
  static void store(std::vector<T>& target, const std::vector<std::uint64_t>& values) {
    target.assign(values.begin(), values.end());  // the values given replace the defaults
  }
};

}  // namespace detail

// An option taking one integer in `range` (an integral or std::optional target), or one or
// more (a std::vector target); parse_integer_option's forms and messages.
template <class T>
CLI::Option* add_integer_option(CLI::App& app, const std::string& name, T& target,
                                const IntegerRange& range, const std::string& description) {
  using Target = detail::IntegerTarget<T>;
  using Value [[maybe_unused]] = typename Target::Value;  // unused where NDEBUG drops the assert
  assert(range.low <= range.high &&
         range.high <= static_cast<std::uint64_t>(std::numeric_limits<Value>::max()));
  return detail::add_integer_option(
      app, name, range, Target::many,
      [&target](const std::vector<std::uint64_t>& values) { Target::store(target, values); },
      description);
}

// An option taking a finite decimal number in [low, high]: `--gamma abc`, `nan` or `1.5` where
// at most 1 is allowed are usage errors "OPTION TEXT: expected a number in [LOW, HIGH]".
struct RealRange {
  double low = -std::numeric_limits<double>::max();
  double high = std::numeric_limits<double>::max();
};
CLI::Option* add_real_option(CLI::App& app, const std::string& name, double& target,
                             const RealRange& range, const std::string& description);
// The same into an optional, which tells whether the option was given.
CLI::Option* add_real_option(CLI::App& app, const std::string& name, std::optional<double>& target,
                             const RealRange& range, const std::string& description);

// The same for a list of such numbers, at least one, as separate words (`--alphas 0.1 0.5`,
// as every list option takes them): the first bad one is the usage error of add_real_option.
CLI::Option* add_real_list_option(CLI::App& app, const std::string& name,
                                  std::vector<double>& target, const RealRange& range,
                                  const std::string& description);

// An option taking one of `choices`; anything else is the usage error unknown_choice() words.
CLI::Option* add_choice_option(CLI::App& app, const std::string& name, std::string& target,
                               std::vector<std::string> choices, const std::string& description);

// An option taking one of `names`, stored as the enumerator at its index (a name table in enum
// order); anything else is the usage error unknown_choice() words.
CLI::Option* add_choice_option(CLI::App& app, const std::string& name,
                               std::span<const std::string_view> names,
                               std::function<void(std::size_t)> store,
                               const std::string& description);
template <class Enum>
requires std::is_enum_v<Enum> CLI::Option* add_choice_option(
    CLI::App& app, const std::string& name, Enum& target, std::span<const std::string_view> names,
    const std::string& description) {
  return add_choice_option(
      app, name, names, [&target](std::size_t k) { target = Enum(k); }, description);
}
template <class Enum>
requires std::is_enum_v<Enum> CLI::Option* add_choice_option(
    CLI::App& app, const std::string& name, std::optional<Enum>& target,
    std::span<const std::string_view> names, const std::string& description) {
  return add_choice_option(
      app, name, names, [&target](std::size_t k) { target = Enum(k); }, description);
}

// "OPTION VALUE: expected a, b or c", with "; did you mean 'b'?" when one is close.
std::string unknown_choice(std::string_view option, std::string_view value,
                           std::span<const std::string> choices);
std::string unknown_choice(std::string_view option, std::string_view value,
                           std::span<const std::string_view> choices);

// Parses the command line into `app`'s options. Nothing when the command is to go on;
// otherwise its exit status: 0 after --help or --version (on stdout), exit_usage_error after
// one line "PROGRAM: error: ..." on stderr for any usage error, CLI11's or an option's.
std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv,
                                      std::string_view program);

// The one line of a usage error: "PROGRAM: error: MESSAGE\n" on stderr.
void print_usage_error(std::string_view program, std::string_view message);

}  // namespace rewardc::command_line
