// rewardc.Environment: the built-in environments with Gymnasium's API.
#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cstring>

#include "command_line/command_line.hpp"
#include "python_environment.hpp"
#include "rewardc/environments.hpp"
#include "vector_environment.hpp"

namespace rewardc::python {

namespace {
// 4 MB of actions; the built-in environments' own caps are 1000 steps at most.
constexpr std::size_t max_replayed_steps = std::size_t{1} << 20;
}  // namespace

std::vector<driver::run_detail::BuiltEnvironment> build_environments(
    const std::string& name, py::handle spec, py::handle defines, std::int64_t step_cap,
    std::size_t count, EnvironmentRecipe* recipe) {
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
  py::object text = py::none();
  if (!spec.is_none()) {
    driver::LoadedSpec loaded = load_spec(spec, defines);
    text = py::str(loaded.source.text());
    model = std::move(loaded.model);
  }
  std::vector<driver::run_detail::BuiltEnvironment> built;
  built.reserve(count);
  try {
    for (std::size_t k = 0; k < count; ++k) {
      built.push_back(driver::run_detail::build_environment(options, model));
    }
  } catch (const std::invalid_argument& e) {
    throw py::value_error(fmt::format("environment '{}': {}", name, e.what()));
  }
  if (recipe != nullptr) {
    recipe->name = name;
    recipe->spec_text = text;
    // A copy: the caller's dict may change afterwards, the environment does not.
    recipe->defines = defines.is_none() || spec.is_none()
                          ? py::object(py::none())
                          : py::object(py::dict(py::reinterpret_borrow<py::object>(defines)));
    recipe->step_cap = step_cap;
  }
  return built;
}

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

std::uint64_t reset_seed_argument(py::handle seed, const char* what) {
  if (PyFloat_Check(seed.ptr()) || !PyIndex_Check(seed.ptr())) {
    throw py::type_error(fmt::format("{}: expected an int or None, not {}", what,
                                     std::string(py::str(py::type::of(seed).attr("__name__")))));
  }
  const py::int_ value = py::reinterpret_steal<py::int_>(PyNumber_Index(seed.ptr()));
  if (!value) {
    throw py::error_already_set();
  }
  // Any int: taken modulo 2^64, as Python's own seeds are arbitrary integers.
  const std::uint64_t s = PyLong_AsUnsignedLongLongMask(value.ptr());
  if (PyErr_Occurred()) {
    throw py::error_already_set();
  }
  return s;
}

void check_reset_options(py::handle options, const char* what) {
  if (options.is_none()) {
    return;
  }
  if (!py::isinstance<py::dict>(options)) {
    throw py::type_error(fmt::format("{}: expected a dict or None, not {}", what,
                                     std::string(py::str(py::type::of(options).attr("__name__")))));
  }
  const auto dict = py::reinterpret_borrow<py::dict>(options);
  if (dict.empty()) {
    return;
  }
  std::vector<std::string> keys;
  for (const auto& item : dict) {
    keys.emplace_back(py::repr(item.first));
  }
  throw py::value_error(fmt::format(
      "{}: unknown option{} {}; the built-in environments take no options (None or {{}})", what,
      keys.size() == 1 ? "" : "s", fmt::join(keys, ", ")));
}

py::object render_mode_argument(py::handle render_mode) {
  if (render_mode.is_none()) {
    return py::none();
  }
  if (!py::isinstance<py::str>(render_mode) || render_mode.cast<std::string>() != "ansi") {
    throw py::value_error(
        fmt::format("render_mode {}: expected 'ansi' or None", std::string(py::repr(render_mode))));
  }
  return py::str("ansi");
}

py::object action_space_of(const AnyEnvironment& env) {
  return py::module_::import("rewardc.spaces").attr("Discrete")(env.action_count());
}

py::object observation_space_of(const ObservationLayout& layout) {
  const py::module_ spaces = py::module_::import("rewardc.spaces");
  if (layout.size() == 1) {
    return spaces.attr("Discrete")(layout[0].values, py::arg("start") = layout[0].lowest);
  }
  std::vector<std::int64_t> nvec;
  std::vector<std::int64_t> start;
  bool shifted = false;
  for (const SensorLayout& slot : layout) {
    nvec.push_back(slot.values);
    start.push_back(slot.lowest);
    shifted = shifted || slot.lowest != 0;
  }
  if (!shifted) {
    return spaces.attr("MultiDiscrete")(nvec);
  }
  return spaces.attr("MultiDiscrete")(nvec, py::arg("start") = start);
}

PythonEnvironment::PythonEnvironment(const std::string& name, py::handle spec, py::handle defines,
                                     std::int64_t step_cap, py::handle render_mode)
    : built_(std::move(build_environments(name, spec, defines, step_cap, 1, &recipe_)[0])),
      render_mode_(render_mode_argument(render_mode)) {}

PythonEnvironment::PythonEnvironment(EnvironmentRecipe recipe, py::handle render_mode)
    : built_(std::move(build_environments(recipe.name, recipe.spec_text, recipe.defines,
                                          recipe.step_cap, 1, &recipe_)[0])),
      render_mode_(render_mode_argument(render_mode)) {}

py::tuple PythonEnvironment::reset(py::handle seed, py::handle options) {
  check_reset_options(options, "reset(options)");
  std::uint64_t s = 0;
  if (seed.is_none()) {
    s = seeds_.next();
  } else {
    s = reset_seed_argument(seed, "reset(seed)");
    seeds_ = SplitMix64(s);
    // Gymnasium's rule: a seed given to reset reseeds np_random, made again on first use.
    np_seed_ = s;
    np_random_ = py::none();
  }
  started_ = true;
  replayable_ = true;
  episode_seed_ = s;
  actions_.clear();
  return py::make_tuple(observation_array(built_.env.reset(s)), py::dict());
}

py::tuple PythonEnvironment::step(py::handle action) {
  if (!started_) {
    throw std::logic_error(fmt::format("{}: step() before reset()", name()));
  }
  const std::int32_t a =
      action_argument(action, built_.env.action_count(), built_.env.action_names());
  const StepResult r = built_.env.step(a);
  if (replayable_) {
    // An episode longer than any step cap in use would make the record (and a copy's replay)
    // grow without bound: past this many steps a copy starts without the episode instead.
    if (actions_.size() < max_replayed_steps) {
      actions_.push_back(a);
    } else {
      replayable_ = false;
      actions_ = {};
    }
  }
  return py::make_tuple(observation_array(r.observation), r.reward, r.terminated, r.truncated,
                        py::dict());
}

py::object PythonEnvironment::render() const {
  if (render_mode_.is_none()) {
    return py::none();
  }
  return py::str(built_.env.render());
}

py::object PythonEnvironment::action_space() {
  // Made once and kept: a caller seeds env.action_space and samples from it later.
  if (action_space_.is_none()) {
    action_space_ = action_space_of(built_.env);
  }
  return action_space_;
}

py::object PythonEnvironment::observation_space() {
  if (observation_space_.is_none()) {
    observation_space_ = observation_space_of(built_.env.layout());
  }
  return observation_space_;
}

py::object PythonEnvironment::np_random() {
  if (np_random_.is_none()) {
    np_random_ = py::module_::import("numpy").attr("random").attr("default_rng")(np_seed_);
  }
  return np_random_;
}

namespace {
constexpr std::int64_t state_version = 1;
}  // namespace

py::tuple PythonEnvironment::get_state() const {
  py::object episode = py::none();
  if (started_ && replayable_) {
    episode =
        py::make_tuple(episode_seed_, py::bytes(reinterpret_cast<const char*>(actions_.data()),
                                                actions_.size() * sizeof(std::int32_t)));
  }
  return py::make_tuple(state_version, recipe_.name, recipe_.spec_text, recipe_.defines,
                        recipe_.step_cap, render_mode_, seeds_.state(), started_ && replayable_,
                        episode, np_seed_, np_random_, action_space_, observation_space_);
}

PythonEnvironment PythonEnvironment::from_state(const py::tuple& state) {
  if (state.size() != 13 || state[0].cast<std::int64_t>() != state_version) {
    throw py::value_error("rewardc.Environment: pickled by another version of rewardc");
  }
  EnvironmentRecipe recipe;
  recipe.name = state[1].cast<std::string>();
  recipe.spec_text = state[2];
  recipe.defines = state[3];
  recipe.step_cap = state[4].cast<std::int64_t>();
  PythonEnvironment env(std::move(recipe), state[5]);
  env.seeds_ = SplitMix64(state[6].cast<std::uint64_t>());
  env.started_ = state[7].cast<bool>();
  if (env.started_) {
    const auto episode = state[8].cast<py::tuple>();
    env.episode_seed_ = episode[0].cast<std::uint64_t>();
    const std::string bytes = episode[1].cast<std::string>();
    env.actions_.resize(bytes.size() / sizeof(std::int32_t));
    std::memcpy(env.actions_.data(), bytes.data(), env.actions_.size() * sizeof(std::int32_t));
    // The episode again from its seed and actions: the same state, since an episode's
    // randomness is all drawn from its seed.
    env.built_.env.reset(env.episode_seed_);
    for (const std::int32_t a : env.actions_) {
      env.built_.env.step(a);
    }
  }
  env.np_seed_ = state[9].cast<std::uint64_t>();
  env.np_random_ = state[10];
  env.action_space_ = state[11];
  env.observation_space_ = state[12];
  return env;
}

void bind_environment(py::module_& m) {
  m.def(
      "environment_names",
      [] {
        std::vector<std::string> names;
        for (std::string_view n : environment_names()) {
          names.emplace_back(n);
        }
        return names;
      },
      "The names of the built-in environments that rewardc.Environment and "
      "rewardc.VectorEnvironment make, a list of str: gridworld, sid, fruit, taxi, key_door.");
  py::class_<PythonEnvironment> cls(
      m, "Environment",
      "One of rewardc's built-in environments (gridworld, sid, fruit, taxi, key_door) with "
      "Gymnasium's API, stepped in C++.\n\n"
      "Made from its name and optionally a spec (a path or the spec's text) and defines, it is "
      "configured to fit the spec as `rewardc run --env` configures it (the grid world's size "
      "and goals from the spec's domains, SID's rules from its reward); without a spec, the "
      "default configuration. step_cap (an int, 0 for the environment's own) truncates "
      "episodes; render_mode is 'ansi' (render() returns the grid as text) or None. Raises "
      "ValueError for an unknown name, a negative step cap or a configuration that cannot be "
      "laid out, and rewardc.SpecError for a spec that does not compile.\n\n"
      "Observations are int32 numpy arrays of the spec's slots, actions ints. Pickling and "
      "copy.copy/copy.deepcopy carry the environment whole: its name, the spec's text (not its "
      "path), defines, step cap, render mode, stream of episode seeds, np_random, its spaces, "
      "and the episode in progress, rebuilt by replaying the episode's seed and actions, so "
      "that the copy's next steps are the original's bit for bit. An episode that C++ code "
      "stepped behind Python's back (Agent.evaluate and train's C++ path step the environment "
      "themselves) is not carried, nor one longer than 2**20 steps: such a copy has no "
      "episode in progress until reset.\n\n"
      "The class attribute metadata is Gymnasium's: {'render_modes': ['ansi'], "
      "'render_fps': 4}.");
  cls.def(py::init<const std::string&, py::handle, py::handle, std::int64_t, py::handle>(),
          py::arg("name"), py::arg("spec") = py::none(), py::arg("defines") = py::none(),
          py::kw_only(), py::arg("step_cap") = 0, py::arg("render_mode") = "ansi",
          "Makes the named built-in environment, fitted to spec (a path or the spec's text; "
          "None: the default configuration) with defines (a dict of const overrides), "
          "episodes truncated at step_cap steps (0: the environment's own cap) and render_mode "
          "'ansi' or None. Raises ValueError for a bad name, step cap, render mode or "
          "configuration, rewardc.SpecError for a bad spec.")
      .def("reset", &PythonEnvironment::reset, py::kw_only(), py::arg("seed") = py::none(),
           py::arg("options") = py::none(),
           "Starts an episode; returns (observation, info): an int32 numpy array of the spec's "
           "slots and an empty dict. seed (any int, taken modulo 2**64) plays that seed's "
           "episode, the one `rewardc run` plays for it, restarts the environment's stream of "
           "episode seeds from it and reseeds np_random; None takes the stream's next seed "
           "(a new environment's stream is that of seed 0), so a run of reset() calls is "
           "reproducible. options must be None or an empty dict: the built-in environments "
           "take no options (ValueError naming the keys given; TypeError for a non-dict).")
      .def("step", &PythonEnvironment::step, py::arg("action"),
           "Applies action (an int or numpy integer in 0 .. action_count - 1); returns "
           "(observation, reward, terminated, truncated, info): the next int32 observation, "
           "the environment's own reward (a float), whether the task ended, whether the step "
           "cap cut the episode, and an empty dict. Raises TypeError for an action that is not "
           "an int, ValueError for one out of range, RuntimeError before reset() or after the "
           "episode ended.")
      .def("render", &PythonEnvironment::render,
           "The world now as text (render_mode 'ansi'): its grid, north up, and a status line "
           "(step, what is collected or visited, whether the episode is over); None when "
           "render_mode is None. Symbols: '@' the agent ('^' the car in SID), and per "
           "environment goals 'G'/'g' (visited), fruits 'F', keys 'a'.. and doors 'A'.. ('/' "
           "open), taxi stands R G Y B and walls '|', SID's road '.', off-road '#' and "
           "obstacles 'o'/'O'. Before the first reset, a line saying so.")
      .def(
          "close", [](PythonEnvironment&) {},
          "Gymnasium's close(): the built-in environments hold nothing to release, so this "
          "does nothing and the environment stays usable.")
      .def_property_readonly("action_space", &PythonEnvironment::action_space,
                             "The actions as rewardc.spaces.Discrete(action_count), made once "
                             "per environment (seeding it lasts).")
      .def_property_readonly(
          "observation_space", &PythonEnvironment::observation_space,
          "The observations as a rewardc.spaces.MultiDiscrete with one entry per slot (its "
          "number of values as nvec, its lowest value as start), or a Discrete for a spec of "
          "one slot; made once per environment.")
      .def_property("np_random", &PythonEnvironment::np_random, &PythonEnvironment::set_np_random,
                    "A numpy Generator for the caller's own draws, as Gymnasium's np_random: "
                    "seeded with the last seed given to reset(seed=...) (0 before any), made "
                    "again after each such reset; assignable. The environment's own "
                    "randomness does not use it.")
      .def_property_readonly("render_mode", &PythonEnvironment::render_mode,
                             "'ansi' (render() returns text) or None, as given when made.")
      .def_property_readonly(
          "unwrapped", [](py::object self) { return self; },
          "The environment itself: a built-in environment wraps nothing (Gymnasium's "
          "unwrapped).")
      .def_property_readonly("name", &PythonEnvironment::name,
                             "The environment's name: gridworld, sid, fruit, taxi or key_door.")
      .def_property_readonly(
          "config",
          [](const PythonEnvironment& e) {
            return py::module_::import("json").attr("loads")(e.built().config.dump());
          },
          "The configuration as a dict, as `rewardc run --format json` prints it under "
          "'environment' ({'name': 'fruit', 'fruits_present': 5, 'step_cap': 300}).")
      .def_property_readonly(
          "description", [](const PythonEnvironment& e) { return e.built().description; },
          "The configuration in words, a str ('5 fruits present, step cap 300').")
      .def_property_readonly(
          "action_count", [](const PythonEnvironment& e) { return e.built().env.action_count(); },
          "How many actions there are, an int; actions are 0 .. action_count - 1.")
      .def_property_readonly(
          "action_names",
          [](const PythonEnvironment& e) {
            std::vector<std::string> names;
            for (std::string_view n : e.built().env.action_names()) {
              names.emplace_back(n);
            }
            return names;
          },
          "The actions' names in order (the spec's action declarations), a list of str.")
      .def_property_readonly(
          "slot_names",
          [](const PythonEnvironment& e) {
            std::vector<std::string> names;
            for (const SensorLayout& s : e.built().env.layout()) {
              names.push_back(s.name);
            }
            return names;
          },
          "The observation's slots' names in order ('x', 'present[0]', ...), a list of str.")
      .def(
          "__copy__",
          [](const PythonEnvironment& e) { return PythonEnvironment::from_state(e.get_state()); },
          "A copy carrying the environment whole (its episode in progress, seed stream and "
          "configuration), as pickling does; as a shallow copy, it shares the Python objects "
          "it holds (action_space, observation_space, np_random) with the original.")
      .def(
          "__deepcopy__",
          [](const PythonEnvironment& e, py::handle memo) {
            // The Python parts (spaces, np_random) are deep-copied with the caller's memo.
            py::tuple state = e.get_state();
            py::object deepcopy = py::module_::import("copy").attr("deepcopy");
            py::list items(state);
            for (const std::size_t i : {3, 10, 11, 12}) {
              items[i] = deepcopy(items[i], memo);
            }
            return PythonEnvironment::from_state(py::tuple(items));
          },
          py::arg("memo"), "A deep copy carrying the environment whole, as pickling does.")
      .def(
          "__repr__",
          [](const PythonEnvironment& e) {
            return fmt::format("<rewardc.Environment {} ({})>", e.name(), e.built().description);
          },
          "A one-line description: the name and configuration.");
  py::dict metadata;
  metadata["render_modes"] = py::list(py::make_tuple("ansi"));
  metadata["render_fps"] = 4;
  cls.attr("metadata") = metadata;
  cls.def(py::pickle([](const PythonEnvironment& e) { return e.get_state(); },
                     [](const py::tuple& state) { return PythonEnvironment::from_state(state); }),
          "Pickling's rebuild from __getstate__'s state: the environment made again from its "
          "name, spec text, defines, step cap and render mode, with the state's seed stream, "
          "np_random and spaces, and its episode in progress replayed. Raises ValueError for a "
          "state of another version of rewardc.");
  // py::pickle gives __getstate__ no docstring: the same function again, with one.
  cls.attr("__getstate__") = py::cpp_function(
      [](const PythonEnvironment& e) { return e.get_state(); }, py::is_method(cls),
      py::name("__getstate__"),
      "The environment's state for pickling, a tuple: a version, the name, the spec's text, "
      "defines, step cap, render mode, the stream of episode seeds, the episode in progress "
      "(its seed and actions, when it can be replayed), np_random and the spaces. The "
      "environment is unchanged.");
  bind_vector_environment(m);
}

}  // namespace rewardc::python
