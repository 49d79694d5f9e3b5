// Fuzz target: grammar::parse and analyzer::resolve: the front end, as `rewardc check` runs it.
#include "fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rewardc::fuzz::run_pipeline(data, size, rewardc::fuzz::Stage::check);
  return 0;
}
