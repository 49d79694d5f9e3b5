// A byte range of a spec's source text: what every later phase keeps to point at the source,
// in a header of its own so that they need not include the syntax tree (and Boost) for it.
#pragma once

#include <cstdint>

namespace rewardc::ast {

// Byte offsets into the source text, [begin, end).
struct Span {
  std::uint32_t begin = 0;
  std::uint32_t end = 0;
};

}  // namespace rewardc::ast
