// The checks that come before parsing: bytes the language does not allow, block comments
// that never end and over-long names. Doing them first gives located messages that a grammar
// failure could not.
#pragma once

#include <cstddef>

#include "grammar/diagnostics.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::grammar {

// Names (and every other word) longer than this are refused: they end up in messages,
// reports and generated C++ identifiers, and no spec needs them.
inline constexpr std::size_t max_name_length = 255;

// Reports every offending byte sequence (at most one per line) and returns true when the
// text is fit to parse.
bool lexical_check(const SourceFile& file, Diagnostics& diagnostics);

}  // namespace rewardc::grammar
