// Runs a spec's text through the grammar and the resolver in-process, for tests that look at
// the Model or at the exact diagnostics a user would see.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"

namespace rewardc::testing {

struct FrontEndResult {
  std::optional<analyzer::Model> model;
  std::string diagnostics;  // formatted exactly as `rewardc check` prints them
  std::size_t error_count = 0;
};

inline FrontEndResult run_front_end(const std::string& text, const std::string& name = "test.rwd",
                                    const std::vector<analyzer::ConstOverride>& overrides = {}) {
  grammar::SourceFile file(name, text);
  grammar::Diagnostics diagnostics;
  FrontEndResult result;
  if (auto spec = grammar::parse(file, diagnostics)) {
    result.model = analyzer::resolve(*spec, overrides, diagnostics);
  }
  result.diagnostics = grammar::format_diagnostics(file, diagnostics);
  result.error_count = diagnostics.error_count();
  return result;
}

}  // namespace rewardc::testing
