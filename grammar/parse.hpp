// The grammar phase: source text in, syntax tree out, or located diagnostics.
#pragma once

#include <optional>

#include "grammar/ast.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::grammar {

// Parses a whole spec. Stops at the first syntax error (the rest of the text cannot be
// trusted); returns nothing when it reported an error.
std::optional<ast::Spec> parse(const SourceFile& file, Diagnostics& diagnostics);

}  // namespace rewardc::grammar
