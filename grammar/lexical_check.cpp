#include "grammar/lexical_check.hpp"

#include <fmt/format.h>

namespace rewardc::grammar {

namespace {

// Length of the well-formed UTF-8 sequence at `i`, or 0 when it is not one.
std::size_t utf8_sequence_length(const std::string& text, std::size_t i) {
  auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  unsigned char lead = byte(i);
  std::size_t length = 0;
  unsigned int min_code = 0;
  unsigned int code = 0;
  if (lead >= 0xC2 && lead <= 0xDF) {
    length = 2;
    code = lead & 0x1F;
    min_code = 0x80;
  } else if (lead >= 0xE0 && lead <= 0xEF) {
    length = 3;
    code = lead & 0x0F;
    min_code = 0x800;
  } else if (lead >= 0xF0 && lead <= 0xF4) {
    length = 4;
    code = lead & 0x07;
    min_code = 0x10000;
  } else {
    return 0;
  }
  if (i + length > text.size()) {
    return 0;
  }
  for (std::size_t k = 1; k < length; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) {
      return 0;
    }
    code = (code << 6) | (byte(i + k) & 0x3F);
  }
  if (code < min_code || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
    return 0;
  }
  return length;
}

ast::Span span_at(std::size_t begin, std::size_t length) {
  return {static_cast<std::uint32_t>(begin), static_cast<std::uint32_t>(begin + length)};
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
                 "non-ASCII character outside a comment: names, numbers and symbols are ASCII");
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
