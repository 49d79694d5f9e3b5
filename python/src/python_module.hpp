// What the parts of the Python extension `rewardc._rewardc` share: reading a spec argument
// through the driver's front end, and raising its errors as the Python exceptions of
// docs/python.md (rewardc.SpecError with every diagnostic, ValueError for a bad option).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/model/model.hpp"
#include "driver/agent_settings.hpp"
#include "driver/spec_input.hpp"
#include "grammar/diagnostics.hpp"
#include "rewardc/observation_layout.hpp"

namespace rewardc::python {

namespace py = pybind11;

// A spec as Python passes it: an os.PathLike, or a str that is a path when it has no line
// break and ends in `.rwd` or names an existing file, and the spec's text otherwise.
grammar::SourceFile spec_source(py::handle spec);

// `defines={"N": 5, "W": [1, 2]}` as the front end takes -D overrides.
std::vector<analyzer::ConstOverride> const_overrides(py::handle defines);

// The front end on a spec argument; raises rewardc.SpecError on errors and issues every
// warning as a rewardc.SpecWarning.
driver::LoadedSpec load_spec(py::handle spec, py::handle defines);
// The same for a source already read (an agent rebuilt from its pickled text).
driver::LoadedSpec load_source(grammar::SourceFile source, py::handle defines);

// A seed as `rewardc run --seed` takes it: any int in 0 .. 2^64 - 1, else ValueError (or
// TypeError for what is not an int).
std::uint64_t seed_argument(py::handle seed);
// The same for any count: `NAME V: expected an int in 0 .. 2^64 - 1`; None is nothing.
std::uint64_t unsigned_argument(py::handle value, const char* name);
std::optional<std::uint64_t> optional_unsigned_argument(py::handle value, const char* name);
// Replay's passes: an int (TypeError else), as int32; beyond int32, ValueError `replay V:
// expected an integer in 0 .. 100` (check_settings judges the range within it).
std::int32_t replay_argument(py::handle value);

// An arbiter or a learner by its name in the runtime's table, else ValueError naming the
// keyword argument.
ArbiterKind arbiter_argument(const std::string& name);
LearnerKind learner_argument(const std::string& name);

// How Python names a setting in an error: its keyword argument (`max_merged_states`), with the
// value given (`merge='auto'`, `alpha 2`).
extern const driver::Spelling python_spelling;
// Raises ValueError with a check's error (driver::check_settings) in Python's words, if any.
void raise_if_refused(const std::optional<SettingError>& error,
                      const driver::AgentSettings& settings);

// Front end and decomposition, errors raised as SpecError (spec) or ValueError (options).
driver::Analyzed analyze(py::handle spec, py::handle defines,
                         const driver::AnalysisOptions& options);
driver::Analyzed analyze_source(grammar::SourceFile source, py::handle defines,
                                const driver::AnalysisOptions& options);

// Raises rewardc.SpecError for the diagnostics' errors, with the text the command line prints.
[[noreturn]] void raise_spec_error(const grammar::SourceFile& source,
                                   const grammar::Diagnostics& diagnostics);
// Issues the diagnostics' warnings as rewardc.SpecWarning (Python's warnings module).
void warn_about(const grammar::SourceFile& source, const grammar::Diagnostics& diagnostics);

// A command-line message in Python's terms: `--max-merged-states` becomes `max_merged_states`
// and `--set ` is dropped, so that an error names the argument the caller wrote.
std::string python_message(std::string message);

// Issues a warning of a class of rewardc._errors (CheckpointWarning, ...); raises what the
// caller's warning filter makes of it.
void warn(const char* category, const std::string& message);

// Raises an exception class of rewardc._errors (SpecError, CheckpointError, ...).
[[noreturn]] void raise_error(const char* name, const std::string& message);

// Copies an observation (a 1-D numpy array of an integer or bool dtype, or a sequence of
// ints) into `out`, one value per slot of `layout`; raises TypeError for a wrong type or
// dtype and ValueError for a wrong length or a value outside its slot's domain. `what` names
// the argument in the message. For a one-slot layout an int, a numpy integer or bool scalar or
// a 0-d array is the slot's value (Gymnasium's Discrete); for a longer one a TypeError.
void read_observation(py::handle obs, const ObservationLayout& layout,
                      std::vector<std::int32_t>& out, const char* what);
// An observation as a new numpy int32 array.
py::object observation_array(std::span<const std::int32_t> observation);

void bind_compiler(py::module_& m);
void bind_environment(py::module_& m);
void bind_agent(py::module_& m);

}  // namespace rewardc::python
