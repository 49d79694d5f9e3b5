// rewardc.Environment: the built-in environments with Gymnasium's API.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/stl.h>

#include <algorithm>

#include "command_line/command_line.hpp"
#include "python_environment.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::python {

namespace {

driver::run_detail::BuiltEnvironment build(const std::string& name, py::handle spec,
                                           py::handle defines, std::int64_t step_cap) {
  const auto names = environment_names();
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw py::value_error(command_line::unknown_choice("environment", name, names));
  }
  if (step_cap < 0) {
    throw py::value_error(
        fmt::format("step_cap {}: expected 0 (the environment's own) or more", step_cap));
  }
  driver::RunOptions options;
  options.env = name;
  options.step_cap = step_cap;
  analyzer::Model model;
  if (!spec.is_none()) {
    model = load_spec(spec, defines).model;
  }
  try {
    return driver::run_detail::build_environment(options, model);
  } catch (const std::invalid_argument& e) {
    throw py::value_error(fmt::format("environment '{}': {}", name, e.what()));
  }
}

}  // namespace

std::int32_t action_argument(py::handle action, std::int32_t count,
                             std::span<const std::string_view> names) {
  if (PyFloat_Check(action.ptr()) || !PyIndex_Check(action.ptr())) {
    throw py::type_error(fmt::format(
        "action: {} is a {}; an action is an int in 0 .. {}", std::string(py::repr(action)),
        std::string(py::str(py::type::of(action).attr("__name__"))), count - 1));
  }
  int overflow = 0;
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(action.ptr()));
  if (!index) {
    throw py::error_already_set();
  }
  const long long a = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  if (overflow != 0 || a < 0 || a >= count) {
    throw py::value_error(fmt::format("action {}: not in 0 .. {} ({})", std::string(py::str(index)),
                                      count - 1, fmt::join(names, ", ")));
  }
  return static_cast<std::int32_t>(a);
}

PythonEnvironment::PythonEnvironment(const std::string& name, py::handle spec, py::handle defines,
                                     std::int64_t step_cap)
    : name_(name), built_(build(name, spec, defines, step_cap)) {}

py::tuple PythonEnvironment::reset(py::handle seed, py::handle /*options*/) {
  std::uint64_t s = 0;
  if (seed.is_none()) {
    s = seeds_.next();
  } else {
    if (PyFloat_Check(seed.ptr()) || !PyIndex_Check(seed.ptr())) {
      throw py::type_error("reset(seed): expected an int or None");
    }
    const py::int_ value = py::reinterpret_steal<py::int_>(PyNumber_Index(seed.ptr()));
    // Any int: taken modulo 2^64, as Python's own seeds are arbitrary integers.
    s = PyLong_AsUnsignedLongLongMask(value.ptr());
    if (PyErr_Occurred()) {
      throw py::error_already_set();
    }
    seeds_ = SplitMix64(s);
  }
  started_ = true;
  return py::make_tuple(observation_array(built_.env.reset(s)), py::dict());
}

py::tuple PythonEnvironment::step(py::handle action) {
  if (!started_) {
    throw std::logic_error(fmt::format("{}: step() before reset()", name_));
  }
  const std::int32_t a =
      action_argument(action, built_.env.action_count(), built_.env.action_names());
  const StepResult r = built_.env.step(a);
  return py::make_tuple(observation_array(r.observation), r.reward, r.terminated, r.truncated,
                        py::dict());
}

void bind_environment(py::module_& m) {
  m.def("environment_names", [] {
    std::vector<std::string> names;
    for (std::string_view n : environment_names()) {
      names.emplace_back(n);
    }
    return names;
  });
  py::class_<PythonEnvironment>(
      m, "Environment", "A built-in environment with Gymnasium's reset/step (docs/python.md)")
      .def(py::init<const std::string&, py::handle, py::handle, std::int64_t>(), py::arg("name"),
           py::arg("spec") = py::none(), py::arg("defines") = py::none(), py::kw_only(),
           py::arg("step_cap") = 0)
      .def("reset", &PythonEnvironment::reset, py::kw_only(), py::arg("seed") = py::none(),
           py::arg("options") = py::none())
      .def("step", &PythonEnvironment::step, py::arg("action"))
      .def_property_readonly("name", &PythonEnvironment::name)
      .def_property_readonly(
          "config",
          [](const PythonEnvironment& e) {
            return py::module_::import("json").attr("loads")(e.built().config.dump());
          })
      .def_property_readonly("description",
                             [](const PythonEnvironment& e) { return e.built().description; })
      .def_property_readonly("action_count",
                             [](PythonEnvironment& e) { return e.env().action_count(); })
      .def_property_readonly("action_names",
                             [](PythonEnvironment& e) {
                               std::vector<std::string> names;
                               for (std::string_view n : e.env().action_names()) {
                                 names.emplace_back(n);
                               }
                               return names;
                             })
      .def_property_readonly("slot_names",
                             [](PythonEnvironment& e) {
                               std::vector<std::string> names;
                               for (const SensorLayout& s : e.env().layout()) {
                                 names.push_back(s.name);
                               }
                               return names;
                             })
      .def("__repr__", [](const PythonEnvironment& e) {
        return fmt::format("<rewardc.Environment {} ({})>", e.name(), e.built().description);
      });
}

}  // namespace rewardc::python
