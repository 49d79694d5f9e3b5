// Reading test data and outputs whole, so that a test compares a file with what it expects.
#pragma once

#include <filesystem>
#include <string>

namespace rewardc::testing {

// The bytes of a file; throws std::runtime_error naming it when it cannot be read.
std::string read_file(const std::filesystem::path& path);

}  // namespace rewardc::testing
