// Disjoint sets over 0 .. n-1 with path halving: how the analyzer groups slots that terms
// share, and how the separability tests join interacting slots.
#pragma once

#include <cstddef>
#include <numeric>
#include <vector>

namespace rewardc::analyzer {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  }
  void unite(std::size_t a, std::size_t b) { parent_[find(a)] = find(b); }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace rewardc::analyzer
