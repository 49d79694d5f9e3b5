// The three reports of one analysis side by side, for tests that check they say the same.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "analyzer/report/report.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::testing {

struct Reports {
  std::string text;
  nlohmann::json json;
  std::string dot;
};

inline Reports all_reports(const analyzer::Model& model, const analyzer::Decomposition& d,
                           const grammar::SourceFile& source) {
  return {analyzer::report_text(model, d, source),
          nlohmann::json::parse(analyzer::report_json(model, d, source)),
          analyzer::report_dot(model, d, source)};
}

}  // namespace rewardc::testing
