#include "grammar/lexical_check.hpp"

#include <cctype>
#include <string_view>

#include <fmt/format.h>

namespace rewardc::grammar {

namespace {

ast::Span span_at(std::size_t begin, std::size_t length) {
  return {static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(begin + length)};
}

// Printable ASCII that no token of the language contains.
bool is_stray(char c) {
  return std::string_view("@#$%^&|~?\\'\"`").find(c) != std::string_view::npos;
}

std::string stray_message(char c) {
  std::string message = fmt::format("unexpected character '{}'", c);
  if (c == '&') {
    message += "; write 'and' for a logical and";
  } else if (c == '|') {
    message += "; write 'or' for a logical or";
  } else {
    message += "; it has no meaning in a spec";
  }
  return message;
}

}  // namespace

bool lexical_check(const SourceFile& file, Diagnostics& diagnostics) {
  const std::string& text = file.text();
  std::size_t errors_before = diagnostics.error_count();
  bool in_line_comment = false;
  std::size_t block_comment_start = std::string::npos;
  std::size_t last_reported_line = 0;

  auto report = [&](std::size_t at, std::size_t length, std::string message) {
    std::size_t line = file.locate(static_cast<std::uint32_t>(at)).line;
    if (line != last_reported_line) {
      diagnostics.error(span_at(at, length), std::move(message));
      last_reported_line = line;
    }
  };

  for (std::size_t i = 0; i < text.size();) {
    auto c = static_cast<unsigned char>(text[i]);
    bool in_comment = in_line_comment || block_comment_start != std::string::npos;
    if (c >= 0x80) {
      std::size_t length = utf8_sequence_length(text, i);
      if (length == 0) {
        report(i, 1, fmt::format("invalid byte 0x{:02X}: a spec must be ASCII or UTF-8 text", c));
        ++i;
      } else {
        if (!in_comment) {
          report(i, length,
                 fmt::format("non-ASCII character '{}' outside a comment: names, numbers and "
                             "symbols are ASCII",
                             text.substr(i, length)));
        }
        i += length;
      }
      continue;
    }
    if (c == '\n') {
      in_line_comment = false;
      ++i;
      continue;
    }
    if ((c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7F) {
      report(i, 1, fmt::format("control character 0x{:02X} is not allowed in a spec", c));
      ++i;
      continue;
    }
    if (!in_comment && c == '/' && i + 1 < text.size()) {
      if (text[i + 1] == '/') {
        in_line_comment = true;
        i += 2;
        continue;
      }
      if (text[i + 1] == '*') {
        block_comment_start = i;
        i += 2;
        continue;
      }
    }
    if (!in_comment && (std::isalpha(c) || c == '_')) {
      // A whole word, so that a number's exponent or a name's digits are not words of their
      // own; numbers start with a digit and are not limited here.
      std::size_t end = i;
      while (end < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[end])) || text[end] == '_')) {
        ++end;
      }
      if (end - i > max_name_length) {
        report(i, end - i,
               fmt::format("this name has {} characters; a name may have at most {}", end - i,
                           max_name_length));
      }
      i = end;
      continue;
    }
    if (!in_comment && std::isdigit(c)) {
      // Skip the digits and letters of a number (`1e5`), which are not a name.
      while (i < text.size() &&
             (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) {
        ++i;
      }
      continue;
    }
    if (!in_comment && is_stray(static_cast<char>(c))) {
      report(i, 1, stray_message(static_cast<char>(c)));
      ++i;
      continue;
    }
    if (block_comment_start != std::string::npos && c == '*' && i + 1 < text.size() &&
        text[i + 1] == '/') {
      block_comment_start = std::string::npos;
      i += 2;
      continue;
    }
    ++i;
  }
  if (block_comment_start != std::string::npos) {
    diagnostics.error(span_at(block_comment_start, 2),
                      "unterminated block comment: '/*' has no matching '*/'");
  }
  return diagnostics.error_count() == errors_before;
}

}  // namespace rewardc::grammar
