// The runtime's only source of randomness: xoshiro256++ seeded through SplitMix64, with its
// own bounded-integer and [0, 1) draws, so a seed gives the same run with any standard library.
#pragma once

#include <array>
#include <cstdint>
#include <limits>

namespace rewardc {

// Used only to expand a 64-bit seed into xoshiro's 256-bit state, as its authors recommend:
// nearby seeds then give unrelated states, and the state is never all zero.
class SplitMix64 {
 public:
  explicit constexpr SplitMix64(std::uint64_t seed) : state_(seed) {}

  constexpr std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

  // SplitMix64(s.state()) continues s's sequence: for saving a stream with its owner.
  constexpr std::uint64_t state() const { return state_; }

 private:
  std::uint64_t state_;
};

class Rng {
 public:
  using result_type = std::uint64_t;
  using State = std::array<std::uint64_t, 4>;

  // Stream `stream` of `seed` starts 2^128 * stream draws after stream 0, so streams never
  // overlap in any feasible run. Costs one jump (about 1 us) per stream number.
  explicit constexpr Rng(std::uint64_t seed = 0, std::uint64_t stream = 0) {
    SplitMix64 expand(seed);
    for (auto& word : s_) {
      word = expand.next();
    }
    for (std::uint64_t i = 0; i < stream; ++i) {
      jump();
    }
  }

  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return std::numeric_limits<result_type>::max(); }

  constexpr std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }
  constexpr std::uint64_t operator()() { return next(); }

  // Uniform on [0, bound), bound > 0: Lemire's nearly-divisionless method (2019). The
  // division only happens when the low product falls in the biased zone, which is rare.
  constexpr std::uint64_t below(std::uint64_t bound) {
    std::uint64_t x = next();
    Wide m = static_cast<Wide>(x) * bound;
    auto low = static_cast<std::uint64_t>(m);
    if (low < bound) {
      const std::uint64_t threshold = (0 - bound) % bound;
      while (low < threshold) {
        x = next();
        m = static_cast<Wide>(x) * bound;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }

  // Uniform on [0, 1) with 53 random bits: every value a multiple of 2^-53, exactly.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Equivalent to 2^128 calls of next(); the authors' jump polynomial.
  constexpr void jump() { apply_polynomial(kJump); }
  // Equivalent to 2^192 calls of next().
  constexpr void long_jump() { apply_polynomial(kLongJump); }

  constexpr State state() const { return s_; }
  // For checkpoints: an all-zero state is xoshiro's one fixed point and is never produced by
  // seeding, so callers should refuse it.
  constexpr void set_state(const State& state) { s_ = state; }

  friend constexpr bool operator==(const Rng&, const Rng&) = default;

 private:
  __extension__ using Wide = unsigned __int128;

  static constexpr State kJump = {0x180ec6d33cfd0abaULL, 0xd5a61266f0c9392cULL,
                                  0xa9582618e03fc9aaULL, 0x39abdc4529b1661cULL};
  static constexpr State kLongJump = {0x76e15d3efefdcbbfULL, 0xc5004e441c522fb3ULL,
                                      0x77710069854ee241ULL, 0x39109bb02acbe635ULL};

  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

  constexpr void apply_polynomial(const State& poly) {
    State acc{};
    for (std::uint64_t word : poly) {
      for (int b = 0; b < 64; ++b) {
        if (word & (std::uint64_t{1} << b)) {
          for (int i = 0; i < 4; ++i) {
            acc[i] ^= s_[i];
          }
        }
        next();
      }
    }
    s_ = acc;
  }

  State s_{};
};

}  // namespace rewardc
