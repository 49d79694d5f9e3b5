// rewardc.VectorEnvironment: K built-in environments stepped in lockstep in C++, with
// Gymnasium's vector API (0.29: same-step autoreset), and the lanes for C++ loops over them
// (Agent._train_vector).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "python_environment.hpp"

namespace rewardc::python {

class PythonVectorEnvironment {
 public:
  PythonVectorEnvironment(const std::string& name, py::handle spec, py::handle defines,
                          std::int64_t num_envs, std::int64_t step_cap, py::handle render_mode);
  // Moved, never copied (the lanes are not copyable); said outright because a vector's copy
  // constructor claims to exist whatever its elements, and pybind11 asks.
  PythonVectorEnvironment(PythonVectorEnvironment&&) = default;
  PythonVectorEnvironment& operator=(PythonVectorEnvironment&&) = default;
  PythonVectorEnvironment(const PythonVectorEnvironment&) = delete;
  PythonVectorEnvironment& operator=(const PythonVectorEnvironment&) = delete;

  // The C++ accessor for loops that step the lanes themselves: K = size() environments,
  // all of the same configuration (layout, actions). Stepping them leaves the Python-level
  // vector not knowing where its lanes are, so env() marks it as needing reset() before
  // the next step() from Python.
  std::size_t size() const { return lanes_.size(); }
  AnyEnvironment& env(std::size_t k) {
    started_ = false;
    return lanes_[k].env;
  }
  const AnyEnvironment& env(std::size_t k) const { return lanes_[k].env; }
  const std::string& name() const { return recipe_.name; }
  const driver::run_detail::BuiltEnvironment& built(std::size_t k) const { return lanes_[k]; }
  const ObservationLayout& layout() const { return lanes_[0].env.layout(); }

  // Gymnasium's vector reset: (observations (K, slots) int32, {}). seed None: every lane
  // takes its stream's next seed; an int s: lane k plays seed s + k (mod 2^64) and restarts
  // its stream there; a list: one int or None per lane.
  py::tuple reset(py::handle seed, py::handle options);
  // Gymnasium's vector step with same-step autoreset: (observations, rewards float64,
  // terminated, truncated, info), a lane that ended reset at once from its stream.
  py::tuple step(py::handle actions);
  py::object render() const;
  py::object render_mode() const { return render_mode_; }

  py::object single_action_space();
  py::object single_observation_space();
  py::object action_space();
  py::object observation_space();

  py::tuple get_state() const;
  static PythonVectorEnvironment from_state(const py::tuple& state);

 private:
  // A lane's episode as its seed and its actions since, for copies (as PythonEnvironment's).
  struct LaneRecord {
    std::uint64_t episode_seed = 0;
    std::vector<std::int32_t> actions;
    bool replayable = true;

    void begin(std::uint64_t seed) {
      episode_seed = seed;
      actions.clear();
      replayable = true;
    }
    void add(std::int32_t action) {
      if (!replayable) {
        return;
      }
      // As PythonEnvironment: a record of at most 2^20 steps, the copy starting without the
      // episode past it.
      if (actions.size() < (std::size_t{1} << 20)) {
        actions.push_back(action);
      } else {
        replayable = false;
        actions = {};
      }
    }
  };

  void read_actions(py::handle actions);

  EnvironmentRecipe recipe_;
  std::vector<driver::run_detail::BuiltEnvironment> lanes_;
  std::vector<SplitMix64> seeds_;      // lane k's stream of episode seeds
  std::vector<std::int32_t> actions_;  // the batch being stepped, checked
  std::vector<LaneRecord> records_;
  bool started_ = false;
  py::object render_mode_ = py::none();
  py::object single_action_space_ = py::none();
  py::object single_observation_space_ = py::none();
  py::object action_space_ = py::none();
  py::object observation_space_ = py::none();
};

void bind_vector_environment(py::module_& m);

}  // namespace rewardc::python
