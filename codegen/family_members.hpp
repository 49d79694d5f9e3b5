// A family member's binders and sensor slots as C++ over its number `m`, as the member functions of
// a family's one struct compute them at run time (docs/codegen.md, "A family is one type").
#pragma once

#include <cstddef>
#include <string>

#include "analyzer/decompose/decomposition.hpp"

namespace rewardc::codegen {

// Member m's digit of axis a, 0 .. size - 1: mixed radix, the last axis fastest.
std::string digit_code(const analyzer::Family& family, std::size_t a);

// How far member m's k-th sensor is from member 0's: `stride * m` when it moves linearly
// with m (one axis, or a box of whole rows), else a term per axis from m's digits; empty
// when it does not move.
std::string offset_code(const analyzer::Family& family, std::size_t k);

// The family binders' values for member m, as the reward and range functions read them. A
// function may read only some (a range scaled by `DUST[c]` does not need `r`).
std::string member_binders(const analyzer::Family& family);

// `static constexpr std::int32_t <function>(m)`: member m's `slot`, one of member 0's sensors (an
// achievement or a relabelled slot), moved as that sensor moves from member to member.
std::string member_slot_function(const analyzer::Module& m, const analyzer::Family* family,
                                 analyzer::SlotId slot, const char* function);

}  // namespace rewardc::codegen
