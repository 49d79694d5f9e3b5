// Golden files of the CLI tests: a report compared byte for byte with its file under
// tests/cli/golden/, rewritten instead when REWARDC_UPDATE_GOLDEN=1 (then review the diff).
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

namespace rewardc::testing {

// Reports name the spec as given on the command line; goldens hold it relative to the tree.
inline std::string relative(std::string text) {
  const std::string prefix = source_path("");
  for (std::size_t at; (at = text.find(prefix)) != std::string::npos;) {
    text.erase(at, prefix.size());
  }
  return text;
}

inline void check_golden(const std::string& actual, const std::string& golden_name) {
  std::filesystem::path golden = source_path("tests/cli/golden/" + golden_name);
  const char* update = std::getenv("REWARDC_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    std::ofstream(golden, std::ios::binary | std::ios::trunc) << actual;
  }
  REQUIRE(std::filesystem::exists(golden));
  CHECK(actual == read_file(golden));
}

}  // namespace rewardc::testing
