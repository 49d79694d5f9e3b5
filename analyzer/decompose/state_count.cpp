#include "analyzer/decompose/state_count.hpp"

#include <cmath>

#include <fmt/format.h>

namespace rewardc::analyzer {

StateCount::StateCount(std::uint64_t value)
    : value_(value), log2_(std::log2(static_cast<double>(value))) {}

StateCount& StateCount::operator*=(std::uint64_t factor) {
  log2_ += std::log2(static_cast<double>(factor));
  if (exact_) {
    std::uint64_t product = 0;
    if (__builtin_mul_overflow(value_, factor, &product)) {
      exact_ = false;
    } else {
      value_ = product;
    }
  }
  return *this;
}

StateCount& StateCount::operator*=(const StateCount& other) {
  if (other.exact_) {
    return *this *= other.value_;
  }
  exact_ = false;
  log2_ += other.log2_;
  return *this;
}

std::string StateCount::text() const {
  if (exact_) {
    return with_separators(value_);
  }
  return fmt::format("about 2^{:.1f}", log2_);
}

std::string with_separators(std::uint64_t value) {
  std::string digits = std::to_string(value);
  std::string result;
  for (std::size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) {
      result += ',';
    }
    result += digits[i];
  }
  return result;
}

}  // namespace rewardc::analyzer
