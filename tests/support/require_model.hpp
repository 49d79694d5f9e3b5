// The Model of a spec that must resolve; a test fails with the diagnostics when it does not.
#pragma once

#include <catch2/catch.hpp>

#include "tests/support/front_end.hpp"

namespace rewardc::testing {

inline analyzer::Model require_model(const std::string& text) {
  FrontEndResult result = run_front_end(text);
  INFO(result.diagnostics);
  REQUIRE(result.model);
  return std::move(*result.model);
}

}  // namespace rewardc::testing
