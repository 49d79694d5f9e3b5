// Q-tables: one contiguous float32 block per module family (members x states rows, one column
// per action, row-major) and the visit counts n(s, a) that the 1/n step size needs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

namespace rewardc {

class QTable {
 public:
  QTable() = default;
  // Row `member * states + state` belongs to that member's state, so a family's members sit
  // one after another and a module's whole table is one contiguous slice.
  QTable(std::int64_t members, std::uint64_t states, std::int32_t actions, float initial = 0.0f)
      : members_(members), states_(states) {
    if (members <= 0 || states == 0 || actions <= 0) {
      throw std::invalid_argument("a Q-table needs at least one member, state and action");
    }
    // Plain vectors, not a matrix library: the agent only ever reads rows by pointer, and a
    // generated header then needs nothing but this include directory.
    if (states > std::uint64_t(std::numeric_limits<std::ptrdiff_t>::max()) /
                     (std::uint64_t(members) * std::uint64_t(actions))) {
      throw std::length_error("a Q-table of " + std::to_string(members) + " x " +
                              std::to_string(states) + " rows does not fit in 64 bits");
    }
    rows_ = std::ptrdiff_t(std::uint64_t(members) * states);
    actions_ = actions;
    values_.assign(std::size_t(rows_) * std::size_t(actions), initial);
    visits_.assign(values_.size(), 0);
  }

  std::int64_t members() const { return members_; }
  std::uint64_t states() const { return states_; }
  std::int32_t actions() const { return actions_; }
  std::ptrdiff_t rows() const { return rows_; }

  std::ptrdiff_t row_of(std::int64_t member, std::uint64_t state) const {
    return std::ptrdiff_t(std::uint64_t(member) * states_ + state);
  }
  float* row(std::int64_t member, std::uint64_t state) {
    return values_.data() + row_of(member, state) * actions_;
  }
  const float* row(std::int64_t member, std::uint64_t state) const {
    return values_.data() + row_of(member, state) * actions_;
  }
  std::uint32_t* visit_row(std::int64_t member, std::uint64_t state) {
    return visits_.data() + row_of(member, state) * actions_;
  }

  float q(std::int64_t member, std::uint64_t state, std::int32_t action) const {
    return row(member, state)[action];
  }
  float& q(std::int64_t member, std::uint64_t state, std::int32_t action) {
    return row(member, state)[action];
  }
  std::uint32_t visits(std::int64_t member, std::uint64_t state, std::int32_t action) const {
    return visits_[std::size_t(row_of(member, state) * actions_ + action)];
  }

  // Every row, one after another (rows() x actions(), row-major).
  std::span<float> values() { return values_; }
  std::span<const float> values() const { return values_; }
  std::span<std::uint32_t> visit_counts() { return visits_; }
  std::span<const std::uint32_t> visit_counts() const { return visits_; }

 private:
  std::int64_t members_ = 0;
  std::uint64_t states_ = 0;
  std::ptrdiff_t rows_ = 0;
  std::int32_t actions_ = 0;
  std::vector<float> values_;
  std::vector<std::uint32_t> visits_;
};

}  // namespace rewardc
