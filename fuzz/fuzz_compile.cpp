// Fuzz target: The whole pipeline to codegen::generate_header, as `rewardc compile` runs it, in
// memory.
#include "fuzz/fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rewardc::fuzz::run_pipeline(data, size, rewardc::fuzz::Stage::compile);
  return 0;
}
