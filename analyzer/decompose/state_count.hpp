// State counts that never overflow: exact while they fit 64 bits, a base-2 logarithm past
// that, so a monolithic table over 100,000 goals can still be reported.
#pragma once

#include <cstdint>
#include <string>

namespace rewardc::analyzer {

class StateCount {
 public:
  StateCount() = default;
  explicit StateCount(std::uint64_t value);

  StateCount& operator*=(std::uint64_t factor);
  StateCount& operator*=(const StateCount& other);

  bool exact() const { return exact_; }
  std::uint64_t value() const { return value_; }  // only when exact()
  double log2() const { return log2_; }

  // `409,600`, or `about 2^100008.6` past 64 bits.
  std::string text() const;

 private:
  bool exact_ = true;
  std::uint64_t value_ = 1;
  double log2_ = 0;
};

// `1,638,400`
std::string with_separators(std::uint64_t value);

}  // namespace rewardc::analyzer
