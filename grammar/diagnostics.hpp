// User-facing errors and warnings with source locations, collected by every phase and printed
// gcc style: `file:line:col: error: message`, the source line, and a caret under the token.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grammar/ast.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::grammar {

enum class Severity { error, warning, note };

struct Note {
  std::optional<ast::Span> span;
  std::string message;
};

struct Diagnostic {
  Severity severity = Severity::error;
  std::optional<ast::Span> span;  // absent for errors about the command line
  std::string message;
  std::vector<Note> notes;
};

// Collects diagnostics in the order they were found; a phase reports every error it can
// and the caller decides from has_errors() whether to go on.
class Diagnostics {
 public:
  Diagnostic& error(ast::Span span, std::string message);
  Diagnostic& error(std::string message);
  Diagnostic& warning(ast::Span span, std::string message);

  bool has_errors() const { return error_count_ > 0; }
  std::size_t error_count() const { return error_count_; }
  const std::vector<Diagnostic>& all() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
  std::size_t error_count_ = 0;
};

// Renders one diagnostic, with its notes, as the lines a terminal user reads.
std::string format_diagnostic(const SourceFile& file, const Diagnostic& diagnostic);
std::string format_diagnostics(const SourceFile& file, const Diagnostics& diagnostics);

// "did you mean 'visited'?" support: the closest candidate within a small edit distance.
std::optional<std::string> closest_name(const std::string& name,
                                        const std::vector<std::string>& candidates);
// "; did you mean 'visited'?" to append to a message, or nothing when no name is close.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace rewardc::grammar
