// rewardc.VectorEnvironment: the batch of a vector step in one C++ call, so that K lanes cost
// one Python round trip, not K.
#include "vector_environment.hpp"

#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

namespace rewardc::python {

namespace {

// Enough for any machine's memory to give out before the lanes do; a guard against a typo.
constexpr std::int64_t max_lanes = 1 << 16;

std::size_t lane_count(std::int64_t num_envs) {
  if (num_envs < 1 || num_envs > max_lanes) {
    throw py::value_error(
        fmt::format("num_envs {}: expected a number of lanes in 1 .. {}", num_envs, max_lanes));
  }
  return static_cast<std::size_t>(num_envs);
}

std::string python_type_name(py::handle h) {
  return py::str(py::type::of(h).attr("__name__"));
}

template <class T>
T element(const py::array& a, std::size_t k) {
  T value;
  std::memcpy(&value,
              static_cast<const char*>(a.data()) + static_cast<py::ssize_t>(k) * a.strides(0),
              sizeof(T));
  return value;
}

// A new C-contiguous array straight from numpy's C API, and its data: pybind11's array_t
// constructor builds shape and strides in heap vectors and checks flags, a fifth of a vector
// step's fixed cost, four times per step.
template <class T>
std::pair<py::object, T*> new_array(int type, std::initializer_list<Py_intptr_t> dims) {
  const auto& api = py::detail::npy_api::get();
  // The descriptor's reference is stolen by PyArray_NewFromDescr, even when it fails.
  PyObject* array = api.PyArray_NewFromDescr_(api.PyArray_Type_, api.PyArray_DescrFromType_(type),
                                              static_cast<int>(dims.size()), dims.begin(), nullptr,
                                              nullptr, 0, nullptr);
  if (array == nullptr) {
    throw py::error_already_set();
  }
  return {py::reinterpret_steal<py::object>(array),
          static_cast<T*>(static_cast<void*>(py::detail::array_proxy(array)->data))};
}

}  // namespace

PythonVectorEnvironment::PythonVectorEnvironment(const std::string& name, py::handle spec,
                                                 py::handle defines, std::int64_t num_envs,
                                                 std::int64_t step_cap, py::handle render_mode)
    : lanes_(build_environments(name, spec, defines, step_cap, lane_count(num_envs), &recipe_)),
      actions_(lanes_.size()),
      records_(lanes_.size()),
      render_mode_(render_mode_argument(render_mode)) {
  // Lane k's stream starts as an Environment's does after reset(seed=k): lanes differ from
  // the first reset() on, and the vector is reproducible without a seed.
  for (std::size_t k = 0; k < lanes_.size(); ++k) {
    seeds_.emplace_back(k);
  }
}

py::tuple PythonVectorEnvironment::reset(py::handle seed, py::handle options) {
  check_reset_options(options, "reset(options)");
  const std::size_t lanes = size();
  // Every seed is read before any lane changes, so a bad one leaves the vector as it was.
  std::vector<std::optional<std::uint64_t>> given(lanes);
  // A sequence first: a numpy array of seeds has __index__ too.
  if (seed.is_none()) {
  } else if (PySequence_Check(seed.ptr()) && !py::isinstance<py::str>(seed) &&
             !py::isinstance<py::bytes>(seed)) {
    const auto seq = py::reinterpret_borrow<py::sequence>(seed);
    if (py::len(seq) != lanes) {
      throw py::value_error(fmt::format("reset(seed): {} seeds for {} lanes; give one per lane",
                                        py::len(seq), lanes));
    }
    for (std::size_t k = 0; k < lanes; ++k) {
      const py::object item = seq[k];
      if (!item.is_none()) {
        given[k] = reset_seed_argument(item, fmt::format("reset(seed)[{}]", k).c_str());
      }
    }
  } else if (!PyFloat_Check(seed.ptr()) && PyIndex_Check(seed.ptr())) {
    const std::uint64_t base = reset_seed_argument(seed, "reset(seed)");
    for (std::size_t k = 0; k < lanes; ++k) {
      given[k] = base + k;  // modulo 2^64, as Gymnasium's vector environments seed lane k
    }
  } else {
    throw py::type_error(
        fmt::format("reset(seed): expected None, an int or a sequence of {} ints or Nones, not {}",
                    lanes, python_type_name(seed)));
  }
  const auto slots = static_cast<py::ssize_t>(layout().size());
  py::array_t<std::int32_t> observations({static_cast<py::ssize_t>(lanes), slots});
  std::int32_t* out = observations.mutable_data();
  for (std::size_t k = 0; k < lanes; ++k) {
    std::uint64_t s = 0;
    if (given[k]) {
      s = *given[k];
      seeds_[k] = SplitMix64(s);
    } else {
      s = seeds_[k].next();
    }
    const std::span<const std::int32_t> first = lanes_[k].env.reset(s);
    records_[k].begin(s);
    std::memcpy(out + k * static_cast<std::size_t>(slots), first.data(),
                first.size() * sizeof(std::int32_t));
  }
  started_ = true;
  return py::make_tuple(observations, py::dict());
}

void PythonVectorEnvironment::read_actions(py::handle actions) {
  const std::size_t lanes = size();
  const int count = lanes_[0].env.action_count();
  const auto out_of_range = [&](std::size_t k, const std::string& value) {
    return py::value_error(fmt::format("actions[{}] (lane {}): action {} is not in 0 .. {} ({})", k,
                                       k, value, count - 1,
                                       fmt::join(lanes_[0].env.action_names(), ", ")));
  };
  if (py::isinstance<py::array>(actions)) {
    const auto a = py::reinterpret_borrow<py::array>(actions);
    if (a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != lanes) {
      std::vector<py::ssize_t> shape(a.shape(), a.shape() + a.ndim());
      throw py::value_error(fmt::format(
          "actions: an array of shape ({}); expected {} actions, one per lane, in a 1-D array",
          fmt::join(shape, ", "), lanes));
    }
    const char kind = a.dtype().kind();
    const auto itemsize = a.dtype().itemsize();
    if (kind != 'i' && kind != 'u') {
      throw py::type_error(
          fmt::format("actions: an array of dtype {}; actions are integers (any integer dtype)",
                      std::string(py::str(static_cast<const py::handle&>(a.dtype())))));
    }
    for (std::size_t k = 0; k < lanes; ++k) {
      long long v = 0;
      if (kind == 'u' && itemsize == 8) {
        const std::uint64_t u = element<std::uint64_t>(a, k);
        if (u >= static_cast<std::uint64_t>(count)) {
          throw out_of_range(k, std::to_string(u));
        }
        v = static_cast<long long>(u);
      } else if (kind == 'i') {
        v = itemsize == 1   ? element<std::int8_t>(a, k)
            : itemsize == 2 ? element<std::int16_t>(a, k)
            : itemsize == 4 ? element<std::int32_t>(a, k)
                            : element<std::int64_t>(a, k);
      } else {
        v = itemsize == 1   ? element<std::uint8_t>(a, k)
            : itemsize == 2 ? element<std::uint16_t>(a, k)
                            : element<std::uint32_t>(a, k);
      }
      if (v < 0 || v >= count) {
        throw out_of_range(k, std::to_string(v));
      }
      actions_[k] = static_cast<std::int32_t>(v);
    }
    return;
  }
  if (!PySequence_Check(actions.ptr()) || py::isinstance<py::str>(actions) ||
      py::isinstance<py::bytes>(actions)) {
    throw py::type_error(
        fmt::format("actions: expected a 1-D array or a sequence of {} ints, one per lane, not {}",
                    lanes, python_type_name(actions)));
  }
  const auto seq = py::reinterpret_borrow<py::sequence>(actions);
  if (py::len(seq) != lanes) {
    throw py::value_error(
        fmt::format("actions: {} actions for {} lanes; give one per lane", py::len(seq), lanes));
  }
  for (std::size_t k = 0; k < lanes; ++k) {
    const py::object item = seq[k];
    if (PyFloat_Check(item.ptr()) || !PyIndex_Check(item.ptr())) {
      throw py::type_error(
          fmt::format("actions[{}] (lane {}): {} is a {}; an action is an int in "
                      "0 .. {}",
                      k, k, std::string(py::repr(item)), python_type_name(item), count - 1));
    }
    const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(item.ptr()));
    if (!index) {
      throw py::error_already_set();
    }
    int overflow = 0;
    const long long v = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
    if (overflow != 0 || v < 0 || v >= count) {
      throw out_of_range(k, std::string(py::str(index)));
    }
    actions_[k] = static_cast<std::int32_t>(v);
  }
}

py::tuple PythonVectorEnvironment::step(py::handle actions) {
  if (!started_) {
    throw std::logic_error(fmt::format(
        "VectorEnvironment {}: step() before reset() (or after C++ code stepped the lanes)",
        name()));
  }
  read_actions(actions);
  const std::size_t lanes = size();
  const auto slots = static_cast<std::size_t>(layout().size());
  const auto k_lanes = static_cast<py::ssize_t>(lanes);
  using api = py::detail::npy_api;
  auto [observations, obs] = new_array<std::int32_t>(
      api::NPY_INT32_, {static_cast<Py_intptr_t>(lanes), static_cast<Py_intptr_t>(slots)});
  auto [rewards, reward] = new_array<double>(api::NPY_DOUBLE_, {k_lanes});
  auto [terminated, term] = new_array<bool>(api::NPY_BOOL_, {k_lanes});
  auto [truncated, trunc] = new_array<bool>(api::NPY_BOOL_, {k_lanes});
  std::vector<std::pair<std::size_t, py::object>> finals;
  for (std::size_t k = 0; k < lanes; ++k) {
    AnyEnvironment& env = lanes_[k].env;
    const StepResult r = env.step(actions_[k]);
    reward[k] = r.reward;
    term[k] = r.terminated;
    trunc[k] = r.truncated;
    std::span<const std::int32_t> row = r.observation;
    if (r.terminated || r.truncated) {
      // Gymnasium 0.29's autoreset: the ended episode's last observation goes to info, the
      // row gets the next episode's first, in this same step.
      finals.emplace_back(k, observation_array(r.observation));
      const std::uint64_t s = seeds_[k].next();
      row = env.reset(s);
      records_[k].begin(s);
    } else {
      records_[k].add(actions_[k]);
    }
    std::memcpy(obs + k * slots, row.data(), slots * sizeof(std::int32_t));
  }
  py::dict info;
  if (!finals.empty()) {
    const py::module_ np = py::module_::import("numpy");
    py::object final_observation =
        np.attr("full")(k_lanes, py::none(), py::arg("dtype") = "object");
    py::object final_info = np.attr("full")(k_lanes, py::none(), py::arg("dtype") = "object");
    py::array_t<bool> observation_mask(k_lanes);
    std::fill_n(observation_mask.mutable_data(), lanes, false);
    for (auto& [k, last] : finals) {
      final_observation[py::int_(k)] = last;
      final_info[py::int_(k)] = py::dict();
      observation_mask.mutable_data()[k] = true;
    }
    info["final_observation"] = final_observation;
    info["_final_observation"] = observation_mask;
    info["final_info"] = final_info;
    info["_final_info"] = np.attr("array")(observation_mask);
  }
  return py::make_tuple(observations, rewards, terminated, truncated, info);
}

py::object PythonVectorEnvironment::render() const {
  if (render_mode_.is_none()) {
    return py::none();
  }
  py::tuple views(size());
  for (std::size_t k = 0; k < size(); ++k) {
    views[k] = py::str(lanes_[k].env.render());
  }
  return views;
}

py::object PythonVectorEnvironment::single_action_space() {
  if (single_action_space_.is_none()) {
    single_action_space_ = action_space_of(lanes_[0].env);
  }
  return single_action_space_;
}

py::object PythonVectorEnvironment::single_observation_space() {
  if (single_observation_space_.is_none()) {
    single_observation_space_ = observation_space_of(layout());
  }
  return single_observation_space_;
}

py::object PythonVectorEnvironment::action_space() {
  if (action_space_.is_none()) {
    const py::module_ np = py::module_::import("numpy");
    action_space_ =
        py::module_::import("rewardc.spaces")
            .attr("MultiDiscrete")(np.attr("full")(size(), lanes_[0].env.action_count()));
  }
  return action_space_;
}

py::object PythonVectorEnvironment::observation_space() {
  if (observation_space_.is_none()) {
    std::vector<std::vector<std::int64_t>> nvec(size());
    std::vector<std::vector<std::int64_t>> start(size());
    for (std::size_t k = 0; k < size(); ++k) {
      for (const SensorLayout& slot : layout()) {
        nvec[k].push_back(slot.values);
        start[k].push_back(slot.lowest);
      }
    }
    // (K, slots) like the observations step() returns, for one slot too.
    observation_space_ =
        py::module_::import("rewardc.spaces").attr("MultiDiscrete")(nvec, py::arg("start") = start);
  }
  return observation_space_;
}

namespace {
constexpr std::int64_t vector_state_version = 1;
}  // namespace

py::tuple PythonVectorEnvironment::get_state() const {
  py::list streams;
  py::list episodes;
  bool replayable = started_;
  for (std::size_t k = 0; k < size(); ++k) {
    streams.append(seeds_[k].state());
    replayable = replayable && records_[k].replayable;
  }
  if (replayable) {
    for (const LaneRecord& record : records_) {
      episodes.append(py::make_tuple(record.episode_seed,
                                     py::bytes(reinterpret_cast<const char*>(record.actions.data()),
                                               record.actions.size() * sizeof(std::int32_t))));
    }
  }
  return py::make_tuple(vector_state_version, recipe_.name, recipe_.spec_text, recipe_.defines,
                        recipe_.step_cap, render_mode_, size(), streams, replayable, episodes,
                        py::make_tuple(single_action_space_, single_observation_space_,
                                       action_space_, observation_space_));
}

PythonVectorEnvironment PythonVectorEnvironment::from_state(const py::tuple& state) {
  if (state.size() != 11 || state[0].cast<std::int64_t>() != vector_state_version) {
    throw py::value_error("rewardc.VectorEnvironment: pickled by another version of rewardc");
  }
  PythonVectorEnvironment v(state[1].cast<std::string>(), state[2], state[3],
                            state[6].cast<std::int64_t>(), state[4].cast<std::int64_t>(), state[5]);
  const auto streams = state[7].cast<py::list>();
  for (std::size_t k = 0; k < v.size(); ++k) {
    v.seeds_[k] = SplitMix64(streams[k].cast<std::uint64_t>());
  }
  v.started_ = state[8].cast<bool>();
  if (v.started_) {
    const auto episodes = state[9].cast<py::list>();
    for (std::size_t k = 0; k < v.size(); ++k) {
      const auto episode = episodes[k].cast<py::tuple>();
      LaneRecord& record = v.records_[k];
      record.begin(episode[0].cast<std::uint64_t>());
      const std::string bytes = episode[1].cast<std::string>();
      record.actions.resize(bytes.size() / sizeof(std::int32_t));
      std::memcpy(record.actions.data(), bytes.data(),
                  record.actions.size() * sizeof(std::int32_t));
      // The lane's episode again from its seed and actions, as Environment's unpickling.
      v.lanes_[k].env.reset(record.episode_seed);
      for (const std::int32_t a : record.actions) {
        v.lanes_[k].env.step(a);
      }
    }
  }
  const auto spaces = state[10].cast<py::tuple>();
  v.single_action_space_ = spaces[0];
  v.single_observation_space_ = spaces[1];
  v.action_space_ = spaces[2];
  v.observation_space_ = spaces[3];
  return v;
}

void bind_vector_environment(py::module_& m) {
  py::class_<PythonVectorEnvironment> cls(
      m, "VectorEnvironment",
      "num_envs copies (lanes) of one built-in environment stepped in lockstep in C++, with "
      "Gymnasium's vector API (gymnasium.vector, 0.29): reset() and step() take and return "
      "batches, one row per lane, in one call.\n\n"
      "Made as rewardc.Environment is (name, spec, defines, step_cap, render_mode), with "
      "num_envs (an int, 1 or more) lanes, all of the same configuration. A lane whose "
      "episode ends in a step is reset in that same step (autoreset): its row of the "
      "returned observations is the new episode's first observation, and info holds the "
      "ended episode's last one under 'final_observation' (a numpy object array, None for "
      "the other lanes) with the mask '_final_observation', and 'final_info' / '_final_info' "
      "({} per ended lane), Gymnasium's keys; info is {} in a step where no lane ended.\n\n"
      "Seeds: lane k has its own stream of episode seeds, as an Environment has; reset(seed=s) "
      "plays seed s + k in lane k (modulo 2**64) and restarts its stream there, so lane k's "
      "episodes, autoresets included, are those of an Environment reset with seed=s + k and "
      "then with reset() at each episode's end. A new vector's lane k starts with the stream "
      "of seed k.\n\n"
      "Pickling and copy.copy/copy.deepcopy carry the vector whole, as for "
      "rewardc.Environment: every lane's seed stream and episode in progress (replayed from "
      "its seed and actions), so that the copy's next steps are the original's bit for bit; "
      "after C++ code stepped the lanes (Agent's vector training), or with an episode longer "
      "than 2**20 steps, the copy needs reset() first.\n\n"
      "The class attributes are Gymnasium's: metadata {'render_modes': ['ansi'], "
      "'render_fps': 4, 'autoreset_mode': 'same-step'} and is_vector_env True.");
  cls.def(py::init<const std::string&, py::handle, py::handle, std::int64_t, std::int64_t,
                   py::handle>(),
          py::arg("name"), py::arg("spec") = py::none(), py::arg("defines") = py::none(),
          py::kw_only(), py::arg("num_envs"), py::arg("step_cap") = 0,
          py::arg("render_mode") = "ansi",
          "Makes num_envs lanes of the named built-in environment, fitted to spec (a path or "
          "the spec's text; None: the default configuration) with defines, episodes truncated "
          "at step_cap steps (0: the environment's own cap) and render_mode 'ansi' or None. "
          "Raises ValueError for num_envs below 1 and for what rewardc.Environment refuses.")
      .def("reset", &PythonVectorEnvironment::reset, py::kw_only(), py::arg("seed") = py::none(),
           py::arg("options") = py::none(),
           "Starts an episode in every lane; returns (observations, info): an int32 numpy "
           "array of shape (num_envs, slots) and an empty dict. seed: None (every lane takes "
           "its stream's next seed), an int s (lane k plays seed s + k and restarts its stream "
           "from it) or a list of num_envs ints or Nones, one per lane. options: None or an "
           "empty dict (ValueError naming any key). A bad seed raises before any lane resets.")
      .def("step", &PythonVectorEnvironment::step, py::arg("actions"),
           "Steps every lane with its action (actions: a 1-D integer numpy array or a sequence "
           "of num_envs ints); returns (observations int32 (num_envs, slots), rewards float64 "
           "(num_envs,), terminated bool (num_envs,), truncated bool (num_envs,), info), with "
           "lanes that ended reset in the same step (see the class). Every action is checked "
           "before any lane steps: TypeError for a non-integer dtype or element, ValueError "
           "for a wrong length or an action out of range (naming the lane), RuntimeError "
           "before reset().")
      .def("render", &PythonVectorEnvironment::render,
           "A tuple of num_envs strs, each lane's render() as rewardc.Environment draws it; "
           "None when render_mode is None.")
      .def(
          "close", [](PythonVectorEnvironment&) {},
          "Gymnasium's close(): the lanes hold nothing to release; this does nothing and the "
          "vector stays usable.")
      .def_property_readonly(
          "num_envs", [](const PythonVectorEnvironment& v) { return v.size(); },
          "How many lanes step in lockstep, an int.")
      .def_property_readonly("single_action_space", &PythonVectorEnvironment::single_action_space,
                             "One lane's actions, rewardc.spaces.Discrete(action_count).")
      .def_property_readonly("single_observation_space",
                             &PythonVectorEnvironment::single_observation_space,
                             "One lane's observations, as rewardc.Environment.observation_space.")
      .def_property_readonly(
          "action_space", &PythonVectorEnvironment::action_space,
          "A batch of actions, rewardc.spaces.MultiDiscrete of num_envs entries of action_count.")
      .def_property_readonly("observation_space", &PythonVectorEnvironment::observation_space,
                             "A batch of observations, rewardc.spaces.MultiDiscrete of shape "
                             "(num_envs, slots), the shape step() returns.")
      .def_property_readonly("render_mode", &PythonVectorEnvironment::render_mode,
                             "'ansi' (render() returns text) or None, as given when made.")
      .def_property_readonly(
          "unwrapped", [](py::object self) { return self; },
          "The vector itself: it wraps nothing (Gymnasium's unwrapped).")
      .def_property_readonly("name", &PythonVectorEnvironment::name,
                             "The environment's name: gridworld, sid, fruit, taxi or key_door.")
      .def_property_readonly(
          "config",
          [](const PythonVectorEnvironment& v) {
            return py::module_::import("json").attr("loads")(v.built(0).config.dump());
          },
          "Every lane's configuration as a dict, as rewardc.Environment.config.")
      .def_property_readonly(
          "description", [](const PythonVectorEnvironment& v) { return v.built(0).description; },
          "Every lane's configuration in words, a str.")
      .def_property_readonly(
          "action_count", [](const PythonVectorEnvironment& v) { return v.env(0).action_count(); },
          "How many actions a lane has, an int.")
      .def_property_readonly(
          "action_names",
          [](const PythonVectorEnvironment& v) {
            std::vector<std::string> names;
            for (std::string_view n : v.env(0).action_names()) {
              names.emplace_back(n);
            }
            return names;
          },
          "The actions' names in order, a list of str.")
      .def_property_readonly(
          "slot_names",
          [](const PythonVectorEnvironment& v) {
            std::vector<std::string> names;
            for (const SensorLayout& s : v.layout()) {
              names.push_back(s.name);
            }
            return names;
          },
          "The observation's slots' names in order, a list of str.")
      .def(
          "__copy__",
          [](const PythonVectorEnvironment& v) {
            return PythonVectorEnvironment::from_state(v.get_state());
          },
          "A copy carrying every lane whole, as pickling does; as a shallow copy, it shares "
          "the spaces with the original.")
      .def(
          "__deepcopy__",
          [](const PythonVectorEnvironment& v, py::handle memo) {
            py::list items(v.get_state());
            py::object deepcopy = py::module_::import("copy").attr("deepcopy");
            items[3] = deepcopy(items[3], memo);
            items[10] = deepcopy(items[10], memo);
            return PythonVectorEnvironment::from_state(py::tuple(items));
          },
          py::arg("memo"), "A deep copy carrying every lane whole, as pickling does.")
      .def(
          "__repr__",
          [](const PythonVectorEnvironment& v) {
            return fmt::format("<rewardc.VectorEnvironment {} x {} ({})>", v.size(), v.name(),
                               v.built(0).description);
          },
          "A one-line description: the name and configuration.");
  py::dict metadata;
  metadata["render_modes"] = py::list(py::make_tuple("ansi"));
  metadata["render_fps"] = 4;
  metadata["autoreset_mode"] = "same-step";
  cls.attr("metadata") = metadata;
  cls.attr("is_vector_env") = true;
  cls.def(
      py::pickle([](const PythonVectorEnvironment& v) { return v.get_state(); },
                 [](const py::tuple& state) { return PythonVectorEnvironment::from_state(state); }),
      "Pickling's rebuild from __getstate__'s state: the lanes made again from the name, "
      "spec text, defines, step cap and render mode, each with its seed stream and its "
      "episode in progress replayed, and the spaces. Raises ValueError for a state of "
      "another version of rewardc.");
  // py::pickle gives __getstate__ no docstring: the same function again, with one.
  cls.attr("__getstate__") = py::cpp_function(
      [](const PythonVectorEnvironment& v) { return v.get_state(); }, py::is_method(cls),
      py::name("__getstate__"),
      "The vector's state for pickling, a tuple: a version, the name, the spec's text, "
      "defines, step cap, render mode, num_envs, every lane's stream of episode seeds and "
      "episode in progress (its seed and actions, when every lane's can be replayed), and the "
      "spaces. The vector is unchanged.");
}

}  // namespace rewardc::python
