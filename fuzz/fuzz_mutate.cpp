// Fuzz target, structure-aware: the whole pipeline (as fuzz_compile), with a custom mutator
// and cross-over that edit specs at the level of tokens and declarations (spec_mutator.hpp).
#include <cstring>

#include "fuzz/fuzz_support.hpp"
#include "fuzz/spec_mutator.hpp"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rewardc::fuzz::run_pipeline(data, size, rewardc::fuzz::Stage::compile);
  return 0;
}

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  std::string text(reinterpret_cast<const char*>(data), size);
  std::string mutated = rewardc::fuzz::mutate_spec(text, max_size, seed, LLVMFuzzerMutate);
  std::memcpy(data, mutated.data(), mutated.size());
  return mutated.size();
}

extern "C" std::size_t LLVMFuzzerCustomCrossOver(const std::uint8_t* data1, std::size_t size1,
                                                 const std::uint8_t* data2, std::size_t size2,
                                                 std::uint8_t* out, std::size_t max_out_size,
                                                 unsigned int seed) {
  std::string mixed = rewardc::fuzz::cross_over_specs(
      std::string(reinterpret_cast<const char*>(data1), size1),
      std::string(reinterpret_cast<const char*>(data2), size2), max_out_size, seed);
  std::memcpy(out, mixed.data(), mixed.size());
  return mixed.size();
}
