// rewardc.check, evaluate, analyze and compile: the command line's check, eval, analyze and
// compile as functions, on the same driver code, returning what those commands print.
#include <string>

#include <fmt/format.h>
#include <pybind11/stl.h>

#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/report/report.hpp"
#include "codegen/header.hpp"
#include "driver/observation_input.hpp"
#include "python_module.hpp"

namespace rewardc::python {

namespace {

py::list names_of(const auto& items) {
  py::list list;
  for (const auto& item : items) {
    list.append(item.name);
  }
  return list;
}

py::dict check(py::handle spec, py::handle defines) {
  const driver::LoadedSpec loaded = load_spec(spec, defines);
  const analyzer::Model& model = loaded.model;
  py::dict out;
  out["task"] = model.task;
  out["sensors"] = names_of(model.sensors);
  out["slots"] = names_of(model.slots);
  out["actions"] = names_of(model.actions);
  return out;
}

// A Python value as the text `--set NAME=VALUE` takes: a bool as true/false, an int, or an
// enumeration member's name.
std::string value_text(py::handle value, const std::string& target) {
  if (py::isinstance<py::bool_>(value)) {
    return value.cast<bool>() ? "true" : "false";
  }
  if (py::isinstance<py::str>(value)) {
    return value.cast<std::string>();
  }
  if (!PyFloat_Check(value.ptr()) && PyIndex_Check(value.ptr())) {
    return std::string(py::str(py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()))));
  }
  throw py::type_error(fmt::format(
      "observation['{}']: {} is not a value of a sensor (a bool, an int or a member's name)",
      target, std::string(py::repr(value))));
}

// `{"visited": [True, False]}` as `visited[0]=true`, `visited[1]=false`, nested lists for more
// dimensions; a scalar for an array sets every element, as `--set visited=true` does.
void assign(const analyzer::Model& model, const std::string& target, py::handle value,
            std::vector<std::int32_t>& observation) {
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    std::size_t i = 0;
    for (py::handle element : value) {
      assign(model, fmt::format("{}[{}]", target, i++), element, observation);
    }
    return;
  }
  try {
    driver::apply_assignment(model, target + "=" + value_text(value, target), observation);
  } catch (const driver::UsageError& e) {
    throw py::value_error("observation: " + python_message(e.message));
  }
}

// An observation from a dict of sensor values (onto `obs`, whose other slots stay) or a
// sequence in slot order; `what` names the argument in errors.
void read_values(const analyzer::Model& model, py::handle given, std::vector<std::int32_t>& obs,
                 const char* what) {
  if (py::isinstance<py::dict>(given)) {
    for (auto [key, value] : py::reinterpret_borrow<py::dict>(given)) {
      if (!py::isinstance<py::str>(key)) {
        throw py::type_error(
            fmt::format("{}: the keys are sensor names, such as 'x' or 'visited[2]'", what));
      }
      assign(model, key.cast<std::string>(), value, obs);
    }
  } else if (!given.is_none()) {
    read_observation(given, analyzer::observation_layout(model), obs, what);
  }
}

double evaluate(py::handle spec, py::handle observation, py::handle action, py::handle defines,
                py::handle previous) {
  const driver::LoadedSpec loaded = load_spec(spec, defines);
  const analyzer::Model& model = loaded.model;
  std::vector<std::int32_t> obs;
  for (const analyzer::Slot& slot : model.slots) {
    obs.push_back(slot.domain.low);
  }
  read_values(model, observation, obs, "observation");
  // Without `previous` the observation has no predecessor: prev reads it. A dict changes the
  // sensors it names on a copy of the observation.
  std::vector<std::int32_t> before = obs;
  read_values(model, previous, before, "previous");
  std::int32_t a = 0;
  if (py::isinstance<py::str>(action)) {
    const auto name = action.cast<std::string>();
    std::optional<std::int32_t> found = model.find_action(name);
    if (!found) {
      std::vector<std::string> names;
      for (const auto& each : model.actions) {
        names.push_back(each.name);
      }
      throw py::value_error(
          fmt::format("action '{}': unknown action{}", name, grammar::did_you_mean(name, names)));
    }
    a = *found;
  } else if (!action.is_none()) {
    if (PyFloat_Check(action.ptr()) || !PyIndex_Check(action.ptr())) {
      throw py::type_error("action: expected an action's name or its index (int)");
    }
    const auto index = action.cast<long long>();
    if (index < 0 || index >= static_cast<long long>(model.actions.size())) {
      throw py::value_error(
          fmt::format("action {}: not in 0 .. {}", index, model.actions.size() - 1));
    }
    a = static_cast<std::int32_t>(index);
  }
  analyzer::Evaluator evaluator(model);
  return evaluator.reward(obs, a, before) + 0.0;
}

// analyze and compile: the spec analyzed with the options they share.
driver::Analyzed analyzed_spec(py::handle spec, py::handle defines,
                               std::optional<std::string> arbiter, py::handle max_states,
                               py::handle seed, bool approximate,
                               std::vector<std::string> fit_weights) {
  driver::AnalysisOptions options;
  if (arbiter) {
    options.arbiter = arbiter_argument(*arbiter);
  }
  options.max_states = optional_unsigned_argument(max_states, "max_states");
  options.seed = seed_argument(seed);
  options.approximate = approximate;
  options.fit_weights = std::move(fit_weights);
  return analyze(spec, defines, options);
}

py::object analyze_function(py::handle spec, py::handle defines, std::optional<std::string> arbiter,
                            py::handle max_states, py::handle seed, bool approximate,
                            std::vector<std::string> fit_weights) {
  const driver::Analyzed analyzed = analyzed_spec(spec, defines, std::move(arbiter), max_states,
                                                  seed, approximate, std::move(fit_weights));
  const std::string json =
      analyzer::report_json(analyzed.agent_model(), analyzed.decomposition, analyzed.spec.source);
  return py::module_::import("json").attr("loads")(json);
}

std::string compile_function(py::handle spec, py::handle defines, std::string name_space,
                             std::optional<std::string> arbiter, std::string learner,
                             py::handle max_states, py::handle seed, bool approximate,
                             std::vector<std::string> fit_weights, bool relabel,
                             py::handle replay) {
  // The default configuration's settings, as Agent checks them.
  driver::AgentSettings settings;
  settings.learner.kind = learner_argument(learner);
  settings.relabel = relabel;
  settings.replay = replay_argument(replay);
  raise_if_refused(driver::check_settings(settings), settings);
  const driver::Analyzed analyzed = analyzed_spec(spec, defines, std::move(arbiter), max_states,
                                                  seed, approximate, std::move(fit_weights));
  raise_if_refused(driver::check_settings(settings, analyzed.decomposition), settings);
  codegen::HeaderOptions options;
  options.relabel = relabel;
  options.replay = settings.replay;
  options.name_space = std::move(name_space);
  options.learner = settings.learner.kind;
  options.source_name = analyzed.spec.source.name();
  try {
    return codegen::generate_header(analyzed.agent_model(), analyzed.decomposition, options);
  } catch (const codegen::CodegenError& e) {
    if (!e.span) {
      throw py::value_error(python_message(e.what()));  // an option the header cannot honour
    }
    grammar::Diagnostics failure;
    failure.error(*e.span, e.what());
    raise_spec_error(analyzed.spec.source, failure);
  }
}

}  // namespace

void bind_compiler(py::module_& m) {
  m.def("check", &check, py::arg("spec"), py::arg("defines") = py::none(),
        "Parses and checks a spec, as `rewardc check`; returns a dict: 'task' (its name), "
        "'sensors' (the sensors' names in declaration order), 'slots' (the observation slots' "
        "names in order, arrays row-major: 'present[0]', ...) and 'actions' (the actions' names "
        "in order). spec is a path (a str or an os.PathLike) or the spec's text (a str with a "
        "line break or a ';'); defines, a dict from const names to numbers or lists of "
        "numbers, overrides its consts as -D does. Raises rewardc.SpecError for a spec that "
        "does not parse or resolve or a define that names no const, FileNotFoundError or "
        "OSError for a path that cannot be read, TypeError for an argument of the wrong type.");
  m.def("evaluate", &evaluate, py::arg("spec"), py::arg("observation") = py::none(),
        py::arg("action") = py::none(), py::arg("defines") = py::none(), py::kw_only(),
        py::arg("previous") = py::none(),
        "The spec's reward (a float) of one transition, as `rewardc eval`. spec and defines as "
        "for check(). observation is the transition's new state: a dict of sensor values "
        "(keys are sensor names or elements such as 'visited[2]'; values bools, ints, member "
        "names, lists for arrays; the slots not named at their lowest value), a sequence or "
        "1-D array of the slots in order, or None (every slot at its lowest). action is a name "
        "or an index (None: the first action). previous is the observation before the "
        "transition, which prev and became read: a dict changes the named sensors of a copy "
        "of observation (as --prev does), a sequence gives it whole, None makes it observation "
        "itself (as on an episode's first step). Raises ValueError for an unknown sensor or "
        "action or a value outside its domain, TypeError for a value of the wrong type, "
        "rewardc.SpecError for a bad spec.");
  m.def("analyze", &analyze_function, py::arg("spec"), py::arg("defines") = py::none(),
        py::kw_only(), py::arg("arbiter") = py::none(), py::arg("max_states") = py::none(),
        py::arg("seed") = 0, py::arg("approximate") = false,
        py::arg("fit_weights") = std::vector<std::string>{},
        "The decomposition report of a spec: exactly the document `rewardc analyze --format "
        "json` prints (modules, terms, arbitration, warnings), as dicts and lists. spec and "
        "defines as for check(). arbiter: 'nearest_neighbor', 'greatest_mass', "
        "'min_worst_loss', or None for the recommended one; max_states: a power of two that "
        "bounds a module's states (None: 2**24); seed: of the randomized separability tests "
        "and the verification, 0 .. 2**64 - 1; approximate: allow approximate decompositions; "
        "fit_weights: a list of --fit-weight texts such as '2:x=0,y=0' (needs approximate). "
        "Issues the analysis' warnings as rewardc.SpecWarning. Raises rewardc.SpecError for a "
        "bad spec or a module larger than max_states, ValueError or TypeError for a bad "
        "option.");
  m.def("compile", &compile_function, py::arg("spec"), py::arg("defines") = py::none(),
        py::kw_only(), py::arg("namespace") = "", py::arg("arbiter") = py::none(),
        py::arg("learner") = "q", py::arg("max_states") = py::none(), py::arg("seed") = 0,
        py::arg("approximate") = false, py::arg("fit_weights") = std::vector<std::string>{},
        py::arg("relabel") = false, py::arg("replay") = 0,
        "The generated C++ agent header for a spec, a str: the bytes `rewardc compile` writes. "
        "spec, defines, arbiter, max_states, seed, approximate and fit_weights as for "
        "analyze(); namespace: the header's C++ namespace ('': the task's name); learner: 'q', "
        "'sarsa', 'global_greedy' or 'mean'; relabel: the header's default_config() relabels, "
        "as --relabel; replay: the passes its default_config() replays, as --replay. Issues the "
        "analysis' warnings as rewardc.SpecWarning. Raises "
        "rewardc.SpecError for a bad spec, ValueError or TypeError for a bad option.");
}

}  // namespace rewardc::python
