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

 private:
  void read_actions(py::handle actions);

  EnvironmentRecipe recipe_;
  std::vector<driver::run_detail::BuiltEnvironment> lanes_;
  std::vector<SplitMix64> seeds_;      // lane k's stream of episode seeds
  std::vector<std::int32_t> actions_;  // the batch being stepped, checked
  bool started_ = false;
  py::object render_mode_ = py::none();
  py::object single_action_space_ = py::none();
  py::object single_observation_space_ = py::none();
  py::object action_space_ = py::none();
  py::object observation_space_ = py::none();
};

void bind_vector_environment(py::module_& m);

}  // namespace rewardc::python
