#include "grammar/diagnostics.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace rewardc::grammar {

Diagnostic& Diagnostics::add(std::size_t& count, Diagnostic diagnostic) {
  ++count;
  if (count > max_kept_) {
    discarded_ = std::move(diagnostic);
    return discarded_;
  }
  return diagnostics_.emplace_back(std::move(diagnostic));
}

Diagnostic& Diagnostics::error(ast::Span span, std::string message) {
  return add(error_count_, Diagnostic{Severity::error, span, std::move(message), {}});
}

Diagnostic& Diagnostics::error(std::string message) {
  return add(error_count_, Diagnostic{Severity::error, std::nullopt, std::move(message), {}});
}

Diagnostic& Diagnostics::warning(ast::Span span, std::string message) {
  return add(warning_count_, Diagnostic{Severity::warning, span, std::move(message), {}});
}

void Diagnostics::add_note_since(std::size_t first, const Note& note) {
  for (std::size_t i = first; i < diagnostics_.size(); ++i) {
    diagnostics_[i].notes.push_back(note);
  }
}

std::size_t Diagnostics::dropped_errors() const {
  return error_count_ > max_kept_ ? error_count_ - max_kept_ : 0;
}

std::size_t Diagnostics::dropped_warnings() const {
  return warning_count_ > max_kept_ ? warning_count_ - max_kept_ : 0;
}

namespace {

const char* severity_name(Severity severity) {
  switch (severity) {
    case Severity::error:
      return "error";
    case Severity::warning:
      return "warning";
    case Severity::note:
      return "note";
  }
  return "error";
}

// Bytes of the character at `i` of a source line: a whole UTF-8 sequence, else one byte.
std::size_t character_length(std::string_view line, std::size_t i) {
  return std::max<std::size_t>(1, utf8_sequence_length(line, i));
}

// A source line as it can be shown on a terminal: control characters and bytes that are not
// UTF-8 become '?', one column each, so the caret still lines up and nothing is sent to the
// terminal that it would act on (such as ESC).
void append_printable(std::string& out, std::string_view line) {
  for (std::size_t i = 0; i < line.size();) {
    auto c = static_cast<unsigned char>(line[i]);
    std::size_t length = utf8_sequence_length(line, i);
    if (length == 0 || (c < 0x20 && c != '\t') || c == 0x7F) {
      out += '?';
      ++i;
      continue;
    }
    out.append(line.substr(i, length));
    i += length;
  }
}

// The part of a source line that is shown: all of it, or for a long line a window of
// max_shown_line_characters characters that starts a little before the caret.
struct LineWindow {
  std::size_t begin = 0;  // bytes into the line
  std::size_t end = 0;
  bool cut_before = false;
  bool cut_after = false;
};

LineWindow line_window(std::string_view line, std::size_t caret_at) {
  std::vector<std::size_t> starts;  // byte offset of each character
  for (std::size_t i = 0; i < line.size(); i += character_length(line, i)) {
    starts.push_back(i);
  }
  if (starts.size() <= max_shown_line_characters) {
    return {0, line.size(), false, false};
  }
  // Enough context before the caret to read the expression, most of the room after it.
  constexpr std::size_t context_before = 40;
  std::size_t caret_character = static_cast<std::size_t>(
      std::lower_bound(starts.begin(), starts.end(), caret_at) - starts.begin());
  std::size_t first = caret_character > context_before ? caret_character - context_before : 0;
  std::size_t last = std::min(starts.size(), first + max_shown_line_characters);
  if (last - first < max_shown_line_characters) {
    first = last - max_shown_line_characters;
  }
  LineWindow window;
  window.begin = starts[first];
  window.end = last < starts.size() ? starts[last] : line.size();
  window.cut_before = first > 0;
  window.cut_after = last < starts.size();
  return window;
}

void append_located(std::string& out, const SourceFile& file, Severity severity,
                    const std::optional<ast::Span>& span, const std::string& message) {
  if (!span) {
    out += fmt::format("rewardc: {}: {}\n", severity_name(severity), message);
    return;
  }
  LineColumn where = file.locate(span->begin);
  out += fmt::format("{}:{}:{}: {}: {}\n", file.name(), where.line, where.column,
                     severity_name(severity), message);
  std::string_view whole_line = file.line_text(where.line);
  std::size_t whole_caret_at = std::min<std::size_t>(where.column - 1, whole_line.size());
  LineWindow window = line_window(whole_line, whole_caret_at);
  std::string_view line = whole_line.substr(window.begin, window.end - window.begin);
  std::size_t caret_at = whole_caret_at - window.begin;
  out += window.cut_before ? " ..." : " ";
  append_printable(out, line);
  out += window.cut_after ? "...\n " : "\n ";
  if (window.cut_before) {
    out += "   ";
  }
  // Keep tabs so that the caret lines up under the token whatever the tab width.
  for (std::size_t i = 0; i < caret_at; i += character_length(line, i)) {
    out += line[i] == '\t' ? '\t' : ' ';
  }
  out += '^';
  std::size_t length = span->end > span->begin ? span->end - span->begin : 1;
  std::size_t room = line.size() > caret_at ? line.size() - caret_at : 1;
  length = std::min(length, room);
  // One '~' per character after the first, not per byte.
  std::size_t token_end = caret_at + length;
  std::size_t i = caret_at < line.size() ? caret_at + character_length(line, caret_at) : token_end;
  for (; i < token_end; i += character_length(line, i)) {
    out += '~';
  }
  out += '\n';
}

}  // namespace

std::string format_diagnostic(const SourceFile& file, const Diagnostic& diagnostic) {
  std::string out;
  append_located(out, file, diagnostic.severity, diagnostic.span, diagnostic.message);
  for (const Note& note : diagnostic.notes) {
    if (!note.span && diagnostic.span) {
      // A note about the whole diagnostic: at its location, without repeating the source.
      LineColumn where = file.locate(diagnostic.span->begin);
      out +=
          fmt::format("{}:{}:{}: note: {}\n", file.name(), where.line, where.column, note.message);
      continue;
    }
    append_located(out, file, Severity::note, note.span, note.message);
  }
  return out;
}

std::string format_diagnostics(const SourceFile& file, const Diagnostics& diagnostics) {
  std::string out;
  for (const Diagnostic& diagnostic : diagnostics.all()) {
    out += format_diagnostic(file, diagnostic);
  }
  std::size_t errors = diagnostics.dropped_errors();
  std::size_t warnings = diagnostics.dropped_warnings();
  if (errors > 0 || warnings > 0) {
    auto count = [](std::size_t n, const char* what) {
      return fmt::format("{} more {}{}", n, what, n == 1 ? "" : "s");
    };
    std::string dropped = errors > 0 && warnings > 0
                              ? count(errors, "error") + " and " + count(warnings, "warning")
                          : errors > 0 ? count(errors, "error")
                                       : count(warnings, "warning");
    out += fmt::format("rewardc: note: {} not shown; only the first {} of each are\n", dropped,
                       diagnostics.max_kept());
  }
  return out;
}

namespace {

// Edits counting a swap of neighbours as one (optimal string alignment): 'ligth' is one edit
// from 'light', as a typist would judge.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::vector<std::size_t>> d(a.size() + 1, std::vector<std::size_t>(b.size() + 1));
  for (std::size_t i = 0; i <= a.size(); ++i) {
    d[i][0] = i;
  }
  for (std::size_t j = 0; j <= b.size(); ++j) {
    d[0][j] = j;
  }
  for (std::size_t i = 1; i <= a.size(); ++i) {
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
      }
    }
  }
  return d[a.size()][b.size()];
}

}  // namespace

std::optional<std::string> closest_name(const std::string& name,
                                        const std::vector<std::string>& candidates) {
  // A third of the name's length, at least one edit: 'visted' finds 'visited', 'x' never
  // finds 'y'.
  std::size_t limit = std::max<std::size_t>(1, name.size() / 3);
  std::optional<std::string> best;
  std::size_t best_distance = limit + 1;
  for (const std::string& candidate : candidates) {
    if (candidate == name || candidate.size() > name.size() + limit ||
        name.size() > candidate.size() + limit) {
      continue;
    }
    std::size_t distance = edit_distance(name, candidate);
    if (distance < best_distance || (distance == best_distance && best && candidate < *best)) {
      best = candidate;
      best_distance = distance;
    }
  }
  if (best && name.size() == 1 && best->size() == 1) {
    return std::nullopt;
  }
  return best;
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  std::optional<std::string> suggestion = closest_name(name, candidates);
  return suggestion ? fmt::format("; did you mean '{}'?", *suggestion) : std::string();
}

}  // namespace rewardc::grammar
