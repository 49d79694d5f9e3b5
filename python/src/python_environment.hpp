// A built-in environment (grid world, SID, fruit) as Python sees it: Gymnasium's reset/step
// signatures over the runtime's own class, fitted to a spec as `rewardc run --env` fits it.
#pragma once

#include <cstdint>
#include <string>

#include "driver/run_environment.hpp"
#include "python_module.hpp"
#include "rewardc/rng.hpp"

namespace rewardc::python {

class PythonEnvironment {
 public:
  PythonEnvironment(const std::string& name, py::handle spec, py::handle defines,
                    std::int64_t step_cap);

  // Gymnasium's reset: (observation, info). A seed restarts the environment's stream of
  // episode seeds; without one the next episode takes the stream's next seed (the stream
  // starts at seed 0), so that the same calls give the same episodes.
  py::tuple reset(py::handle seed, py::handle options);
  // Gymnasium's step: (observation, reward, terminated, truncated, info).
  py::tuple step(py::handle action);

  const std::string& name() const { return name_; }
  AnyEnvironment& env() { return built_.env; }
  const driver::run_detail::BuiltEnvironment& built() const { return built_; }

 private:
  std::string name_;
  driver::run_detail::BuiltEnvironment built_;
  SplitMix64 seeds_{0};
  bool started_ = false;
};

// An action from Python: an int (or numpy integer) in 0 .. count-1, else TypeError/ValueError.
std::int32_t action_argument(py::handle action, std::int32_t count,
                             std::span<const std::string_view> names);

}  // namespace rewardc::python
