// Runs a program with arguments and stdin, capturing its exit status and output, so that
// tests can drive the `rewardc` binary the way a user does.
#pragma once

#include <string>
#include <vector>

namespace rewardc::testing {

struct CommandResult {
  int exit_code = -1;  // -1 when the program did not exit normally (a crash)
  std::string out;
  std::string err;
};

// With `interrupt_after_ms` >= 0, the program is sent SIGINT (what Ctrl-C sends) that many
// milliseconds after it starts.
CommandResult run_command(const std::vector<std::string>& argv, const std::string& input = "",
                          int interrupt_after_ms = -1);

// Runs the built `rewardc` with the given arguments.
CommandResult run_rewardc(const std::vector<std::string>& args, const std::string& input = "",
                          int interrupt_after_ms = -1);

// The text of a file below the source tree, such as "examples/sid.rwd".
std::string read_source_file(const std::string& relative_path);
std::string source_path(const std::string& relative_path);

}  // namespace rewardc::testing
