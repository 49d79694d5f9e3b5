// Writes the random specs of the differential tests: spec_<k>.rwd with task t<k>, generated
// from seed first_seed + k, for k = 0 .. count-1.
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "tests/support/spec_generator.hpp"

namespace {

bool parse(std::string_view text, std::uint64_t& value) {
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t first_seed = 0;
  std::uint64_t count = 0;
  if (argc != 4 || !parse(argv[2], first_seed) || !parse(argv[3], count)) {
    std::fprintf(stderr, "usage: write_specs DIRECTORY FIRST_SEED COUNT\n");
    return 2;
  }
  std::filesystem::path dir(argv[1]);
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) {
    std::fprintf(stderr, "write_specs: cannot create %s: %s\n", argv[1], error.message().c_str());
    return 1;
  }
  for (std::uint64_t k = 0; k < count; ++k) {
    std::string name = "spec_" + std::to_string(k) + ".rwd";
    std::ofstream out(dir / name, std::ios::binary | std::ios::trunc);
    out << rewardc::testing::generate_spec(first_seed + k, "t" + std::to_string(k));
    out.close();
    if (!out) {
      std::fprintf(stderr, "write_specs: cannot write %s\n", (dir / name).c_str());
      return 1;
    }
  }
  return 0;
}
