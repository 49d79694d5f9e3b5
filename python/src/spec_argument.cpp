// Spec arguments, const overrides and the errors they raise, in Python's terms.
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "command_line/command_line.hpp"

#include "python_module.hpp"

namespace rewardc::python {

namespace {

py::object errors_module() {
  return py::module_::import("rewardc._errors");
}

const char* severity_name(grammar::Severity s) {
  switch (s) {
    case grammar::Severity::error:
      return "error";
    case grammar::Severity::warning:
      return "warning";
    case grammar::Severity::note:
      return "note";
  }
  return "error";
}

// One diagnostic as rewardc.Diagnostic: its file, 1-based line and column (None without a
// location), message and notes (each itself a Diagnostic of severity "note").
py::object diagnostic_object(const py::object& type, const grammar::SourceFile& source,
                             grammar::Severity severity, const std::optional<ast::Span>& span,
                             const std::string& message, py::list notes) {
  py::object line = py::none();
  py::object column = py::none();
  if (span) {
    const grammar::LineColumn at = source.locate(span->begin);
    line = py::int_(at.line);
    column = py::int_(at.column);
  }
  return type(severity_name(severity), source.name(), line, column, message, notes);
}

py::list diagnostic_list(const grammar::SourceFile& source, const grammar::Diagnostics& all,
                         bool errors) {
  const py::object type = errors_module().attr("Diagnostic");
  py::list list;
  for (const grammar::Diagnostic& d : all.all()) {
    if ((d.severity == grammar::Severity::error) != errors) {
      continue;
    }
    py::list notes;
    for (const grammar::Note& n : d.notes) {
      // A note without a place of its own is printed at its diagnostic's.
      notes.append(diagnostic_object(type, source, grammar::Severity::note,
                                     n.span ? n.span : d.span, n.message, py::list()));
    }
    list.append(diagnostic_object(type, source, d.severity, d.span, d.message, notes));
  }
  return list;
}

}  // namespace

void warn(const char* category, const std::string& message) {
  if (PyErr_WarnEx(errors_module().attr(category).ptr(), message.c_str(), 1) != 0) {
    throw py::error_already_set();  // warnings turned into errors by the caller's filter
  }
}

[[noreturn]] void raise_error(const char* name, const std::string& message) {
  const py::object type = errors_module().attr(name);
  PyErr_SetObject(type.ptr(), type(message).ptr());
  throw py::error_already_set();
}

[[noreturn]] void raise_spec_error(const grammar::SourceFile& source,
                                   const grammar::Diagnostics& diagnostics) {
  const std::string text = driver::diagnostics_text(source, diagnostics);
  const py::object type = errors_module().attr("SpecError");
  py::object error = type(text, diagnostic_list(source, diagnostics, true));
  PyErr_SetObject(type.ptr(), error.ptr());
  throw py::error_already_set();
}

void warn_about(const grammar::SourceFile& source, const grammar::Diagnostics& diagnostics) {
  if (diagnostics.warning_count() == 0) {
    return;
  }
  const py::object category = errors_module().attr("SpecWarning");
  for (const grammar::Diagnostic& d : diagnostics.all()) {
    if (d.severity != grammar::Severity::warning) {
      continue;
    }
    const std::string text = grammar::format_diagnostic(source, d);
    if (PyErr_WarnEx(category.ptr(), text.c_str(), 1) != 0) {
      throw py::error_already_set();  // warnings turned into errors by the caller's filter
    }
  }
}

std::string python_message(std::string message) {
  if (message.starts_with("--set ")) {
    message.erase(0, 6);
  }
  std::string out;
  for (std::size_t i = 0; i < message.size(); ++i) {
    const bool starts_option = message.compare(i, 2, "--") == 0 && i + 2 < message.size() &&
                               message[i + 2] >= 'a' && message[i + 2] <= 'z' &&
                               (i == 0 || message[i - 1] == ' ');
    if (!starts_option) {
      out += message[i];
      continue;
    }
    i += 2;
    std::string name;
    while (i < message.size() && ((message[i] >= 'a' && message[i] <= 'z') || message[i] == '-')) {
      name += message[i] == '-' ? '_' : message[i];
      ++i;
    }
    // The one option whose keyword argument is a plural: it takes a list.
    out += name == "fit_weight" ? "fit_weights" : name;
    --i;
  }
  return out;
}

grammar::SourceFile spec_source(py::handle spec) {
  const py::object os = py::module_::import("os");
  bool is_path = false;
  std::string value;
  if (py::isinstance(spec, os.attr("PathLike"))) {
    value = py::str(os.attr("fspath")(spec));
    is_path = true;
  } else if (py::isinstance<py::str>(spec)) {
    value = spec.cast<std::string>();
    // Every spec has at least `task NAME;`: a str without a semicolon or a line break cannot
    // be one, so a mistyped path is reported as a missing file, not as a parse error.
    is_path = !value.empty() && value.find('\n') == std::string::npos &&
              value.find(';') == std::string::npos;
  } else {
    throw py::type_error(fmt::format("spec: expected a path or the spec's text (str), not {}",
                                     std::string(py::str(py::type::of(spec).attr("__name__")))));
  }
  if (!is_path) {
    return grammar::SourceFile("<string>", std::move(value));
  }
  try {
    return driver::read_spec_file(value);
  } catch (const driver::SpecReadError& e) {
    std::error_code error;
    if (!std::filesystem::exists(value, error)) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } else {
      PyErr_SetString(PyExc_OSError, e.what());
    }
    throw py::error_already_set();
  }
}

std::uint64_t unsigned_argument(py::handle value, const char* name) {
  if (py::isinstance<py::bool_>(value) || PyFloat_Check(value.ptr()) ||
      !PyIndex_Check(value.ptr())) {
    throw py::type_error(fmt::format("{}: {} is not an int", name, std::string(py::repr(value))));
  }
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  const unsigned long long result = PyLong_AsUnsignedLongLong(index.ptr());
  if (PyErr_Occurred()) {
    PyErr_Clear();
    throw py::value_error(
        fmt::format("{} {}: expected an int in 0 .. 2^64 - 1", name, std::string(py::str(index))));
  }
  return result;
}

std::int32_t replay_argument(py::handle value) {
  if (py::isinstance<py::bool_>(value) || PyFloat_Check(value.ptr()) ||
      !PyIndex_Check(value.ptr())) {
    throw py::type_error(fmt::format("replay: {} is not an int", std::string(py::repr(value))));
  }
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  // Beyond int32 the settings could not hold the value to show it; the message is the check's.
  if (overflow != 0 || n < std::numeric_limits<std::int32_t>::min() ||
      n > std::numeric_limits<std::int32_t>::max()) {
    throw py::value_error(fmt::format("replay {}: expected {}", std::string(py::str(index)),
                                      driver::expected_range(Setting::replay)));
  }
  return static_cast<std::int32_t>(n);
}

std::optional<std::uint64_t> optional_unsigned_argument(py::handle value, const char* name) {
  if (value.is_none()) {
    return std::nullopt;
  }
  return unsigned_argument(value, name);
}

std::uint64_t seed_argument(py::handle seed) {
  return unsigned_argument(seed, "seed");
}

std::vector<analyzer::ConstOverride> const_overrides(py::handle defines) {
  std::vector<analyzer::ConstOverride> result;
  if (defines.is_none()) {
    return result;
  }
  if (!py::isinstance<py::dict>(defines)) {
    throw py::type_error("defines: expected a dict such as {'N': 5}");
  }
  auto number = [](py::handle value, const std::string& name) {
    if (py::isinstance<py::bool_>(value) ||
        !(py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) ||
          PyIndex_Check(value.ptr()) || py::hasattr(value, "__float__"))) {
      throw py::type_error(
          fmt::format("defines['{}']: expected a number or a list of numbers", name));
    }
    const double v = value.cast<double>();
    if (!std::isfinite(v)) {
      throw py::value_error(fmt::format("defines['{}']: {} is not a finite number", name, v));
    }
    return v;
  };
  for (auto [key, value] : py::reinterpret_borrow<py::dict>(defines)) {
    if (!py::isinstance<py::str>(key)) {
      throw py::type_error("defines: the keys are const names (str)");
    }
    analyzer::ConstOverride o;
    o.name = key.cast<std::string>();
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      o.is_array = true;
      for (py::handle element : value) {
        o.values.push_back(number(element, o.name));
      }
    } else {
      o.value = number(value, o.name);
    }
    result.push_back(std::move(o));
  }
  return result;
}

driver::LoadedSpec load_spec(py::handle spec, py::handle defines) {
  return load_source(spec_source(spec), defines);
}

driver::LoadedSpec load_source(grammar::SourceFile source, py::handle defines) {
  const std::vector<analyzer::ConstOverride> overrides = const_overrides(defines);
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Model> model = driver::front_end(source, overrides, diagnostics);
  if (!model) {
    raise_spec_error(source, diagnostics);
  }
  warn_about(source, diagnostics);
  return driver::LoadedSpec{std::move(source), std::move(*model)};
}

ArbiterKind arbiter_argument(const std::string& name) {
  if (std::optional<ArbiterKind> kind = parse_arbiter(name)) {
    return *kind;
  }
  throw py::value_error(command_line::unknown_choice("arbiter", name, arbiter_names));
}

LearnerKind learner_argument(const std::string& name) {
  if (std::optional<LearnerKind> kind = parse_learner(name)) {
    return *kind;
  }
  throw py::value_error(command_line::unknown_choice("learner", name, learner_names));
}

namespace {

std::string keyword(Setting setting) {
  return std::string(setting_name(setting));
}

std::string keyword_given(Setting setting, std::string_view value, bool text) {
  return text ? fmt::format("{}='{}'", setting_name(setting), value)
              : fmt::format("{} {}", setting_name(setting), value);
}

}  // namespace

const driver::Spelling python_spelling{keyword, keyword_given};

void raise_if_refused(const std::optional<SettingError>& error,
                      const driver::AgentSettings& settings) {
  if (error) {
    throw py::value_error(driver::setting_message(*error, settings, python_spelling));
  }
}

driver::Analyzed analyze(py::handle spec, py::handle defines,
                         const driver::AnalysisOptions& options) {
  return analyze_source(spec_source(spec), defines, options);
}

driver::Analyzed analyze_source(grammar::SourceFile source_file, py::handle defines,
                                const driver::AnalysisOptions& options) {
  driver::LoadedSpec loaded = load_source(std::move(source_file), defines);
  if (options.max_states &&
      (*options.max_states == 0 || (*options.max_states & (*options.max_states - 1)) != 0)) {
    throw py::value_error(
        fmt::format("max_states {}: expected a power of two, at least 1", *options.max_states));
  }
  const grammar::SourceFile source = loaded.source;
  grammar::Diagnostics diagnostics;
  std::optional<driver::Analyzed> analyzed;
  try {
    analyzed = driver::analyze_loaded(std::move(loaded), options, diagnostics);
  } catch (const driver::UsageError& e) {
    throw py::value_error(python_message(e.message));
  }
  if (!analyzed) {
    raise_spec_error(source, diagnostics);
  }
  warn_about(source, diagnostics);
  return std::move(*analyzed);
}

}  // namespace rewardc::python
