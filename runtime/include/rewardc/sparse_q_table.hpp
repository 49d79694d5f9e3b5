// The merged modules' Q-rows: only the states that detection marked are stored, each under
// its merged module and the pair of its constituents' states, in the order they were marked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rewardc {

// A merged module's state: its two constituents' own states. The constituents' indices are
// mixed-radix numbers over their sensors, so the pair is one over the union's sensors (a
// sensor both read appears twice, and only its consistent combinations ever occur); a pair
// cannot overflow where a product of two large state counts would.
struct MergedKey {
  std::uint32_t merged = 0;  // which merged module, in creation order
  std::uint64_t first = 0;   // its first constituent's state
  std::uint64_t second = 0;  // its second's

  friend bool operator==(const MergedKey&, const MergedKey&) = default;
};

// Open addressing with linear probing over a power-of-two slot array, at most half full.
// Lookups, the hot path, allocate nothing; an insertion may grow the arrays (a merge event,
// rare and bounded by the caller's limit on rows).
class SparseQTable {
 public:
  static constexpr std::uint32_t none = std::numeric_limits<std::uint32_t>::max();

  SparseQTable() = default;
  explicit SparseQTable(std::int32_t actions) : actions_(actions) {
    if (actions <= 0) {
      throw std::invalid_argument("a sparse Q-table needs at least one action");
    }
  }

  std::int32_t actions() const { return actions_; }
  std::size_t rows() const { return keys_.size(); }

  // The row stored for key, or none.
  std::uint32_t find(const MergedKey& key) const {
    if (slots_.empty()) {
      return none;
    }
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t at = hash(key) & mask;; at = (at + 1) & mask) {
      const std::uint32_t row = slots_[at];
      if (row == none) {
        return none;
      }
      if (keys_[row] == key) {
        return row;
      }
    }
  }

  // Stores a new row for key (which must not be stored yet) with the given values and no
  // visits; returns its number.
  std::uint32_t insert(const MergedKey& key, std::span<const float> values) {
    if (values.size() != std::size_t(actions_)) {
      throw std::invalid_argument("a sparse Q-table row of " + std::to_string(values.size()) +
                                  " values; the table has " + std::to_string(actions_) +
                                  " actions");
    }
    if (keys_.size() >= std::size_t(none) - 1) {
      throw std::length_error("a sparse Q-table holds at most 2^32 - 2 rows");
    }
    if ((keys_.size() + 1) * 2 > slots_.size()) {
      rehash(slots_.empty() ? 64 : slots_.size() * 2);
    }
    const auto row = std::uint32_t(keys_.size());
    keys_.push_back(key);
    q_.insert(q_.end(), values.begin(), values.end());
    visits_.insert(visits_.end(), std::size_t(actions_), 0u);
    place(row);
    return row;
  }

  float* row(std::uint32_t r) { return q_.data() + std::size_t(r) * std::size_t(actions_); }
  const float* row(std::uint32_t r) const {
    return q_.data() + std::size_t(r) * std::size_t(actions_);
  }
  std::uint32_t* visit_row(std::uint32_t r) {
    return visits_.data() + std::size_t(r) * std::size_t(actions_);
  }
  const std::uint32_t* visit_row(std::uint32_t r) const {
    return visits_.data() + std::size_t(r) * std::size_t(actions_);
  }
  const MergedKey& key(std::uint32_t r) const { return keys_[r]; }

  // Row by row in insertion order, for checkpoints.
  std::span<const MergedKey> keys() const { return keys_; }
  std::span<const float> values() const { return q_; }
  std::span<const std::uint32_t> visit_counts() const { return visits_; }
  std::span<float> values() { return q_; }
  std::span<std::uint32_t> visit_counts() { return visits_; }

  // Memory the rows and the slots hold, in bytes.
  std::size_t bytes() const {
    return keys_.capacity() * sizeof(MergedKey) + q_.capacity() * sizeof(float) +
           visits_.capacity() * sizeof(std::uint32_t) + slots_.capacity() * sizeof(std::uint32_t);
  }

 private:
  static std::size_t hash(const MergedKey& key) {
    // splitmix64's finalizer over the three fields: consecutive states spread over the slots.
    auto mix = [](std::uint64_t z) {
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    };
    return std::size_t(mix(key.first ^ mix(key.second ^ mix(std::uint64_t(key.merged) + 1))));
  }
  void place(std::uint32_t row) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t at = hash(keys_[row]) & mask;
    while (slots_[at] != none) {
      at = (at + 1) & mask;
    }
    slots_[at] = row;
  }
  void rehash(std::size_t slots) {
    slots_.assign(slots, none);
    for (std::uint32_t r = 0; r < std::uint32_t(keys_.size()); ++r) {
      place(r);
    }
  }

  std::int32_t actions_ = 1;
  std::vector<MergedKey> keys_;
  std::vector<float> q_;
  std::vector<std::uint32_t> visits_;
  std::vector<std::uint32_t> slots_;
};

}  // namespace rewardc
