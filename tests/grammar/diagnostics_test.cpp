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
