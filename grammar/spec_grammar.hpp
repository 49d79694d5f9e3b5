// Declares the Spirit X3 rule for a whole spec and the context it is instantiated with, so
// that the grammar's definition is compiled once (spec_grammar.cpp) and used elsewhere.
#pragma once

#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include <boost/spirit/home/x3.hpp>

#include "grammar/ast.hpp"

namespace rewardc::grammar::x3_rules {

namespace x3 = boost::spirit::x3;

using Iterator = const char*;

// Nested constructs deeper than this are refused: each level costs stack in the parser and
// every later phase, and no real spec comes near it.
inline constexpr int max_nesting_depth = 64;

struct ParseState {
  Iterator begin = nullptr;
  int depth = 0;
};

struct state_tag;

// Thrown where the input cannot continue: `message` completes "expected ..., found ...",
// or is the whole message when `complete`. `name`: what was expected is a name.
struct SyntaxError {
  Iterator where;
  const char* message;
  bool complete = false;
  bool name = false;
};

// What the spec expects where a declaration may start; parse() recognizes it to suggest
// the declaration keyword a misspelled word was meant to be.
inline constexpr const char* declaration_expected =
    "a declaration: 'task', 'const', 'sensor', 'action', 'let' or 'reward'";

struct NestingTooDeep {
  Iterator where;
};

// Whitespace and comments; the lexical check has already refused unterminated block comments.
// Only '\n' ends a line comment, as in the lexical check: with x3::eol a lone '\r' ended it
// there, so the rest of the line (a non-ASCII byte the check had allowed as comment) reached
// the word rules (found by fuzzing). Character classes are explicit ASCII sets, because the
// standard encoding's classes assert on bytes above 0x7F.
inline const auto skipper = x3::char_(" \t\r\n\f\v") | ("//" >> *(x3::char_ - '\n')) |
                            ("/*" >> *(x3::char_ - "*/") >> "*/");
using skipper_type = std::remove_cv_t<decltype(skipper)>;

using phrase_context_type = x3::phrase_parse_context<skipper_type>::type;
// `x3::with<state_tag>(state)[...]` over an lvalue state makes exactly this context.
using context_type = x3::context<state_tag, ParseState, phrase_context_type>;

struct spec_class {};
using spec_type = x3::rule<spec_class, std::vector<ast::Declaration>>;

BOOST_SPIRIT_DECLARE(spec_type)

spec_type const& spec();

// Whether `word` is one of the language's reserved keywords.
bool is_keyword(std::string_view word);

}  // namespace rewardc::grammar::x3_rules
