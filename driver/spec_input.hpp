// Reading a spec named on the command line (or `-` for stdin) through the front end, printing
// its diagnostics, so that every subcommand starts from a Model the same way.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::driver {

// Exit statuses of the `rewardc` command.
inline constexpr int exit_ok = 0;
inline constexpr int exit_spec_error = 1;
inline constexpr int exit_usage_error = 2;

struct UsageError {
  std::string message;
};

// Parses `NAME=VALUE` from -D; throws UsageError when it is not of that form.
analyzer::ConstOverride parse_define(const std::string& text);

// `--max-states 16777216` or `--max-states 2^24`, as analyze, compile and run take it; throws
// UsageError otherwise.
std::uint64_t parse_max_states(const std::string& text);

struct LoadedSpec {
  grammar::SourceFile source;
  analyzer::Model model;
};

// Loads, parses and resolves; prints warnings and errors to stderr. Nothing on error.
std::optional<LoadedSpec> load_spec(const std::string& path,
                                    const std::vector<analyzer::ConstOverride>& overrides);
std::optional<analyzer::Model> load_model(const std::string& path,
                                          const std::vector<analyzer::ConstOverride>& overrides);

}  // namespace rewardc::driver
