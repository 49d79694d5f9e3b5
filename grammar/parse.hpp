// The grammar phase: source text in, syntax tree out, or located diagnostics.
#pragma once

#include <cstddef>
#include <optional>

#include "grammar/ast.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::grammar {

// A spec longer than this is refused before it is looked at: every later phase's time and
// memory grows with the text, and no hand-written spec comes near it (docs/language.md).
inline constexpr std::size_t max_spec_bytes = std::size_t{1} << 20;

// Parses a whole spec. Stops at the first syntax error (the rest of the text cannot be
// trusted); returns nothing when it reported an error.
std::optional<ast::Spec> parse(const SourceFile& file, Diagnostics& diagnostics);

}  // namespace rewardc::grammar
