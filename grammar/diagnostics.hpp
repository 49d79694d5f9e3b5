// User-facing errors and warnings with source locations, collected by every phase and printed
// gcc style: `file:line:col: error: message`, the source line, and a caret under the token.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "grammar/source_file.hpp"
#include "grammar/span.hpp"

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
// and the caller decides from has_errors() whether to go on. Only the first `max_kept` errors
// and the first `max_kept` warnings are kept (the rest are counted), so that a spec with a
// hundred thousand mistakes costs neither gigabytes of memory nor of terminal output.
class Diagnostics {
 public:
  static constexpr std::size_t default_max_kept = 50;

  explicit Diagnostics(std::size_t max_kept = default_max_kept) : max_kept_(max_kept) {}

  Diagnostic& error(ast::Span span, std::string message);
  Diagnostic& error(std::string message);
  Diagnostic& warning(ast::Span span, std::string message);

  bool has_errors() const { return error_count_ > 0; }
  std::size_t error_count() const { return error_count_; }
  std::size_t warning_count() const { return warning_count_; }
  // Errors and warnings counted but not kept.
  std::size_t dropped_errors() const;
  std::size_t dropped_warnings() const;
  std::size_t max_kept() const { return max_kept_; }
  const std::vector<Diagnostic>& all() const { return diagnostics_; }
  // Appends `note` to every diagnostic kept from all()[first] on: the context (such as the
  // use of a parametric let) in which they were found.
  void add_note_since(std::size_t first, const Note& note);

 private:
  Diagnostic& add(std::size_t& count, Diagnostic diagnostic);

  std::vector<Diagnostic> diagnostics_;
  // Where a diagnostic past the limit is built, so that callers may still attach notes.
  Diagnostic discarded_;
  std::size_t max_kept_;
  std::size_t error_count_ = 0;
  std::size_t warning_count_ = 0;
};

// Source lines longer than this many characters are shown as a window around the caret.
inline constexpr std::size_t max_shown_line_characters = 120;

// Renders one diagnostic, with its notes, as the lines a terminal user reads;
// format_diagnostics ends with a line that counts what was not kept, if anything was not.
std::string format_diagnostic(const SourceFile& file, const Diagnostic& diagnostic);
std::string format_diagnostics(const SourceFile& file, const Diagnostics& diagnostics);

// "did you mean 'visited'?" support: the closest candidate within a small edit distance.
std::optional<std::string> closest_name(const std::string& name,
                                        const std::vector<std::string>& candidates);
// "; did you mean 'visited'?" to append to a message, or nothing when no name is close.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

}  // namespace rewardc::grammar
