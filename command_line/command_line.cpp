#include "command_line/command_line.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <iostream>
#include <optional>
#include <string_view>
#include <system_error>

#include <fmt/format.h>

#include "grammar/diagnostics.hpp"

namespace rewardc::command_line {

namespace {

std::string join_choices(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    text += names[i];
  }
  return text;
}

// What CLI11 left unparsed belongs to the subcommand it was meant for: the one given, else the
// program itself.
const CLI::App* given_subcommand(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->parsed()) {
      return sub;
    }
  }
  return nullptr;
}

// `--seeed=3` is the option `--seeed`; `-1` is a negative number, not an option; `-` is stdin.
bool is_option_word(const std::string& word) {
  return word.size() > 1 && word[0] == '-' && !std::isdigit(static_cast<unsigned char>(word[1])) &&
         word != "--";
}

std::string option_name(const std::string& word) {
  if (word.starts_with("--")) {
    return word.substr(0, word.find('='));
  }
  return word.substr(0, 2);  // `-xVALUE`: the short option `-x`
}

std::string without_dashes(const std::string& name) {
  return name.substr(name.find_first_not_of('-'));
}

std::string unknown_option(const CLI::App& context, const CLI::App& program,
                           const std::string& word) {
  const std::string name = option_name(word);
  // Compared without their dashes, so that `-x` finds no `-y` and `--sed` finds `--seed`.
  std::vector<std::string> candidates;
  std::vector<std::string> spelled;
  for (const CLI::App* app : {&context, &program}) {
    for (const CLI::Option* option : app->get_options()) {
      for (const std::string& lname : option->get_lnames()) {
        candidates.push_back(lname);
        spelled.push_back("--" + lname);
      }
      for (const std::string& sname : option->get_snames()) {
        candidates.push_back(sname);
        spelled.push_back("-" + sname);
      }
    }
    if (app == &program) {
      break;
    }
  }
  std::string message = fmt::format("unknown option '{}'", name);
  if (&context != &program) {
    message += fmt::format(" for {}", context.get_name());
  }
  if (std::optional<std::string> close = grammar::closest_name(without_dashes(name), candidates)) {
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (candidates[i] == *close) {
        message += fmt::format("; did you mean '{}'?", spelled[i]);
        break;
      }
    }
  }
  return message;
}

// "The header to write" as a clause after a colon: "the header to write".
std::string lowercase_first(std::string text) {
  if (!text.empty()) {
    text[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(text[0])));
  }
  return text;
}

// The name of an option as its usage line shows it: `SPEC` for a positional, else `--env`.
std::string shown_name(const CLI::Option& option) {
  if (option.get_lnames().empty() && option.get_snames().empty()) {
    std::string name = option.get_name();
    for (char& c : name) {
      c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    }
    return name;
  }
  return option.get_lnames().empty() ? "-" + option.get_snames().front()
                                     : "--" + option.get_lnames().front();
}

// The message of a CLI11 error, in the words of the other usage errors. CLI11 says neither
// which subcommand it could not find nor which option it did not know ("A subcommand is
// required", "The following arguments were not expected"); what it left over says both.
std::string describe_parse_error(const CLI::App& app, const CLI::ParseError& error) {
  const CLI::App* given = given_subcommand(app);
  const CLI::App& context = given != nullptr ? *given : app;
  const std::vector<std::string> left = app.remaining(true);
  for (const std::string& word : left) {
    if (is_option_word(word)) {
      return unknown_option(context, app, word);
    }
  }
  std::vector<std::string> commands;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    commands.push_back(sub->get_name());
  }
  for (const std::string& word : left) {
    if (word == "--") {
      continue;
    }
    if (given == nullptr && !commands.empty()) {
      return fmt::format("unknown command '{}'{}", word, grammar::did_you_mean(word, commands));
    }
    return given == nullptr
               ? fmt::format("unexpected argument '{}'", word)
               : fmt::format("unexpected argument '{}' for {}", word, given->get_name());
  }
  if (dynamic_cast<const CLI::RequiredError*>(&error) != nullptr) {
    if (given == nullptr && !commands.empty()) {
      return fmt::format("expected a command: {}", join_choices(commands));
    }
    for (const CLI::Option* option : context.get_options()) {
      if (option->get_required() && option->count() == 0) {
        // The option's own description says what it wants: "missing --output" alone does not.
        const std::string& description = option->get_description();
        const std::string wanted = description.empty() ? "" : ": " + lowercase_first(description);
        return given == nullptr
                   ? fmt::format("missing {}{}", shown_name(*option), wanted)
                   : fmt::format("{} needs {}{}", given->get_name(), shown_name(*option), wanted);
      }
    }
  }
  const std::string what = error.what();
  if (dynamic_cast<const CLI::ArgumentMismatch*>(&error) != nullptr) {
    // CLI11 words these "--seed: 1 required TEXT missing" (the option ends the line, without
    // its value) and "--seed: At Most 1 required but received 2"; its name is all they carry.
    const std::string name = what.substr(0, what.find(':'));
    if (name != what && context.get_option_no_throw(name) != nullptr) {
      if (what.ends_with(" missing")) {
        return fmt::format("{} needs a value", name);
      }
      if (what.find(": At Most ") != std::string::npos) {
        return fmt::format("{} is given more than once", name);
      }
    }
  }
  std::string line = what;
  for (char& c : line) {
    c = c == '\n' ? ' ' : c;
  }
  return line;
}

}  // namespace

namespace detail {

CLI::Option* add_integer_option(CLI::App& app, const std::string& name, const IntegerRange& range,
                                bool many,
                                std::function<void(const std::vector<std::uint64_t>&)> store,
                                const std::string& description) {
  auto parse = [name, range, store](const std::vector<std::string>& texts) {
    std::vector<std::uint64_t> values;
    for (const std::string& text : texts) {
      values.push_back(parse_integer_option(name, text, range));
    }
    store(values);
  };
  CLI::Option* option = app.add_option_function<std::vector<std::string>>(name, parse, description);
  option->type_name(range.powers_of_two ? "INT|2^K" : "INT");
  if (!many) {
    option->expected(1);
  }
  return option;
}

}  // namespace detail

namespace {

std::optional<double> parse_real(std::string_view text, const RealRange& range) {
  double value = 0;
  const char* end = text.data() + text.size();
  auto [at, error] = std::from_chars(text.data(), end, value);
  if (text.empty() || error != std::errc{} || at != end || !std::isfinite(value) ||
      value < range.low || value > range.high) {
    return std::nullopt;
  }
  return value;
}

std::string range_text(const RealRange& range) {
  const bool bounded = range.low > -std::numeric_limits<double>::max() ||
                       range.high < std::numeric_limits<double>::max();
  return bounded ? fmt::format(" in [{}, {}]", range.low, range.high) : std::string();
}

// One number in `range` handed to `store`, else the usage error of add_real_option.
CLI::Option* add_one_real_option(CLI::App& app, const std::string& name, const RealRange& range,
                                 std::function<void(double)> store,
                                 const std::string& description) {
  auto parse = [name, range, store](const std::string& text) {
    const std::optional<double> value = parse_real(text, range);
    if (!value) {
      throw UsageError{fmt::format("{} {}: expected a number{}", name, text.empty() ? "''" : text,
                                   range_text(range))};
    }
    store(*value);
  };
  CLI::Option* option = app.add_option_function<std::string>(name, parse, description);
  option->type_name("NUMBER");
  return option;
}

}  // namespace

CLI::Option* add_real_option(CLI::App& app, const std::string& name, double& target,
                             const RealRange& range, const std::string& description) {
  return add_one_real_option(
      app, name, range, [&target](double v) { target = v; }, description);
}

CLI::Option* add_real_option(CLI::App& app, const std::string& name, std::optional<double>& target,
                             const RealRange& range, const std::string& description) {
  return add_one_real_option(
      app, name, range, [&target](double v) { target = v; }, description);
}

CLI::Option* add_real_list_option(CLI::App& app, const std::string& name,
                                  std::vector<double>& target, const RealRange& range,
                                  const std::string& description) {
  auto parse = [name, range, &target](const std::vector<std::string>& texts) {
    std::vector<double> values;
    for (const std::string& text : texts) {
      const std::optional<double> value = parse_real(text, range);
      if (!value) {
        throw UsageError{fmt::format("{} {}: expected a number{}", name, text.empty() ? "''" : text,
                                     range_text(range))};
      }
      values.push_back(*value);
    }
    target = std::move(values);
  };
  CLI::Option* option = app.add_option_function<std::vector<std::string>>(name, parse, description);
  option->type_name("NUMBER ...");
  return option;
}

CLI::Option* add_choice_option(CLI::App& app, const std::string& name, std::string& target,
                               std::vector<std::string> choices, const std::string& description) {
  const std::vector<std::string_view> names(choices.begin(), choices.end());
  return add_choice_option(
      app, name, names, [&target, choices](std::size_t k) { target = choices[k]; }, description);
}

CLI::Option* add_choice_option(CLI::App& app, const std::string& name,
                               std::span<const std::string_view> names,
                               std::function<void(std::size_t)> store,
                               const std::string& description) {
  std::vector<std::string> choices(names.begin(), names.end());
  auto parse = [name, choices, store](const std::string& text) {
    const auto at = std::find(choices.begin(), choices.end(), text);
    if (at == choices.end()) {
      throw UsageError{unknown_choice(name, text, choices)};
    }
    store(static_cast<std::size_t>(at - choices.begin()));
  };
  CLI::Option* option = app.add_option_function<std::string>(name, parse, description);
  option->type_name(fmt::format("{}", fmt::join(choices, "|")));
  return option;
}

std::string unknown_choice(std::string_view option, std::string_view value,
                           std::span<const std::string> choices) {
  std::vector<std::string> names(choices.begin(), choices.end());
  return fmt::format("{} {}: expected {}{}", option, value, join_choices(names),
                     grammar::did_you_mean(std::string(value), names));
}

std::string unknown_choice(std::string_view option, std::string_view value,
                           std::span<const std::string_view> choices) {
  std::vector<std::string> names(choices.begin(), choices.end());
  return unknown_choice(option, value, std::span<const std::string>(names));
}

void print_usage_error(std::string_view program, std::string_view message) {
  std::cerr << program << ": error: " << message << "\n";
}

std::optional<int> parse_command_line(CLI::App& app, int argc, const char* const* argv,
                                      std::string_view program) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);  // help goes to stdout with status 0
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    print_usage_error(program, describe_parse_error(app, e));
    return exit_usage_error;
  } catch (const UsageError& e) {
    print_usage_error(program, e.message);
    return exit_usage_error;
  }
  return std::nullopt;
}

}  // namespace rewardc::command_line
