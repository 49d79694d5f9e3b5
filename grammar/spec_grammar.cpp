// The one translation unit that compiles the Spirit X3 grammar.
#include "grammar/spec_grammar_def.hpp"

namespace rewardc::grammar::x3_rules {

BOOST_SPIRIT_INSTANTIATE(spec_type, Iterator, context_type)

spec_type const& spec() {
  return spec_rule;
}

bool is_keyword(std::string_view word) {
  auto first = word.begin();
  return x3::parse(first, word.end(), keyword >> x3::eoi);
}

}  // namespace rewardc::grammar::x3_rules
