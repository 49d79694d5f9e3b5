// The analysis's own errors and warnings, located: every spec in
// tests/analyzer/analysis_cases/ is analyzed and its diagnostics compared with the golden
// `.err` beside it. `error_*` specs must be refused, `warning_*` specs must analyze. A first
// line `// max-states: N` sets that option.
//
// To regenerate the goldens after an intended change of wording, run with
// REWARDC_UPDATE_GOLDEN=1 and review the diff.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include "tests/support/analysis.hpp"
#include "tests/support/files.hpp"
#include "tests/support/run_command.hpp"

using rewardc::testing::read_file;

namespace fs = std::filesystem;

TEST_CASE("analysis errors and warnings match their goldens", "[analysis_diagnostics]") {
  fs::path folder = rewardc::testing::source_path("tests/analyzer/analysis_cases");
  std::vector<fs::path> cases;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (entry.path().extension() == ".rwd") {
      cases.push_back(entry.path());
    }
  }
  std::sort(cases.begin(), cases.end());
  REQUIRE(cases.size() >= 8);
  const char* update = std::getenv("REWARDC_UPDATE_GOLDEN");
  for (const fs::path& rwd : cases) {
    const std::string name = rwd.filename().string();
    DYNAMIC_SECTION(name) {
      std::string text = read_file(rwd);
      rewardc::analyzer::DecomposeOptions options;
      const std::string marker = "// max-states: ";
      if (text.rfind(marker, 0) == 0) {
        options.max_states = std::stoull(text.substr(marker.size()));
      }
      auto result = rewardc::testing::run_analysis(text, options, name);
      INFO(result.diagnostics);
      CHECK(result.decomposition.has_value() == (name.rfind("warning_", 0) == 0));
      CHECK_FALSE(result.diagnostics.empty());
      fs::path golden = rwd;
      golden.replace_extension(".err");
      if (update != nullptr && std::string(update) == "1") {
        std::ofstream(golden, std::ios::binary | std::ios::trunc) << result.diagnostics;
      }
      CHECK(result.diagnostics == read_file(golden));
    }
  }
}
