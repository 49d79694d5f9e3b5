// Runs a spec's text through the front end and the decomposition in-process, for tests that
// look at the Decomposition or at the diagnostics `rewardc analyze` prints.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "tests/support/front_end.hpp"

namespace rewardc::testing {

struct AnalysisResult {
  analyzer::Model model;
  std::optional<analyzer::Decomposition> decomposition;
  std::string diagnostics;  // as `rewardc analyze` prints them
};

inline AnalysisResult run_analysis(const std::string& text,
                                   const analyzer::DecomposeOptions& options = {},
                                   const std::string& name = "test.rwd") {
  grammar::SourceFile file(name, text);
  grammar::Diagnostics front;
  std::optional<ast::Spec> spec = grammar::parse(file, front);
  INFO(grammar::format_diagnostics(file, front));
  REQUIRE(spec);
  std::optional<analyzer::Model> model = analyzer::resolve(*spec, {}, front);
  REQUIRE(model);
  grammar::Diagnostics diagnostics;
  AnalysisResult result{std::move(*model), std::nullopt, ""};
  result.decomposition = analyzer::decompose(result.model, options, diagnostics);
  result.diagnostics = grammar::format_diagnostics(file, diagnostics);
  return result;
}

// The decomposition of a spec that must analyze; fails the test with the diagnostics if not.
inline AnalysisResult require_analysis(const std::string& text,
                                       const analyzer::DecomposeOptions& options = {}) {
  AnalysisResult result = run_analysis(text, options);
  INFO(result.diagnostics);
  REQUIRE(result.decomposition);
  return result;
}

// The modules' rewards at one observation, summed with the constant offset: what the
// decomposition says the reward is there.
inline double modules_sum(const analyzer::Model& model, const analyzer::Decomposition& d,
                          std::vector<std::int32_t> obs, std::int32_t action) {
  analyzer::TermEvaluator evaluator(model, d.terms, d.pin_values);
  double total = d.constant_offset;
  for (const analyzer::Module& m : d.modules) {
    total += evaluator.module(m, obs, action);
  }
  return total;
}

// The slot named `name` (`visited[2]`); fails the test when the model has none.
inline analyzer::SlotId slot_named(const analyzer::Model& model, const std::string& name) {
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    if (model.slots[s].name == name) {
      return static_cast<analyzer::SlotId>(s);
    }
  }
  FAIL("no slot " << name);
  return -1;
}

}  // namespace rewardc::testing
