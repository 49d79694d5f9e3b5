// How diagnostics are printed: location, source line, caret, notes; and name suggestions.
#include <catch2/catch.hpp>

#include "grammar/diagnostics.hpp"

using namespace rewardc;
using namespace rewardc::grammar;

TEST_CASE("line and column of offsets") {
  SourceFile file("f.rwd", "ab\ncd\r\n\nxyz");
  CHECK(file.locate(0).line == 1);
  CHECK(file.locate(4).line == 2);
  CHECK(file.locate(4).column == 2);
  CHECK(file.locate(8).line == 4);
  CHECK(file.line_text(2) == "cd");
  CHECK(file.line_text(3).empty());
  CHECK(file.line_text(4) == "xyz");
}

TEST_CASE("a UTF-8 byte order mark is not part of the spec") {
  SourceFile file("f.rwd", "\xEF\xBB\xBFtask t;\nx");
  CHECK(file.text() == "task t;\nx");
  CHECK(file.line_text(1) == "task t;");
  CHECK(file.locate(5).column == 6);  // 't' of the name, as an editor counts it
  // Only at the start: elsewhere it is a character like any other.
  SourceFile inner("g.rwd", "a\xEF\xBB\xBF");
  CHECK(inner.text().size() == 4);
}

TEST_CASE("an error shows the line with a caret and tildes under the token") {
  SourceFile file("f.rwd", "task t;\nreward = visted + 1;\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{17, 23}, "unknown name 'visted'");
  CHECK(format_diagnostics(file, diagnostics) ==
        "f.rwd:2:10: error: unknown name 'visted'\n"
        " reward = visted + 1;\n"
        "          ^~~~~~\n");
  CHECK(diagnostics.has_errors());
}

TEST_CASE("tabs before the token are kept so the caret lines up") {
  SourceFile file("f.rwd", "\tx y\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{3, 4}, "here");
  CHECK(format_diagnostics(file, diagnostics) == "f.rwd:1:4: error: here\n \tx y\n \t  ^\n");
}

TEST_CASE("notes follow their error; unlocated ones take the error's place") {
  SourceFile file("f.rwd", "const a = 1;\nconst a = 2;\n");
  Diagnostics diagnostics;
  auto& d = diagnostics.error(ast::Span{19, 20}, "redefinition of 'a'");
  d.notes.push_back({ast::Span{6, 7}, "'a' was first declared here"});
  d.notes.push_back({std::nullopt, "rename one of them"});
  CHECK(format_diagnostics(file, diagnostics) ==
        "f.rwd:2:7: error: redefinition of 'a'\n"
        " const a = 2;\n"
        "       ^\n"
        "f.rwd:1:7: note: 'a' was first declared here\n"
        " const a = 1;\n"
        "       ^\n"
        "f.rwd:2:7: note: rename one of them\n");
}

TEST_CASE("an error at the end of the file points past the last character") {
  SourceFile file("f.rwd", "task t");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{6, 6}, "expected ';'");
  CHECK(format_diagnostics(file, diagnostics) ==
        "f.rwd:1:7: error: expected ';'\n task t\n       ^\n");
}

TEST_CASE("command-line errors have no location") {
  SourceFile file("f.rwd", "");
  Diagnostics diagnostics;
  diagnostics.error("-D N: no such const");
  CHECK(format_diagnostics(file, diagnostics) == "rewardc: error: -D N: no such const\n");
}

TEST_CASE("warnings do not count as errors") {
  SourceFile file("f.rwd", "x\n");
  Diagnostics diagnostics;
  diagnostics.warning(ast::Span{0, 1}, "careful");
  CHECK_FALSE(diagnostics.has_errors());
  CHECK(format_diagnostics(file, diagnostics) == "f.rwd:1:1: warning: careful\n x\n ^\n");
}

TEST_CASE("did you mean: the closest name within a few edits") {
  std::vector<std::string> names{"visited", "x", "y", "light_dist", "light"};
  CHECK(closest_name("visted", names) == "visited");
  CHECK(closest_name("lite_dist", names) == "light_dist");
  CHECK(closest_name("ligth", names) == "light");
  CHECK_FALSE(closest_name("z", names));
  CHECK_FALSE(closest_name("completely_different", names));
}

namespace {

// A line of `width` characters 'a'..'z' repeating, so that any window of it is recognisable.
std::string letters(std::size_t width) {
  std::string line;
  for (std::size_t i = 0; i < width; ++i) {
    line += static_cast<char>('a' + i % 26);
  }
  return line;
}

}  // namespace

TEST_CASE("a line of exactly the limit is shown whole") {
  std::string line = letters(max_shown_line_characters);
  SourceFile file("f.rwd", line + "\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{100, 102}, "here");
  CHECK(format_diagnostics(file, diagnostics) ==
        "f.rwd:1:101: error: here\n " + line + "\n " + std::string(100, ' ') + "^~\n");
}

TEST_CASE("a long line is shown as a window around the caret, marked where it is cut") {
  std::string line = letters(1000);
  SourceFile file("f.rwd", line + "\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{500, 503}, "here");
  std::string shown = format_diagnostics(file, diagnostics);
  // 40 characters of context before the caret, 120 in all.
  CHECK(shown == "f.rwd:1:501: error: here\n ..." + line.substr(460, 120) + "...\n    " +
                     std::string(40, ' ') + "^~~\n");
}

TEST_CASE("a long line cut near its start or its end is marked on one side only") {
  std::string line = letters(300);
  SourceFile file("f.rwd", line + "\n");
  Diagnostics start;
  start.error(ast::Span{10, 11}, "near the start");
  CHECK(format_diagnostics(file, start) == "f.rwd:1:11: error: near the start\n " +
                                               line.substr(0, 120) + "...\n " +
                                               std::string(10, ' ') + "^\n");
  Diagnostics end;
  end.error(ast::Span{295, 300}, "near the end");
  // The window keeps its full width: it ends at the line's end and starts 120 before it.
  CHECK(format_diagnostics(file, end) == "f.rwd:1:296: error: near the end\n ..." +
                                             line.substr(180, 120) + "\n    " +
                                             std::string(115, ' ') + "^~~~~\n");
}

TEST_CASE("a token running past the window is underlined up to the cut") {
  std::string line = letters(400);
  SourceFile file("f.rwd", line + "\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{100, 350}, "long token");
  std::string shown = format_diagnostics(file, diagnostics);
  CHECK(shown == "f.rwd:1:101: error: long token\n ..." + line.substr(60, 120) + "...\n    " +
                     std::string(40, ' ') + "^" + std::string(79, '~') + "\n");
}

TEST_CASE("a long line's window counts characters, not bytes") {
  // 200 two-byte characters, then the token: the window must not cut a character in half.
  std::string line;
  for (int i = 0; i < 200; ++i) {
    line += "\xC3\xA9";  // é
  }
  line += "x";
  SourceFile file("f.rwd", line + "\n");
  Diagnostics diagnostics;
  diagnostics.error(ast::Span{400, 401}, "here");
  std::string expected_window;
  for (int i = 0; i < 119; ++i) {
    expected_window += "\xC3\xA9";
  }
  expected_window += "x";
  CHECK(format_diagnostics(file, diagnostics) == "f.rwd:1:401: error: here\n ..." +
                                                     expected_window + "\n    " +
                                                     std::string(119, ' ') + "^\n");
}

TEST_CASE("only the first errors and warnings are kept; the rest are counted") {
  SourceFile file("f.rwd", "x\n");
  Diagnostics diagnostics(3);
  for (int i = 0; i < 10; ++i) {
    Diagnostic& d = diagnostics.error(ast::Span{0, 1}, "error " + std::to_string(i));
    d.notes.push_back({std::nullopt, "a note"});  // attaching to a dropped one is harmless
  }
  diagnostics.warning(ast::Span{0, 1}, "warning");
  CHECK(diagnostics.error_count() == 10);
  CHECK(diagnostics.dropped_errors() == 7);
  CHECK(diagnostics.dropped_warnings() == 0);
  CHECK(diagnostics.all().size() == 4);
  std::string shown = format_diagnostics(file, diagnostics);
  CHECK(shown.find("error 2") != std::string::npos);
  CHECK(shown.find("error 3") == std::string::npos);
  CHECK(shown.find("f.rwd:1:1: warning: warning") != std::string::npos);
  CHECK(shown.substr(shown.rfind("rewardc:")) ==
        "rewardc: note: 7 more errors not shown; only the first 3 of each are\n");
  for (int i = 0; i < 5; ++i) {
    diagnostics.warning(ast::Span{0, 1}, "warning");
  }
  shown = format_diagnostics(file, diagnostics);
  CHECK(shown.substr(shown.rfind("rewardc:")) ==
        "rewardc: note: 7 more errors and 3 more warnings not shown; only the first 3 of each "
        "are\n");
}

TEST_CASE("a single dropped warning is counted in the singular") {
  SourceFile file("f.rwd", "x\n");
  Diagnostics diagnostics(1);
  diagnostics.warning(ast::Span{0, 1}, "a");
  diagnostics.warning(ast::Span{0, 1}, "b");
  CHECK_FALSE(diagnostics.has_errors());
  std::string shown = format_diagnostics(file, diagnostics);
  CHECK(shown.substr(shown.rfind("rewardc:")) ==
        "rewardc: note: 1 more warning not shown; only the first 1 of each are\n");
}
