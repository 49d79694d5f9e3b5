// The RNG against reference values computed from the algorithms' definitions (an independent
// Python implementation; the jump by 128 squarings of xoshiro's 256x256 GF(2) matrix).
#include <catch2/catch.hpp>

#include <array>
#include <cstdint>
#include <vector>

#include <rewardc/rng.hpp>

using rewardc::Rng;
using rewardc::SplitMix64;

TEST_CASE("SplitMix64 from seed 0 gives the published outputs") {
  SplitMix64 g(0);
  CHECK(g.next() == 0xe220a8397b1dcdafULL);
  CHECK(g.next() == 0x6e789e6aa1b965f4ULL);
  CHECK(g.next() == 0x06c45d188009454fULL);
  CHECK(g.next() == 0xf88bb8a8724c81ecULL);
}

TEST_CASE("xoshiro256++ from state {1, 2, 3, 4}") {
  Rng rng;
  rng.set_state({1, 2, 3, 4});
  // The first output is rotl(1 + 4, 23) + 1 = 5 * 2^23 + 1 by hand.
  CHECK(rng.next() == 41943041ULL);
  CHECK(rng.next() == 0x3800067ULL);
  CHECK(rng.next() == 0xcc00003800067ULL);
  CHECK(rng.next() == 0xcc201994400b2ULL);
}

TEST_CASE("seeding goes through SplitMix64") {
  Rng rng(42);
  CHECK(rng.state() == Rng::State{0xbdd732262feb6e95ULL, 0x28efe333b266f103ULL,
                                  0x47526757130f9f52ULL, 0x581ce1ff0e4ae394ULL});
  CHECK(rng.next() == 0xd0764d4f4476689fULL);
  CHECK(rng.next() == 0x519e4174576f3791ULL);
  CHECK(rng.next() == 0xfbe07cfb0c24ed8cULL);
  CHECK(rng.next() == 0xb37d9f600cd835b8ULL);
}

TEST_CASE("jump advances by 2^128 steps") {
  Rng rng;
  rng.set_state({1, 2, 3, 4});
  rng.jump();
  CHECK(rng.state() == Rng::State{0x8c7a153956b5f3d1ULL, 0x701f1a713401d85eULL,
                                  0x6527f66a65469085ULL, 0x8386b786c4408050ULL});
}

TEST_CASE("streams are jumps of the seeded state") {
  Rng a(9, 2);
  Rng b(9);
  b.jump();
  b.jump();
  CHECK(a == b);
  CHECK_FALSE(Rng(9, 1) == Rng(9, 0));
  CHECK(Rng(9, 1).next() != Rng(9, 0).next());
}

TEST_CASE("bounded draws follow Lemire's method") {
  Rng rng(7);
  const std::array<std::uint64_t, 8> bounds{
      1, 2, 3, 6, 10, 1000, (std::uint64_t{1} << 63) + 1, ~std::uint64_t{0}};
  const std::array<std::uint64_t, 8> expected{
      0, 0, 2, 2, 9, 465, 6676864459485434304ULL, 6084463542373836071ULL};
  for (std::size_t i = 0; i < bounds.size(); ++i) {
    CHECK(rng.below(bounds[i]) == expected[i]);
  }
}

TEST_CASE("bounded draws stay in range and are close to uniform") {
  Rng rng(2024);
  for (std::uint64_t bound : {1ULL, 2ULL, 3ULL, 7ULL, 1000ULL}) {
    for (int i = 0; i < 1000; ++i) {
      CHECK(rng.below(bound) < bound);
    }
  }
  // Chi-square with 6 cells (5 degrees of freedom): the 99.9% quantile is 20.5.
  constexpr int cells = 6;
  constexpr int draws = 60000;
  std::array<int, cells> counts{};
  for (int i = 0; i < draws; ++i) {
    ++counts[rng.below(cells)];
  }
  double chi2 = 0;
  for (int c : counts) {
    const double expected = double(draws) / cells;
    chi2 += (c - expected) * (c - expected) / expected;
  }
  CHECK(chi2 < 20.5);
  // A bound just above 2^63 rejects almost half the raw draws; the result must still
  // split evenly around 2^62 (a biased modulo would not).
  int upper = 0;
  const std::uint64_t big = (std::uint64_t{1} << 63) + 1;
  for (int i = 0; i < 10000; ++i) {
    if (rng.below(big) >= big / 2) {
      ++upper;
    }
  }
  CHECK(upper > 4700);
  CHECK(upper < 5300);
}

TEST_CASE("uniform draws u satisfy 0 <= u < 1 with 53 bits") {
  Rng rng(7);
  CHECK(rng.uniform() == 0.05536043647833311);
  CHECK(rng.uniform() == 0.17211585444811772);
  CHECK(rng.uniform() == 0.7175761283586594);
  double sum = 0;
  for (int i = 0; i < 100000; ++i) {
    const double u = rng.uniform();
    REQUIRE(u >= 0.0);
    REQUIRE(u < 1.0);
    sum += u;
  }
  CHECK(sum / 100000 == Approx(0.5).margin(0.005));
  Rng top;
  top.set_state({1, 2, 3, 4});
  Rng copy = top;
  CHECK(top.uniform() == double(copy.next() >> 11) / 9007199254740992.0);
}

TEST_CASE("state save and restore replays the sequence") {
  Rng rng(5);
  rng.next();
  const Rng::State saved = rng.state();
  std::vector<std::uint64_t> first;
  for (int i = 0; i < 5; ++i) {
    first.push_back(rng.next());
  }
  Rng other(99);
  other.set_state(saved);
  for (int i = 0; i < 5; ++i) {
    CHECK(other.next() == first[std::size_t(i)]);
  }
}
