// Exit statuses of `rewardc` and `rewardc_experiments`, and the error that ends a command as a
// usage error (docs/cli.md).
#pragma once

#include <string>

namespace rewardc::command_line {

inline constexpr int exit_ok = 0;
inline constexpr int exit_spec_error = 1;   // the spec, its analysis or a file
inline constexpr int exit_usage_error = 2;  // the command line itself

// The command line is wrong: printed as one line `PROGRAM: error: MESSAGE`, exit status 2.
struct UsageError {
  std::string message;
};

}  // namespace rewardc::command_line
