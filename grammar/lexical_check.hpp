// The checks that come before parsing: bytes the language does not allow and block comments
// that never end. Doing them first gives located messages that a grammar failure could not.
#pragma once

#include "grammar/diagnostics.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::grammar {

// Reports every offending byte sequence (at most one per line) and returns true when the
// text is fit to parse.
bool lexical_check(const SourceFile& file, Diagnostics& diagnostics);

}  // namespace rewardc::grammar
