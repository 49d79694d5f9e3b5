// Fuzz target: The front end, then analyzer::decompose and the three reports, as `rewardc analyze`
// runs them.
#include "fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rewardc::fuzz::run_pipeline(data, size, rewardc::fuzz::Stage::analyze);
  return 0;
}
