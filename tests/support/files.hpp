// Reading test data and outputs whole, so that a test compares a file with what it expects.
#pragma once

#include <filesystem>
#include <string>

namespace rewardc::testing {

// The bytes of a file; throws std::runtime_error naming it when it cannot be read.
std::string read_file(const std::filesystem::path& path);

// A fresh directory of a test's own under the system's temporary one, named by `prefix`, the
// process and a count (so that tests running at once, or one after another in a process,
// never share one), and removed with everything in it at the end.
struct TempDir {
  explicit TempDir(const std::string& prefix = "rewardc_test");
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return (path / name).string(); }

  std::filesystem::path path;
};

}  // namespace rewardc::testing
