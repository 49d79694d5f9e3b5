// The value classes of a group's slots: values of a slot that no term of the group can tell
// apart, because every read of the slot is a comparison with a constant. Enumerating one
// value per class decides separability exactly on domains far too large to enumerate whole.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"

namespace rewardc::analyzer {

// Per slot of `slots` (in that order): the lowest value of each class, ascending, the first
// being the domain's lowest value. A slot that some term reads in any other way (in
// arithmetic, as a condition, compared with another slot, as an index) gets every value of its
// domain; such a list is left empty to stand for the whole domain, which may be huge.
struct ValueClasses {
  std::vector<std::vector<std::int32_t>> representatives;
  // Whether slot j's values were collapsed into fewer classes than its domain has.
  bool collapsed(std::size_t j) const { return !representatives[j].empty(); }
};

// `work_limit` bounds the nodes visited; past it every slot keeps its whole domain (which is
// always sound: classes only ever merge values that are provably equivalent).
ValueClasses value_classes(const Model& model, const std::vector<Term>& terms,
                           std::span<const std::int32_t> group_terms, std::span<const SlotId> slots,
                           std::int64_t work_limit);

}  // namespace rewardc::analyzer
