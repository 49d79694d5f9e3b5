// The replay driver: a main() for a fuzz target built without libFuzzer (under g++ in the
// normal build), so that ctest runs every corpus file through the target as a regression
// test. Arguments are files or directories (searched recursively). For a target with a
// custom mutator, each file's mutations are run too, so that the mutator itself is tested.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

#include "tests/support/sample.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data,
                                                                     std::size_t size,
                                                                     std::size_t max_size,
                                                                     unsigned int seed);

// libFuzzer's byte-level mutator, which a custom mutator may call; here a small stand-in
// that flips, inserts or erases one byte.
extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size,
                                        std::size_t max_size) {
  static std::uint64_t state = 0;
  state = state * 6364136223846793005ULL + 1442695040888963407ULL;
  auto r = static_cast<std::size_t>(state >> 33);
  if (size == 0 || (r % 3 == 0 && size < max_size)) {
    std::size_t at = size == 0 ? 0 : r % (size + 1);
    std::copy_backward(data + at, data + size, data + size + 1);
    data[at] = static_cast<std::uint8_t>(r >> 8);
    return size + 1;
  }
  if (r % 3 == 1) {
    std::size_t at = r % size;
    std::copy(data + at + 1, data + size, data + at);
    return size - 1;
  }
  data[r % size] ^= static_cast<std::uint8_t>(1u << ((r >> 8) % 8));
  return size;
}

namespace {

namespace fs = std::filesystem;

// Mutations run per corpus file, each applied to the previous one's result: the first 4 of the
// 8 in the sanitizer pass (tests/support/sample.hpp).
constexpr int mutations_per_file = rewardc::testing::sample_count(8);
// Large enough for every corpus file and its growth by a few mutations.
constexpr std::size_t max_mutated_size = 1 << 16;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// With REWARDC_REPLAY_CURRENT=FILE, every input (mutations included) is written to FILE
// before it runs: after a hang or a crash, FILE holds the input that caused it.
void run(const std::string& input) {
  if (const char* current = std::getenv("REWARDC_REPLAY_CURRENT")) {
    std::ofstream(current, std::ios::binary | std::ios::trunc) << input;
  }
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int k = 1; k < argc; ++k) {
    fs::path arg = argv[k];
    if (fs::is_directory(arg)) {
      for (const fs::directory_entry& entry : fs::recursive_directory_iterator(arg)) {
        if (entry.is_regular_file()) {
          files.push_back(entry.path());
        }
      }
    } else if (fs::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "replay: no such file or directory: %s\n", argv[k]);
      return 2;
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "replay: no inputs\n");
    return 2;
  }
  std::sort(files.begin(), files.end());
  double slowest = 0;
  fs::path slowest_file;
  // The targets' corpora share their seeds; each distinct input runs once.
  std::set<std::string> seen;
  for (const fs::path& file : files) {
    std::string input = read_file(file);
    if (!seen.insert(input).second) {
      continue;
    }
    // Printed first, so that the input that crashes is the last name in the log.
    std::fprintf(stderr, "%s\n", file.c_str());
    auto start = std::chrono::steady_clock::now();
    run(input);
    if (LLVMFuzzerCustomMutator != nullptr) {
      std::string mutated = input;
      for (int m = 0; m < mutations_per_file; ++m) {
        std::size_t current = mutated.size();
        mutated.resize(std::max(max_mutated_size, current));
        std::size_t size =
            LLVMFuzzerCustomMutator(reinterpret_cast<std::uint8_t*>(mutated.data()), current,
                                    mutated.size(), static_cast<unsigned>(m));
        mutated.resize(size);
        run(mutated);
      }
    }
    double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (seconds > slowest) {
      slowest = seconds;
      slowest_file = file;
    }
  }
  std::printf("replayed %zu distinct inputs; slowest %.3f s (%s)\n", seen.size(), slowest,
              slowest_file.c_str());
  return 0;
}
