// Writes the random specs of the differential tests: spec_<k>.rwd with task t<k>, generated
// from seed first_seed + k, for k = 0 .. count-1, and the fixed family specs family_*.rwd.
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

// Fixed specs beside the random ones: families whose members differ in factors of the binder,
// and sums over two binders of a 2-D sensor, each member compared bit for bit like the rest.
struct FixedSpec {
  const char* name;
  const char* text;
};

constexpr FixedSpec fixed_specs[] = {
    {"family_weighted.rwd",
     "task family_weighted;\nconst N = 12;\nsensor x : 0 .. 3;\n"
     "sensor visited[N] : bool latched depends on x;\nsensor level[N] : 0 .. 2;\n"
     "sensor hot[N] : bool;\naction left, right, stay;\n"
     "reward = sum(i : 0 .. N-1) (i + 1) * visited[i]\n"
     "       + sum(i : 0 .. N-1) level[i] / (i + 1)\n"
     "       - sum(i : 0 .. N-1) (i - 4) * hot[i] / 3;\n"},
    {"family_grid.rwd",
     "task family_grid;\nconst R = 4;\nconst C = 5;\nsensor x : 0 .. 2 depends on x;\n"
     "sensor seen[R][C] : bool latched depends on x;\n"
     "sensor heat[R][C] : 0 .. 2 depends on x;\n"
     "action left, right;\n"
     "reward = sum(r : 0 .. R-1, c : 0 .. C-1) seen[r][c]\n"
     "       + sum(r : 1 .. R-2, c : 1 .. C-2) (r + c) * heat[r][c] / 4;\n"},
};

bool write(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "write_specs: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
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
  for (const FixedSpec& spec : fixed_specs) {
    if (!write(dir / spec.name, spec.text)) {
      return 1;
    }
  }
  for (std::uint64_t k = 0; k < count; ++k) {
    std::string name = "spec_" + std::to_string(k) + ".rwd";
    if (!write(dir / name,
               rewardc::testing::generate_spec(first_seed + k, "t" + std::to_string(k)))) {
      return 1;
    }
  }
  return 0;
}
