#include "grammar/parse.hpp"

#include <cctype>
#include <string_view>

#include <fmt/format.h>

#include "grammar/lexical_check.hpp"
#include "grammar/spec_grammar.hpp"

namespace rewardc::grammar {

namespace {

bool is_word_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
}

// The span of the token starting at `at`, as a user would delimit it.
ast::Span token_at(const std::string& text, std::size_t at) {
  std::size_t end = at;
  if (at >= text.size()) {
    return {static_cast<std::uint32_t>(at), static_cast<std::uint32_t>(at)};
  }
  if (is_word_char(text[at])) {
    while (end < text.size() && (is_word_char(text[end]) || text[end] == '.')) {
      if (text[end] == '.' && !std::isdigit(static_cast<unsigned char>(text[at]))) {
        break;
      }
      if (text[end] == '.' && end + 1 < text.size() && text[end + 1] == '.') {
        break;
      }
      ++end;
    }
  } else {
    static const char* const pairs[] = {"==", "!=", "<=", ">=", ".."};
    end = at + 1;
    for (const char* pair : pairs) {
      if (text.compare(at, 2, pair) == 0) {
        end = at + 2;
      }
    }
  }
  return {static_cast<std::uint32_t>(at), static_cast<std::uint32_t>(end)};
}

std::string describe(const std::string& text, ast::Span token) {
  if (token.begin >= text.size()) {
    return "end of file";
  }
  return fmt::format("'{}'", text.substr(token.begin, token.end - token.begin));
}

// At the end of the file, point just after the last character that is not white space, so
// that the quoted line is the one the missing token belongs on, not an empty last line.
ast::Span at_end_of_text(const std::string& text, ast::Span token) {
  if (token.begin < text.size()) {
    return token;
  }
  std::size_t end = text.find_last_not_of(" \t\r\n\f\v");
  auto at = static_cast<std::uint32_t>(end == std::string::npos ? 0 : end + 1);
  return {at, at};
}

}  // namespace

std::optional<ast::Spec> parse(const SourceFile& file, Diagnostics& diagnostics) {
  namespace x3 = boost::spirit::x3;
  if (file.text().size() > max_spec_bytes) {
    // At the first byte past the limit, so that the quoted line is where the spec got too long.
    auto at = static_cast<std::uint32_t>(max_spec_bytes);
    diagnostics.error({at, at + 1},
                      fmt::format("the spec is longer than {} bytes (1 MiB), the most a spec "
                                  "may have",
                                  max_spec_bytes));
    return std::nullopt;
  }
  if (!lexical_check(file, diagnostics)) {
    return std::nullopt;
  }
  const std::string& text = file.text();
  x3_rules::ParseState state{text.data(), 0};
  x3_rules::Iterator first = text.data();
  x3_rules::Iterator last = text.data() + text.size();
  ast::Spec spec;
  try {
    bool ok = x3::phrase_parse(first, last, x3::with<x3_rules::state_tag>(state)[x3_rules::spec()],
                               x3_rules::skipper, spec.declarations);
    if (ok && first == last) {
      return spec;
    }
    // The grammar ends in an expectation of end of input, so this is not reached; report it
    // as a syntax error rather than trusting that.
    ast::Span token = token_at(text, static_cast<std::size_t>(first - text.data()));
    diagnostics.error(token, fmt::format("unexpected {}", describe(text, token)));
  } catch (const x3_rules::SyntaxError& error) {
    ast::Span token = token_at(text, static_cast<std::size_t>(error.where - text.data()));
    std::string found = describe(text, token);
    if (error.name && token.begin < text.size() &&
        x3_rules::is_keyword(std::string_view(text).substr(token.begin, token.end - token.begin))) {
      found += ", which is a reserved keyword and cannot be used as a name";
    }
    // By content: two translation units' copies of one string literal need not share an
    // address (they do not under AddressSanitizer), so comparing pointers is unreliable.
    if (std::string_view(error.message) == x3_rules::declaration_expected &&
        token.end > token.begin && is_word_char(text[token.begin])) {
      found += did_you_mean(text.substr(token.begin, token.end - token.begin),
                            {"task", "const", "sensor", "action", "let", "reward"});
    }
    if (error.complete) {
      diagnostics.error(token, error.message);
    } else {
      diagnostics.error(at_end_of_text(text, token),
                        fmt::format("expected {}, found {}", error.message, found));
    }
  } catch (const x3_rules::NestingTooDeep& error) {
    ast::Span token = token_at(text, static_cast<std::size_t>(error.where - text.data()));
    diagnostics.error(token, fmt::format("expressions nest more than {} levels deep; simplify "
                                         "the expression or split it with 'let'",
                                         x3_rules::max_nesting_depth));
  }
  return std::nullopt;
}

}  // namespace rewardc::grammar
