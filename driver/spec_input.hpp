// Reading a spec named on the command line (or `-` for stdin) through the front end, printing
// its diagnostics, so that every subcommand starts from a Model the same way.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "command_line/usage_error.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/source_file.hpp"
#include "rewardc/arbiter.hpp"

namespace rewardc::driver {

// Every command ends in one of the shared exit statuses, and a bad command line as a
// UsageError, the same for rewardc_experiments (command_line/).
using command_line::exit_ok;
using command_line::exit_spec_error;
using command_line::exit_usage_error;
using command_line::UsageError;

// Parses `NAME=VALUE` from -D; throws UsageError when it is not of that form.
analyzer::ConstOverride parse_define(const std::string& text);

struct LoadedSpec {
  grammar::SourceFile source;
  analyzer::Model model;
};

// A spec's text from `path` (`-` for stdin), read up to one byte past the parser's limit so that
// a huge file or an endless pipe cannot fill memory; throws SpecReadError ("cannot read ...").
struct SpecReadError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
grammar::SourceFile read_spec_file(const std::string& path);

// Parses and resolves, every warning and error into `diagnostics`. Nothing on error.
std::optional<analyzer::Model> front_end(const grammar::SourceFile& file,
                                         const std::vector<analyzer::ConstOverride>& overrides,
                                         grammar::Diagnostics& diagnostics);

// The diagnostics as the command line prints them: each one, then "N errors" when there are
// more than one.
std::string diagnostics_text(const grammar::SourceFile& file,
                             const grammar::Diagnostics& diagnostics);

// Loads, parses and resolves; prints warnings and errors to stderr. Nothing on error.
std::optional<LoadedSpec> load_spec(const std::string& path,
                                    const std::vector<analyzer::ConstOverride>& overrides);
std::optional<analyzer::Model> load_model(const std::string& path,
                                          const std::vector<analyzer::ConstOverride>& overrides);

// The front end and the decomposition, with every diagnostic printed: what analyze, compile,
// run and explain share. Nothing when the spec has errors or its analysis fails.
struct Analyzed {
  LoadedSpec spec;
  analyzer::Decomposition decomposition;
  // --approximate: the model whose reward the fitted modules approximate, with their tables
  // (analyzer::Approximated); the spec's own model otherwise.
  std::optional<analyzer::Model> fitted_model;

  const analyzer::Model& agent_model() const { return fitted_model ? *fitted_model : spec.model; }
};

// What the decomposition is asked for, the same for analyze, compile, run, explain and Python,
// turned into the analyzer's options in one place.
struct AnalysisOptions {
  std::optional<std::uint64_t> max_states;  // nothing: the analyzer's default
  std::optional<ArbiterKind> arbiter;       // the report's; nothing: the recommendation
  std::uint64_t seed = 0;                   // of the randomized tests and the fit's samples
  bool approximate = false;                 // the approximate decomposition (docs/approximate.md)
  std::vector<std::string> fit_weights;     // `W:NAME=VALUE,...`, with approximate only
};

// The decomposition of a loaded spec, exact or approximate, its diagnostics into
// `diagnostics`: what analyze_spec prints and the Python module raises. Nothing when it fails;
// throws UsageError for a bad fit weight or one given without `approximate`.
std::optional<Analyzed> analyze_loaded(LoadedSpec spec, const AnalysisOptions& options,
                                       grammar::Diagnostics& diagnostics);

std::optional<Analyzed> analyze_spec(const std::string& path,
                                     const std::vector<analyzer::ConstOverride>& defines,
                                     const AnalysisOptions& options);

// A `--fit-weight` as the analyzer takes it: `W:NAME=VALUE[,NAME=VALUE...]`, the weight a
// positive number; throws UsageError naming what is wrong.
analyzer::FitWeight parse_fit_weight(const analyzer::Model& model, const std::string& text);

// `rewardc: error: MESSAGE` on stderr: a one-line error that is not a usage error.
void print_error(const std::string& message);
// `rewardc: warning: MESSAGE` on stderr.
void print_warning(const std::string& message);

}  // namespace rewardc::driver
