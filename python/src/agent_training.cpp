// rewardc.Agent's C++ training (rewardc.train on built-in environments, one or K lanes) and
// evaluation, seeded as `rewardc run` seeds them.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "agent_lanes.hpp"
#include "command_line/command_line.hpp"
#include "driver/run_progress.hpp"
#include "python_agent.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::python {

namespace {

py::object json_object(const driver::run_detail::Json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace

void PythonAgent::check_environment(AnyEnvironment& env, const std::string& name) {
  if (auto why = layout_mismatch(layout_, env.layout())) {
    throw py::value_error(
        fmt::format("environment '{}' does not match the agent's spec: {}", name, *why));
  }
  if (auto why = driver::run_detail::action_mismatch(analyzed_->agent_model(), env)) {
    throw py::value_error(
        fmt::format("environment '{}' does not match the agent's spec: {}", name, *why));
  }
}

void PythonAgent::check_environment(PythonEnvironment& env) {
  check_environment(env.env(), env.name());
}

driver::run_detail::Seeding PythonAgent::seeding(const std::string& env_name, py::handle seed,
                                                 py::handle world) {
  driver::run_detail::Seeding s;
  s.seed = seed.is_none() ? seed_ : seed_argument(seed);
  if (world.is_none()) {
    s.fixed_world = fixed_world_by_default(env_name);  // as `rewardc run` chooses
  } else {
    const auto w = world.cast<std::string>();
    if (w != "fixed" && w != "random") {
      static constexpr std::string_view names[] = {"fixed", "random"};
      throw py::value_error(command_line::unknown_choice("world", w, names));
    }
    s.fixed_world = w == "fixed";
  }
  return s;
}

py::dict PythonAgent::train_builtin(PythonEnvironment& env, std::int64_t steps, py::handle seed,
                                    py::handle world, bool progress) {
  check_episodes("rewardc.train");
  if (steps < 0) {
    throw py::value_error(fmt::format("steps {}: expected 0 or more", steps));
  }
  check_environment(env);
  const driver::run_detail::Seeding s = seeding(env.name(), seed, world);
  driver::run_detail::EpisodeLog history(groups_);
  const std::uint64_t before = agent_->steps();
  driver::run_detail::TrainingTail tail;
  abandon_all();
  {
    const Busy busy(*this, "rewardc.train");
    // Other Python threads run meanwhile; this loop touches no Python object but for the
    // signal check, which takes the lock back for the moment it needs.
    const py::gil_scoped_release unlocked;
    driver::run_detail::Progress bar(progress, "rewardc.train");
    tail = driver::run_detail::train(*agent_, env.env(), *evaluator_, s, steps, history, &bar, [] {
      const py::gil_scoped_acquire locked;
      return PyErr_CheckSignals() != 0;
    });
  }
  abandon_all();  // the unfinished episode is abandoned, as `rewardc run` does
  return training_result(tail, history, before);
}

py::dict PythonAgent::train_lanes_on(std::span<AnyEnvironment* const> envs, const std::string& name,
                                     std::int64_t steps, py::handle seed, py::handle world,
                                     bool progress) {
  check_episodes("rewardc.train");
  if (steps < 0) {
    throw py::value_error(fmt::format("steps {}: expected 0 or more", steps));
  }
  if (envs.empty()) {
    throw py::value_error("envs: expected at least one environment");
  }
  for (AnyEnvironment* e : envs) {
    check_environment(*e, name);
  }
  const driver::run_detail::Seeding s = seeding(name, seed, world);
  driver::run_detail::EpisodeLog history(groups_);
  const std::uint64_t before = agent_->steps();
  abandon_all();
  ensure_lanes(envs.size());
  driver::run_detail::TrainingTail tail;
  {
    const Busy busy(*this, "rewardc.train");
    const py::gil_scoped_release unlocked;
    driver::run_detail::Progress bar(progress, "rewardc.train");
    std::vector<Agent::EpisodeContext> contexts;
    contexts.reserve(extra_.size());
    // The lanes' own contexts, moved in and back: train_lanes takes them as a vector.
    for (Lane& l : extra_) {
      contexts.push_back(std::move(l.context));
    }
    try {
      tail = train_lanes(*agent_, contexts, envs, *evaluator_, s, steps, history, &bar, [] {
        const py::gil_scoped_acquire locked;
        return PyErr_CheckSignals() != 0;
      });
    } catch (...) {
      for (std::size_t k = 0; k < extra_.size(); ++k) {
        extra_[k].context = std::move(contexts[k]);
      }
      throw;
    }
    for (std::size_t k = 0; k < extra_.size(); ++k) {
      extra_[k].context = std::move(contexts[k]);
    }
  }
  abandon_all();
  return training_result(tail, history, before);
}

py::dict PythonAgent::train_lanes_list(py::list envs, std::int64_t steps, py::handle seed,
                                       py::handle world, bool progress) {
  std::vector<AnyEnvironment*> list;
  std::string name;
  for (py::handle e : envs) {
    PythonEnvironment& env = e.cast<PythonEnvironment&>();
    if (!name.empty() && env.name() != name) {
      throw py::value_error(
          fmt::format("envs: environment '{}' among '{}' environments; the lanes train on one kind",
                      env.name(), name));
    }
    name = env.name();
    list.push_back(&env.env());
  }
  return train_lanes_on(list, name, steps, seed, world, progress);
}

py::object PythonAgent::evaluate(py::object self, py::handle env, std::int64_t episodes,
                                 py::handle seed, py::handle world, bool deterministic,
                                 py::handle observation, py::handle action) {
  PythonAgent& a = self.cast<PythonAgent&>();
  a.check_free("evaluate");
  if (!py::isinstance<PythonEnvironment>(env) || !observation.is_none() || !action.is_none()) {
    return py::module_::import("rewardc._training")
        .attr("_evaluate_python")(self, env, episodes, seed, world, deterministic, observation,
                                  action);
  }
  if (episodes < 1) {
    throw py::value_error(fmt::format("episodes {}: expected at least 1", episodes));
  }
  PythonEnvironment& e = env.cast<PythonEnvironment&>();
  a.check_environment(e);
  const driver::run_detail::Seeding s = a.seeding(e.name(), seed, world);
  if (deterministic) {
    return json_object(
        driver::run_detail::evaluate(*a.agent_, e.env(), *a.evaluator_, a.groups_, episodes, s));
  }
  return json_object(a.evaluate_exploring(e.env(), episodes, s));
}

driver::run_detail::Json PythonAgent::evaluate_exploring(
    AnyEnvironment& env, std::int64_t count, const driver::run_detail::Seeding& seeding) {
  Rng rng(seeding.seed, driver::run_detail::evaluation_stream);
  driver::run_detail::EpisodeLog log(groups_);
  const auto actions = static_cast<std::uint64_t>(agent_->action_count());
  for (std::int64_t e = 0; e < count; ++e) {
    Observation obs = env.reset(seeding.evaluation(e));
    driver::run_detail::EpisodeReturns returns;
    std::int64_t length = 0;
    analyzer::PreviousObservation before(evaluator_->model());
    before.keep(obs);
    while (true) {
      const std::int32_t action = rng.uniform() < epsilon_
                                      ? static_cast<std::int32_t>(rng.below(actions))
                                      : agent_->greedy(obs, rng);
      const StepResult r = env.step(action);
      returns.spec += evaluator_->reward(r.observation, action, before.get());
      before.keep(r.observation);
      returns.environment += r.reward;
      ++length;
      obs = r.observation;
      if (r.terminated || r.truncated) {
        log.add(returns, length, r.terminated, obs);
        break;
      }
    }
  }
  driver::run_detail::Json out = log.stats(0, count);
  out.erase("first_episode");
  return out;
}

namespace {

// rewardc.train's per-episode records (one dict each: step, length, return, spec_return,
// terminated) from the lists, sharing their values. Built here: the same comprehension in
// Python took 70 ms of the vector path's 850 for the 120,000 episodes of 3M fruit steps.
py::list episode_records(const py::list& returns, const py::list& spec_returns,
                         const py::list& lengths, const py::list& terminated) {
  const py::str step_key("step"), length_key("length"), return_key("return"),
      spec_key("spec_return"), terminated_key("terminated");
  const auto count = static_cast<std::size_t>(py::len(lengths));
  py::list records(count);
  std::int64_t step = 0;
  // The C API's dict calls: pybind11's item assignment goes through the generic protocol.
  auto set = [](PyObject* dict, const py::str& key, PyObject* value) {
    if (value == nullptr || PyDict_SetItem(dict, key.ptr(), value) != 0) {
      throw py::error_already_set();
    }
  };
  for (std::size_t e = 0; e < count; ++e) {
    PyObject* const length = PyList_GET_ITEM(lengths.ptr(), e);
    step += PyLong_AsLongLong(length);
    auto record = py::reinterpret_steal<py::dict>(PyDict_New());
    if (!record) {
      throw py::error_already_set();
    }
    const auto at = py::reinterpret_steal<py::object>(PyLong_FromLongLong(step));
    set(record.ptr(), step_key, at.ptr());
    set(record.ptr(), length_key, length);
    set(record.ptr(), return_key, PyList_GET_ITEM(returns.ptr(), e));
    set(record.ptr(), spec_key, PyList_GET_ITEM(spec_returns.ptr(), e));
    set(record.ptr(), terminated_key, PyList_GET_ITEM(terminated.ptr(), e));
    records[e] = std::move(record);
  }
  return records;
}

}  // namespace

py::dict PythonAgent::training_result(const driver::run_detail::TrainingTail& tail,
                                      const driver::run_detail::EpisodeLog& history,
                                      std::uint64_t before) {
  if (tail.interrupted) {
    // The signal handler's exception (KeyboardInterrupt) is set; the agent keeps what it
    // learnt in the steps made.
    throw py::error_already_set();
  }
  py::dict out;
  out["steps"] = agent_->steps() - before;
  out["episodes"] = history.size();
  const py::list returns = py::cast(history.environment_returns());
  const py::list spec_returns = py::cast(history.spec_returns());
  const py::list lengths = py::cast(history.lengths());
  py::list terminated;
  for (std::uint8_t t : history.terminated()) {
    terminated.append(py::bool_(t != 0));
  }
  out["returns"] = returns;
  out["spec_returns"] = spec_returns;
  out["lengths"] = lengths;
  out["terminated"] = terminated;
  out["records"] = episode_records(returns, spec_returns, lengths, terminated);
  out["unfinished_steps"] = tail.unfinished_steps;
  return out;
}

}  // namespace rewardc::python
