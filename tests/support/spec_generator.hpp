// A seeded generator of valid random `.rwd` specs that, across seeds, uses every construct of
// the language: the input of the generator coverage test and of the differential tests.
#pragma once

#include <cstdint>
#include <string>

namespace rewardc::testing {

// A spec that parses and resolves without errors and decomposes under the default options.
// The same seed gives the same text on every platform (the generator draws from its own
// SplitMix64, never from <random>). Most specs have at most 2^16 states in all (slots times
// values; actions not counted); about one in seven has more, up to 2^20.
std::string generate_spec(std::uint64_t seed, const std::string& task_name);

}  // namespace rewardc::testing
