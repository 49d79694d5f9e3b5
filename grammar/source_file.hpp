// A spec's text with its name and line table, so that byte offsets can be shown as
// `file:line:col` and the line they fall on.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rewardc::grammar {

struct LineColumn {
  std::uint32_t line = 1;    // 1-based
  std::uint32_t column = 1;  // 1-based, in bytes
};

class SourceFile {
 public:
  // A leading UTF-8 byte order mark is dropped: text() starts after it.
  SourceFile(std::string name, std::string text);

  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }

  LineColumn locate(std::uint32_t offset) const;
  // The text of the given 1-based line, without its line terminator.
  std::string_view line_text(std::uint32_t line) const;

 private:
  std::string name_;
  std::string text_;
  std::vector<std::uint32_t> line_starts_;
};

// Length of the well-formed UTF-8 sequence starting at byte `i` of `text` (1 for ASCII), or 0
// when the bytes there are not one.
std::size_t utf8_sequence_length(std::string_view text, std::size_t i);

}  // namespace rewardc::grammar
