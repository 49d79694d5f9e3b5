// The one translation unit that compiles the Spirit X3 grammar.
#include "grammar/spec_grammar_def.hpp"

namespace rewardc::grammar::x3_rules {

BOOST_SPIRIT_INSTANTIATE(spec_type, Iterator, context_type)

spec_type const& spec() {
  return spec_rule;
}

}  // namespace rewardc::grammar::x3_rules
