// How many random inputs a test over them takes: all of them in a full run, half in the
// sanitizer pass (REWARDC_TEST_SAMPLE, set by scripts/configure.sh asan), where each spec's
// analysis runs about four times slower; docs/testing.md says what the sample keeps.
#pragma once

#ifndef REWARDC_TEST_SAMPLE
#define REWARDC_TEST_SAMPLE 0
#endif

namespace rewardc::testing {

inline constexpr bool sampled_run = REWARDC_TEST_SAMPLE != 0;

constexpr int sample_count(int full) {
  return sampled_run ? full / 2 : full;
}

}  // namespace rewardc::testing
