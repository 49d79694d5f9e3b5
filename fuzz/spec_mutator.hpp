// The structure-aware mutations of fuzz_mutate: edits that keep a spec close to valid (a
// number swapped for a boundary value, a name for another name of the spec, declarations
// duplicated, dropped, moved or spliced from another spec, a random valid spec from the test
// generator), so that the fuzzer spends its time past the parser, in the analysis.
#pragma once

#include <cstdint>
#include <string>

namespace rewardc::fuzz {

// One mutation of `text`, chosen by `seed`; the result is at most `max_size` bytes.
// `byte_mutate` is libFuzzer's own mutator (LLVMFuzzerMutate), for the byte-level edits.
using ByteMutate = std::size_t (*)(std::uint8_t* data, std::size_t size, std::size_t max_size);
std::string mutate_spec(const std::string& text, std::size_t max_size, std::uint32_t seed,
                        ByteMutate byte_mutate);

// Declarations of `first` up to a random point, then random declarations of `second`.
std::string cross_over_specs(const std::string& first, const std::string& second,
                             std::size_t max_size, std::uint32_t seed);

}  // namespace rewardc::fuzz
