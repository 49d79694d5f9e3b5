#include "driver/spec_input.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "driver/observation_input.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"

namespace rewardc::driver {

namespace {

// A number as the language writes it, with a leading minus: `.5`, `3.`, `+2`, `0x10` and
// `inf` are refused here as in a spec, though from_chars would take some of them.
std::optional<double> parse_number(const std::string& value) {
  std::size_t at = value.starts_with('-') ? 1 : 0;
  auto digits = [&] {
    std::size_t from = at;
    while (at < value.size() && value[at] >= '0' && value[at] <= '9') {
      ++at;
    }
    return at > from;
  };
  bool literal = digits();
  if (literal && at < value.size() && value[at] == '.') {
    ++at;
    literal = digits();
  }
  if (literal && at < value.size() && (value[at] == 'e' || value[at] == 'E')) {
    ++at;
    if (at < value.size() && (value[at] == '+' || value[at] == '-')) {
      ++at;
    }
    literal = digits();
  }
  if (!literal || at != value.size()) {
    return std::nullopt;
  }
  double result = 0;
  auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), result);
  if (value.empty() || error != std::errc{} || end != value.data() + value.size() ||
      !std::isfinite(result)) {
    return std::nullopt;
  }
  return result;
}

std::string trimmed(const std::string& text) {
  std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) {
    return "";
  }
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

}  // namespace

analyzer::ConstOverride parse_define(const std::string& text) {
  auto equals = text.find('=');
  if (equals == std::string::npos || equals == 0) {
    throw UsageError{fmt::format("-D {}: expected NAME=VALUE, as in -D N=5", text)};
  }
  analyzer::ConstOverride result;
  result.name = text.substr(0, equals);
  std::string value = text.substr(equals + 1);
  if (value.starts_with('{')) {
    // A const array's values: `{1, 2, 3}`, each a number as above.
    if (!value.ends_with('}') || value.size() < 2) {
      throw UsageError{
          fmt::format("-D {}: an array's values end with '}}', as in -D W={{1,2}}", text)};
    }
    result.is_array = true;
    std::string inside = value.substr(1, value.size() - 2);
    std::size_t from = 0;
    while (true) {
      std::size_t comma = inside.find(',', from);
      std::string element = trimmed(inside.substr(from, comma - from));
      std::optional<double> number = parse_number(element);
      if (!number) {
        throw UsageError{fmt::format("-D {}: '{}' is not a number", text, element)};
      }
      result.values.push_back(*number);
      if (comma == std::string::npos) {
        break;
      }
      from = comma + 1;
    }
    return result;
  }
  std::optional<double> number = parse_number(value);
  if (!number) {
    throw UsageError{fmt::format("-D {}: '{}' is not a number", text, value)};
  }
  result.value = *number;
  return result;
}

grammar::SourceFile read_spec_file(const std::string& path) {
  std::string text;
  std::string name = path;
  std::ifstream file_in;
  std::istream* in = &std::cin;
  if (path == "-") {
    name = "<stdin>";
  } else {
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) {
      // An ifstream opens a directory and reads nothing: "empty spec" would mislead.
      throw SpecReadError(fmt::format("cannot read '{}': {}", path, std::strerror(EISDIR)));
    }
    file_in.open(path, std::ios::binary);
    if (!file_in) {
      throw SpecReadError(fmt::format("cannot read '{}': {}", path, std::strerror(errno)));
    }
    in = &file_in;
  }
  // One byte past the limit is enough for the parser to refuse the spec with a located
  // error; reading no further keeps a huge file or an endless pipe from filling memory.
  text.resize(grammar::max_spec_bytes + 1);
  in->read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in->gcount()));
  return grammar::SourceFile(name, std::move(text));
}

std::optional<analyzer::Model> front_end(const grammar::SourceFile& file,
                                         const std::vector<analyzer::ConstOverride>& overrides,
                                         grammar::Diagnostics& diagnostics) {
  std::optional<analyzer::Model> model;
  if (std::optional<ast::Spec> spec = grammar::parse(file, diagnostics)) {
    model = analyzer::resolve(*spec, overrides, diagnostics);
  }
  if (diagnostics.has_errors()) {
    return std::nullopt;
  }
  return model;
}

std::string diagnostics_text(const grammar::SourceFile& file,
                             const grammar::Diagnostics& diagnostics) {
  std::string text = grammar::format_diagnostics(file, diagnostics);
  if (std::size_t count = diagnostics.error_count(); count > 1) {
    text += fmt::format("{} errors\n", count);
  }
  return text;
}

std::optional<LoadedSpec> load_spec(const std::string& path,
                                    const std::vector<analyzer::ConstOverride>& overrides) {
  std::optional<grammar::SourceFile> file;
  try {
    file.emplace(read_spec_file(path));
  } catch (const SpecReadError& e) {
    print_error(e.what());
    return std::nullopt;
  }
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Model> model = front_end(*file, overrides, diagnostics);
  std::cerr << diagnostics_text(*file, diagnostics);
  if (!model) {
    return std::nullopt;
  }
  return LoadedSpec{std::move(*file), std::move(*model)};
}

std::optional<analyzer::Model> load_model(const std::string& path,
                                          const std::vector<analyzer::ConstOverride>& overrides) {
  std::optional<LoadedSpec> spec = load_spec(path, overrides);
  if (!spec) {
    return std::nullopt;
  }
  return std::move(spec->model);
}

analyzer::FitWeight parse_fit_weight(const analyzer::Model& model, const std::string& text) {
  analyzer::FitWeight weight;
  weight.text = text;
  std::size_t colon = text.find(':');
  if (colon == std::string::npos || colon + 1 == text.size()) {
    throw UsageError{
        fmt::format("--fit-weight {}: expected WEIGHT:NAME=VALUE[,NAME=VALUE...], such as "
                    "'10:visited=true'",
                    text)};
  }
  std::string number = text.substr(0, colon);
  std::optional<double> parsed = parse_number(number);
  weight.weight = parsed.value_or(0);
  if (!parsed || !std::isfinite(weight.weight) || !(weight.weight > 0)) {
    throw UsageError{
        fmt::format("--fit-weight {}: the weight '{}' is not a positive number", text, number)};
  }
  std::vector<std::int32_t> observation(model.slots.size(), 0);
  std::string rest = text.substr(colon + 1);
  std::size_t start = 0;
  while (start <= rest.size()) {
    std::size_t comma = rest.find(',', start);
    std::string assignment =
        rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    std::vector<analyzer::SlotId> set;
    try {
      set = apply_assignment(model, assignment, observation);
    } catch (const UsageError& e) {
      // apply_assignment names `--set`, which this option is not.
      std::string why = e.message;
      if (std::string prefix = "--set " + assignment + ": "; why.starts_with(prefix)) {
        why.erase(0, prefix.size());
      }
      throw UsageError{fmt::format("--fit-weight {}: {}", text, why)};
    }
    for (analyzer::SlotId slot : set) {
      weight.assignment.emplace_back(slot, observation[static_cast<std::size_t>(slot)]);
    }
    if (comma == std::string::npos) {
      break;
    }
    start = comma + 1;
  }
  return weight;
}

std::optional<Analyzed> analyze_loaded(LoadedSpec spec, const AnalysisOptions& options,
                                       grammar::Diagnostics& diagnostics) {
  if (!options.approximate && !options.fit_weights.empty()) {
    throw UsageError{"--fit-weight needs --approximate"};
  }
  analyzer::DecomposeOptions decompose;
  if (options.max_states) {
    decompose.max_states = *options.max_states;
  }
  decompose.arbiter = options.arbiter;
  decompose.seed = options.seed;
  if (options.approximate) {
    for (const std::string& text : options.fit_weights) {
      decompose.fit_weights.push_back(parse_fit_weight(spec.model, text));
    }
    std::optional<analyzer::Approximated> approximated =
        analyzer::decompose_approximately(spec.model, decompose, diagnostics);
    if (!approximated) {
      return std::nullopt;
    }
    return Analyzed{std::move(spec), std::move(approximated->decomposition),
                    std::move(approximated->model)};
  }
  std::optional<analyzer::Decomposition> decomposition =
      analyzer::decompose(spec.model, decompose, diagnostics);
  if (!decomposition) {
    return std::nullopt;
  }
  return Analyzed{std::move(spec), std::move(*decomposition), std::nullopt};
}

std::optional<Analyzed> analyze_spec(const std::string& path,
                                     const std::vector<analyzer::ConstOverride>& defines,
                                     const AnalysisOptions& options) {
  std::optional<LoadedSpec> spec = load_spec(path, defines);
  if (!spec) {
    return std::nullopt;
  }
  grammar::Diagnostics diagnostics;
  // The source outlives the move into analyze_loaded, for the diagnostics' lines.
  const grammar::SourceFile source = spec->source;
  std::optional<Analyzed> analyzed;
  try {
    analyzed = analyze_loaded(std::move(*spec), options, diagnostics);
  } catch (...) {
    std::cerr << grammar::format_diagnostics(source, diagnostics);
    throw;
  }
  std::cerr << grammar::format_diagnostics(source, diagnostics);
  return analyzed;
}

void print_error(const std::string& message) {
  std::cerr << "rewardc: error: " << message << "\n";
}

void print_warning(const std::string& message) {
  std::cerr << "rewardc: warning: " << message << "\n";
}

}  // namespace rewardc::driver
