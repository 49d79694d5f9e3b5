// A built-in environment (grid world, SID, fruit, taxi, keys and doors) as Python sees it:
// Gymnasium's reset/step signatures over the runtime's own class, fitted to a spec as
// `rewardc run --env` fits it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "driver/run_environment.hpp"
#include "python_module.hpp"
#include "rewardc/rng.hpp"

namespace rewardc::python {

// What an environment is made from, kept so that a copy (pickle, deepcopy) or a vector of
// lanes can build the same one again: the spec's text, not its path, so that it unpickles
// anywhere.
struct EnvironmentRecipe {
  std::string name;
  py::object spec_text = py::none();  // str, or None for the default configuration
  py::object defines = py::none();
  std::int64_t step_cap = 0;
};

// Checks the arguments and builds `count` copies of the named environment from one reading of
// the spec; ValueError for an unknown name, a negative step cap or a configuration that cannot
// be laid out. `recipe` gets what rebuilds it.
std::vector<driver::run_detail::BuiltEnvironment> build_environments(
    const std::string& name, py::handle spec, py::handle defines, std::int64_t step_cap,
    std::size_t count, EnvironmentRecipe* recipe);

class PythonEnvironment {
 public:
  PythonEnvironment(const std::string& name, py::handle spec, py::handle defines,
                    std::int64_t step_cap, py::handle render_mode);
  // For unpickling: the environment of `recipe`, before any reset.
  explicit PythonEnvironment(EnvironmentRecipe recipe, py::handle render_mode);

  // Gymnasium's reset: (observation, info). A seed restarts the environment's stream of
  // episode seeds; without one the next episode takes the stream's next seed (the stream
  // starts at seed 0), so that the same calls give the same episodes.
  py::tuple reset(py::handle seed, py::handle options);
  // Gymnasium's step: (observation, reward, terminated, truncated, info).
  py::tuple step(py::handle action);
  py::object render() const;

  py::object action_space();
  py::object observation_space();
  py::object np_random();
  void set_np_random(py::object generator) { np_random_ = std::move(generator); }
  py::object render_mode() const { return render_mode_; }

  py::tuple get_state() const;
  static PythonEnvironment from_state(const py::tuple& state);

  const std::string& name() const { return recipe_.name; }
  // For C++ loops that step the environment themselves (Agent.train, evaluate): whatever
  // they do is not in the record of actions a copy replays, so a copy made afterwards starts
  // with no episode in progress until the next reset.
  AnyEnvironment& env() {
    replayable_ = false;
    return built_.env;
  }
  const driver::run_detail::BuiltEnvironment& built() const { return built_; }

 private:
  EnvironmentRecipe recipe_;
  driver::run_detail::BuiltEnvironment built_;
  SplitMix64 seeds_{0};
  bool started_ = false;
  // The episode in progress as its seed and the actions since its reset: replaying them on a
  // new environment gives this one's state exactly, since everything random in an episode
  // is drawn from the seed. False once C++ code has stepped the environment behind it.
  bool replayable_ = true;
  std::uint64_t episode_seed_ = 0;
  std::vector<std::int32_t> actions_;
  std::uint64_t np_seed_ = 0;
  py::object np_random_ = py::none();
  py::object render_mode_ = py::none();
  py::object action_space_ = py::none();
  py::object observation_space_ = py::none();
};

// An action from Python: an int (or numpy integer) in 0 .. count-1, else TypeError/ValueError.
std::int32_t action_argument(py::handle action, std::int32_t count,
                             std::span<const std::string_view> names);

// A seed argument of reset(): any int, taken modulo 2^64 (Python's seeds are arbitrary
// integers); TypeError for anything else. `what` names it in the message.
std::uint64_t reset_seed_argument(py::handle seed, const char* what);
// reset()'s options: None or a dict with no keys (the built-in environments take none);
// TypeError for another type, ValueError naming the keys.
void check_reset_options(py::handle options, const char* what);
// render_mode: "ansi" or None, else ValueError.
py::object render_mode_argument(py::handle render_mode);
// Gymnasium's spaces (rewardc.spaces) for an environment's actions and observations.
py::object action_space_of(const AnyEnvironment& env);
py::object observation_space_of(const ObservationLayout& layout);

}  // namespace rewardc::python
