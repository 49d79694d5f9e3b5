// Q-tables: one contiguous float32 block per module family (members x states rows, one column
// per action, row-major) and the visit counts n(s, a) that the 1/n step size needs.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>

namespace rewardc {

using QMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using VisitMatrix = Eigen::Matrix<std::uint32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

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
    if (states > std::uint64_t(std::numeric_limits<Eigen::Index>::max()) / std::uint64_t(members)) {
      throw std::length_error("a Q-table of " + std::to_string(members) + " x " +
                              std::to_string(states) + " rows does not fit in 64 bits");
    }
    const auto rows = Eigen::Index(std::uint64_t(members) * states);
    values_.setConstant(rows, actions, initial);
    visits_.setZero(rows, actions);
  }

  std::int64_t members() const { return members_; }
  std::uint64_t states() const { return states_; }
  std::int32_t actions() const { return std::int32_t(values_.cols()); }
  Eigen::Index rows() const { return values_.rows(); }

  Eigen::Index row_of(std::int64_t member, std::uint64_t state) const {
    return Eigen::Index(std::uint64_t(member) * states_ + state);
  }
  float* row(std::int64_t member, std::uint64_t state) {
    return values_.data() + row_of(member, state) * values_.cols();
  }
  const float* row(std::int64_t member, std::uint64_t state) const {
    return values_.data() + row_of(member, state) * values_.cols();
  }
  std::uint32_t* visit_row(std::int64_t member, std::uint64_t state) {
    return visits_.data() + row_of(member, state) * visits_.cols();
  }

  float q(std::int64_t member, std::uint64_t state, std::int32_t action) const {
    return row(member, state)[action];
  }
  float& q(std::int64_t member, std::uint64_t state, std::int32_t action) {
    return row(member, state)[action];
  }
  std::uint32_t visits(std::int64_t member, std::uint64_t state, std::int32_t action) const {
    return visits_(row_of(member, state), action);
  }

  QMatrix& values() { return values_; }
  const QMatrix& values() const { return values_; }
  VisitMatrix& visit_counts() { return visits_; }
  const VisitMatrix& visit_counts() const { return visits_; }

 private:
  std::int64_t members_ = 0;
  std::uint64_t states_ = 0;
  QMatrix values_;
  VisitMatrix visits_;
};

}  // namespace rewardc
