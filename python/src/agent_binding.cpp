// rewardc.Agent: the dynamic agent of `rewardc run` (the same driver code builds it), stepped
// from Python or trained in C++ on a built-in environment.
#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/report/report.hpp"
#include "command_line/command_line.hpp"
#include "driver/agent_settings.hpp"
#include "driver/output_file.hpp"
#include "driver/run_agent.hpp"
#include "driver/run_preactivation.hpp"
#include "driver/run_progress.hpp"
#include "driver/run_training.hpp"
#include "python_environment.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/environments.hpp"

namespace rewardc::python {

namespace {

using driver::run_detail::Agent;

constexpr driver::run_detail::ApproximateSpelling python_approximate{"with approximate=True",
                                                                     "with approximate=False"};

// The keyword arguments that are not plain values, as the settings hold them.
void set_step_size(py::handle alpha, LearnerConfig& learner) {
  if (py::isinstance<py::str>(alpha)) {
    const auto text = alpha.cast<std::string>();
    if (!driver::parse_step_size(text, learner)) {
      throw py::value_error(
          fmt::format("alpha {}: expected {}", text, driver::expected_range(Setting::alpha)));
    }
  } else if (!py::isinstance<py::bool_>(alpha) &&
             (py::isinstance<py::float_>(alpha) || py::isinstance<py::int_>(alpha))) {
    learner.step_size = StepSizeKind::constant;
    learner.alpha = alpha.cast<double>();
  } else {
    throw py::type_error("alpha: expected a number in (0, 1] or '1/n'");
  }
}

driver::MergeMode merge_argument(const std::string& merge) {
  const auto& names = driver::merge_mode_names;
  const auto at = std::find(names.begin(), names.end(), merge);
  if (at == names.end()) {
    throw py::value_error(command_line::unknown_choice("merge", merge, names));
  }
  return driver::MergeMode(at - names.begin());
}

std::string path_argument(py::handle path) {
  const py::object os = py::module_::import("os");
  if (!py::isinstance<py::str>(path) && !py::isinstance(path, os.attr("PathLike"))) {
    throw py::type_error("path: expected a str or an os.PathLike");
  }
  return py::str(os.attr("fspath")(path));
}

py::object json_object(const driver::run_detail::Json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

class PythonAgent {
 public:
  PythonAgent(py::handle spec, py::handle defines, const driver::AgentSettings& settings) {
    raise_if_refused(driver::check_settings(settings), settings);
    analyzed_ = std::make_unique<driver::Analyzed>(analyze(spec, defines, settings.analysis));
    const analyzer::Model& model = analyzed_->agent_model();
    const analyzer::Decomposition& decomposition = analyzed_->decomposition;
    raise_if_refused(driver::check_settings(settings, decomposition), settings);
    config_ = driver::agent_config(settings, decomposition.recommended);
    seed_ = settings.seed;
    try {
      agent_.emplace(analyzer::DynamicModules(model, decomposition),
                     analyzer::observation_layout(model), config_);
    } catch (const std::invalid_argument& e) {
      // The settings were checked: what the agent refuses is the spec's.
      throw py::value_error(fmt::format("{}: {}", analyzed_->spec.source.name(), e.what()));
    }
    fingerprint_ = analyzer::fingerprint(model, decomposition);
    training_ = driver::run_detail::training_record(config_, *analyzed_);
    evaluator_.emplace(model);
    layout_ = agent_->layout();
    if (settings.preactivate) {
      try {
        driver::run_detail::preactivate_agent(*agent_, decomposition);
      } catch (const std::invalid_argument& e) {
        throw py::value_error(fmt::format("preactivate: {}", e.what()));
      }
    }
    groups_ = driver::run_detail::achievement_groups(*agent_, decomposition);
    tie_breaker_.emplace(seed_, driver::run_detail::evaluation_stream);
  }

  std::int32_t begin_episode(py::handle obs) {
    read_observation(obs, layout_, scratch_, "obs");
    return begin();
  }

  std::int32_t act(py::handle obs) {
    if (obs.is_none()) {
      if (!in_episode_) {
        throw std::logic_error(
            "act(): no episode in progress; start one with act(obs) or begin_episode(obs)");
      }
      return agent_->act();
    }
    read_observation(obs, layout_, scratch_, "obs");
    if (!in_episode_) {
      return begin();
    }
    if (scratch_ != current_) {
      throw py::value_error(
          "act(obs): obs is not the observation the agent is in (the last next_obs it "
          "observed); to start a new episode there, call begin_episode(obs)");
    }
    return agent_->act();
  }

  py::object observe(py::handle next, bool terminated, bool truncated) {
    if (!in_episode_) {
      throw std::logic_error(
          "observe(): no episode in progress; start one with act(obs) or begin_episode(obs)");
    }
    read_observation(next, layout_, scratch_, "next_obs");
    return learn(terminated, truncated);
  }

  // The transition form: (obs, action, next_obs). obs must be where the agent is (or begins
  // the episode); an action other than the agent's own is taken as given (Sarsa bootstraps on
  // it), as ModularAgent::override_action does.
  py::object observe_transition(py::handle obs, py::handle action, py::handle next, bool terminated,
                                bool truncated) {
    read_observation(obs, layout_, scratch_, "obs");
    if (!in_episode_) {
      begin();
    } else if (scratch_ != current_) {
      throw py::value_error(
          "observe(obs, action, next_obs, ...): obs is not the observation the agent is in "
          "(the previous step's next_obs); to start a new episode there, call "
          "begin_episode(obs)");
    }
    const std::int32_t a = action_argument(action, agent_->action_count(), action_names());
    if (a != agent_->act()) {
      agent_->override_action(a);
    }
    read_observation(next, layout_, scratch_, "next_obs");
    return learn(terminated, truncated);
  }

  void end_episode() { in_episode_ = false; }

  py::object check_observation(py::handle obs) {
    read_observation(obs, layout_, scratch_, "obs");
    return observation_array(scratch_);
  }

  std::int32_t greedy(py::handle obs) {
    read_observation(obs, layout_, scratch_, "obs");
    return agent_->greedy(scratch_, *tie_breaker_);
  }

  py::array_t<float> q_values(py::handle obs) {
    read_observation(obs, layout_, scratch_, "obs");
    const auto modules = static_cast<py::ssize_t>(agent_->module_count());
    const py::ssize_t actions = agent_->action_count();
    py::array_t<float> out({modules, actions});
    float* data = out.mutable_data();
    for (py::ssize_t k = 0; k < modules; ++k) {
      const std::span<const float> row =
          agent_->module_q_values(static_cast<std::size_t>(k), scratch_);
      std::memcpy(data + k * actions, row.data(), row.size() * sizeof(float));
    }
    return out;
  }

  bool reads_previous() const { return evaluator_->model().reads_previous; }

  double spec_reward(py::handle obs, py::handle action, py::handle previous) {
    read_observation(obs, layout_, scratch_, "obs");
    std::vector<std::int32_t> before;
    if (!previous.is_none()) {
      read_observation(previous, layout_, before, "previous");
    }
    return evaluator_->reward(
               scratch_, action_argument(action, agent_->action_count(), action_names()), before) +
           0.0;
  }

  void save(py::handle path) {
    const std::string file = path_argument(path);
    if (analyzed_->spec.source.name() != "<string>") {
      try {
        driver::check_output_is_not_input(file, {analyzed_->spec.source.name()}, "path");
      } catch (const command_line::UsageError& e) {
        throw py::value_error(e.message);
      }
    }
    try {
      save_checkpoint(*agent_, file, fingerprint_, training_);
    } catch (const CheckpointError& e) {
      raise_error("CheckpointError", e.what());
    }
  }

  // The training warnings come before the tables: with warnings turned into errors, a
  // checkpoint trained otherwise is refused and the agent keeps its own.
  void load(py::handle path) {
    const std::string file = path_argument(path);
    try {
      const CheckpointInfo info = read_checkpoint_info(file);
      // Another spec's checkpoint is refused below; its settings do not matter.
      if (info.fingerprint == fingerprint_) {
        for (const std::string& w : driver::run_detail::training_warnings(
                 file, info, training_, "this agent", python_approximate)) {
          warn("CheckpointWarning", w);
        }
      }
    } catch (const CheckpointError&) {
      // The load's own checks say what is wrong with the file.
    }
    const driver::run_detail::LoadOutcome outcome =
        driver::run_detail::load_checkpoint_into(*agent_, file, *analyzed_, python_approximate);
    if (!outcome.info) {
      raise_error("CheckpointError", outcome.error);
    }
    in_episode_ = false;
  }

  // Checks that the environment feeds this agent: the same slots and the same actions.
  void check_environment(PythonEnvironment& env) {
    if (auto why = layout_mismatch(layout_, env.env().layout())) {
      throw py::value_error(
          fmt::format("environment '{}' does not match the agent's spec: {}", env.name(), *why));
    }
    if (auto why = driver::run_detail::action_mismatch(analyzed_->agent_model(), env.env())) {
      throw py::value_error(
          fmt::format("environment '{}' does not match the agent's spec: {}", env.name(), *why));
    }
  }

  driver::run_detail::Seeding seeding(PythonEnvironment& env, py::handle seed, py::handle world) {
    driver::run_detail::Seeding s;
    s.seed = seed.is_none() ? seed_ : seed_argument(seed);
    if (world.is_none()) {
      s.fixed_world = fixed_world_by_default(env.name());  // as `rewardc run` chooses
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

  // `steps` steps of a built-in environment in C++, exactly as `rewardc run` trains.
  py::dict train_builtin(PythonEnvironment& env, std::int64_t steps, py::handle seed,
                         py::handle world, bool progress) {
    if (steps < 0) {
      throw py::value_error(fmt::format("steps {}: expected 0 or more", steps));
    }
    check_environment(env);
    const driver::run_detail::Seeding s = seeding(env, seed, world);
    driver::run_detail::EpisodeLog history(groups_);
    const std::uint64_t before = agent_->steps();
    driver::run_detail::TrainingTail tail;
    {
      // Other Python threads run meanwhile; this loop touches no Python object but for the
      // signal check, which takes the lock back for the moment it needs.
      const py::gil_scoped_release unlocked;
      driver::run_detail::Progress bar(progress, "rewardc.train");
      tail =
          driver::run_detail::train(*agent_, env.env(), *evaluator_, s, steps, history, &bar, [] {
            const py::gil_scoped_acquire locked;
            return PyErr_CheckSignals() != 0;
          });
    }
    in_episode_ = false;  // the unfinished episode is abandoned, as `rewardc run` does
    if (tail.interrupted) {
      // The signal handler's exception (KeyboardInterrupt) is set; the agent keeps what it
      // learnt in the steps made.
      throw py::error_already_set();
    }
    const std::int64_t unfinished = tail.unfinished_steps;
    py::dict out;
    out["steps"] = agent_->steps() - before;
    out["episodes"] = history.size();
    out["returns"] = history.environment_returns();
    out["spec_returns"] = history.spec_returns();
    out["lengths"] = history.lengths();
    py::list terminated;
    for (std::uint8_t t : history.terminated()) {
      terminated.append(py::bool_(t != 0));
    }
    out["terminated"] = terminated;
    out["unfinished_steps"] = unfinished;
    return out;
  }

  py::object evaluate(PythonEnvironment& env, std::int64_t episodes, py::handle seed,
                      py::handle world) {
    if (episodes < 1) {
      throw py::value_error(fmt::format("episodes {}: expected at least 1", episodes));
    }
    check_environment(env);
    return json_object(driver::run_detail::evaluate(*agent_, env.env(), *evaluator_, groups_,
                                                    episodes, seeding(env, seed, world)));
  }

  std::vector<std::string> module_names() {
    std::vector<std::string> names;
    for (std::size_t k = 0; k < agent_->module_count(); ++k) {
      const ModuleRef& ref = agent_->module(k);
      const auto index = agent_->modules().module_index(ref.group, ref.member);
      names.push_back(analyzed_->decomposition.modules[static_cast<std::size_t>(index)].name);
    }
    return names;
  }

  std::vector<std::string> slot_names() const {
    std::vector<std::string> names;
    for (const SensorLayout& s : layout_) {
      names.push_back(s.name);
    }
    return names;
  }

  std::vector<std::string> action_name_list() const {
    std::vector<std::string> names;
    for (const analyzer::Action& a : analyzed_->agent_model().actions) {
      names.push_back(a.name);
    }
    return names;
  }

  py::object report() const {
    return py::module_::import("json").attr("loads")(analyzer::report_json(
        analyzed_->agent_model(), analyzed_->decomposition, analyzed_->spec.source));
  }

  py::list merged_modules() {
    const std::vector<std::string> names = module_names();
    py::list list;
    for (const MergedModule& m : agent_->merged_modules()) {
      py::dict e;
      e["modules"] = py::make_tuple(names.at(m.first), names.at(m.second));
      e["created_step"] = m.created_step;
      e["trigger"] = std::string(merge_trigger_name(m.trigger));
      e["active_states"] = m.marks;
      list.append(e);
    }
    return list;
  }

  std::uint64_t steps() const { return agent_->steps(); }
  std::uint64_t seed() const { return seed_; }
  bool in_episode() const { return in_episode_; }
  const AgentConfig& config() const { return config_; }
  std::string task() const { return analyzed_->agent_model().task; }
  std::uint64_t table_entries() const {
    std::uint64_t entries = 0;
    for (const QTable& t : agent_->tables()) {
      entries += static_cast<std::uint64_t>(t.rows()) * static_cast<std::uint64_t>(t.actions());
    }
    return entries;
  }

 private:
  std::int32_t begin() {
    const std::int32_t a = agent_->begin_episode(scratch_);
    current_ = scratch_;
    in_episode_ = true;
    return a;
  }

  py::object learn(bool terminated, bool truncated) {
    // A truncated episode is observed as not terminated: it bootstraps, as in `rewardc run`.
    const std::int32_t next = agent_->observe(scratch_, terminated);
    if (terminated || truncated) {
      in_episode_ = false;
      return py::none();
    }
    current_.swap(scratch_);
    return py::int_(next);
  }

  std::span<const std::string_view> action_names() {
    if (action_views_.empty()) {
      for (const analyzer::Action& a : analyzed_->agent_model().actions) {
        action_views_.emplace_back(a.name);
      }
    }
    return action_views_;
  }

  std::unique_ptr<driver::Analyzed> analyzed_;
  AgentConfig config_;
  std::optional<Agent> agent_;
  std::optional<analyzer::Evaluator> evaluator_;
  std::optional<Rng> tie_breaker_;
  ObservationLayout layout_;
  std::vector<driver::run_detail::AchievementGroup> groups_;
  std::uint64_t fingerprint_ = 0;
  TrainingRecord training_;
  std::uint64_t seed_ = 0;
  std::vector<std::int32_t> current_;
  std::vector<std::int32_t> scratch_;
  std::vector<std::string_view> action_views_;
  bool in_episode_ = false;
};

}  // namespace

void bind_agent(py::module_& m) {
  m.def(
      "_training_seed",
      [](std::uint64_t seed, std::uint64_t step, bool fixed) {
        return driver::run_detail::Seeding{fixed, seed}.training(step);
      },
      "The reset seed of the training episode that begins at agent step `step`, as `rewardc "
      "run` draws it.");
  py::class_<PythonAgent>(m, "Agent", "The dynamic modular agent of a spec (docs/python.md)")
      .def(py::init([](py::handle spec, py::handle defines, std::optional<std::string> arbiter,
                       std::string learner, py::object alpha, double gamma, double epsilon,
                       py::object seed, py::object max_states, bool approximate,
                       std::vector<std::string> fit_weights, std::string merge,
                       py::object max_merged_states, bool arbitration_stats,
                       std::optional<double> relevance, std::optional<double> loss_threshold,
                       std::optional<double> surprise_threshold, std::optional<std::int64_t> warmup,
                       bool preactivate, bool relabel) {
             driver::AgentSettings a;
             if (arbiter) {
               a.arbiter = arbiter_argument(*arbiter);
             }
             a.learner.kind = learner_argument(learner);
             set_step_size(alpha, a.learner);
             a.learner.gamma = gamma;
             a.epsilon = epsilon;
             a.seed = seed_argument(seed);
             a.analysis.max_states = optional_unsigned_argument(max_states, "max_states");
             a.analysis.approximate = approximate;
             a.analysis.fit_weights = std::move(fit_weights);
             a.merge = merge_argument(merge);
             a.max_merged_states =
                 optional_unsigned_argument(max_merged_states, "max_merged_states");
             a.arbitration_stats = arbitration_stats;
             a.relevance = relevance;
             a.loss_threshold = loss_threshold;
             a.surprise_threshold = surprise_threshold;
             if (warmup) {
               if (*warmup < 0) {
                 throw py::value_error(fmt::format("warmup {}: expected 0 or more steps", *warmup));
               }
               a.warmup = static_cast<std::uint64_t>(*warmup);
             }
             a.preactivate = preactivate;
             a.relabel = relabel;
             return std::make_unique<PythonAgent>(spec, defines, a);
           }),
           py::arg("spec"), py::arg("defines") = py::none(), py::kw_only(),
           py::arg("arbiter") = py::none(), py::arg("learner") = "q",
           py::arg("alpha") = py::float_(0.1), py::arg("gamma") = 0.9, py::arg("epsilon") = 0.1,
           py::arg("seed") = 0, py::arg("max_states") = py::none(), py::arg("approximate") = false,
           py::arg("fit_weights") = std::vector<std::string>{}, py::arg("merge") = "off",
           py::arg("max_merged_states") = py::none(), py::arg("arbitration_stats") = false,
           py::arg("relevance") = py::none(), py::arg("loss_threshold") = py::none(),
           py::arg("surprise_threshold") = py::none(), py::arg("warmup") = py::none(),
           py::arg("preactivate") = false, py::arg("relabel") = false)
      .def("begin_episode", &PythonAgent::begin_episode, py::arg("obs"),
           "Starts an episode in obs; returns the action the agent takes there.")
      .def("act", &PythonAgent::act, py::arg("obs") = py::none(),
           "The action the agent takes in the current observation; act(obs) begins an episode "
           "in obs when none is in progress.")
      .def("observe", &PythonAgent::observe, py::arg("next_obs"), py::arg("terminated") = false,
           py::arg("truncated") = false,
           "Learns from the transition of the action act() returned to next_obs; returns the "
           "next action, or None when the episode ended.")
      .def("observe", &PythonAgent::observe_transition, py::arg("obs"), py::arg("action"),
           py::arg("next_obs"), py::arg("terminated"), py::arg("truncated") = false,
           "Learns from (obs, action, next_obs): obs is where the agent is, action the one "
           "taken; returns the next action, or None when the episode ended.")
      .def("end_episode", &PythonAgent::end_episode,
           "Abandons the episode in progress; the next act(obs) begins one.")
      .def("check_observation", &PythonAgent::check_observation, py::arg("obs"),
           "obs as the agent reads it (a numpy int32 array), or the error act(obs) would raise.")
      .def("greedy", &PythonAgent::greedy, py::arg("obs"),
           "The arbiter's greedy action in obs; ties broken by a stream of its own, so that it "
           "never changes training.")
      .def("q_values", &PythonAgent::q_values, py::arg("obs"),
           "Every module's Q-values in obs: a float32 array of shape (modules, actions).")
      .def("spec_reward", &PythonAgent::spec_reward, py::arg("obs"), py::arg("action"),
           py::arg("previous") = py::none(),
           "The spec's reward on arriving in obs by action from `previous` (which prev and "
           "became read; by default obs itself, as on an episode's first step), what the "
           "modules learn from.")
      .def("save", &PythonAgent::save, py::arg("path"),
           "Writes a checkpoint, the format `rewardc run --save` writes, with how the agent "
           "was trained.")
      .def("load", &PythonAgent::load, py::arg("path"),
           "Reads a checkpoint of this spec (`rewardc run --save`, or save()); a "
           "rewardc.CheckpointWarning for each setting it was trained otherwise with.")
      .def("evaluate", &PythonAgent::evaluate, py::arg("env"), py::arg("episodes") = 10,
           py::kw_only(), py::arg("seed") = py::none(), py::arg("world") = py::none(),
           "Greedy episodes on a built-in environment, learning nothing: the evaluation of "
           "`rewardc run`'s summary.")
      .def("_train_builtin", &PythonAgent::train_builtin, py::arg("env"), py::arg("steps"),
           py::arg("seed"), py::arg("world"), py::arg("progress"))
      .def_property_readonly("steps", &PythonAgent::steps)
      .def_property_readonly("seed", &PythonAgent::seed)
      .def_property_readonly("in_episode", &PythonAgent::in_episode)
      .def_property_readonly(
          "reads_previous", [](const PythonAgent& a) { return a.reads_previous(); },
          "Whether the spec's reward reads the observation before a transition (prev, "
          "became): spec_reward then needs it.")
      .def_property_readonly("task", &PythonAgent::task)
      .def_property_readonly("modules", &PythonAgent::module_names)
      .def_property_readonly("slots", &PythonAgent::slot_names)
      .def_property_readonly("actions", &PythonAgent::action_name_list)
      .def_property_readonly("table_entries", &PythonAgent::table_entries)
      .def_property_readonly(
          "arbiter",
          [](const PythonAgent& a) { return std::string(arbiter_name(a.config().arbiter)); })
      .def_property_readonly(
          "learner",
          [](const PythonAgent& a) { return std::string(learner_name(a.config().learner.kind)); })
      .def_property_readonly("relabel", [](const PythonAgent& a) { return a.config().relabel; })
      .def_property_readonly("merged_modules", &PythonAgent::merged_modules)
      .def("report", &PythonAgent::report,
           "The decomposition the agent is built on, as rewardc.analyze returns it.")
      .def("__repr__", [](PythonAgent& a) {
        return fmt::format("<rewardc.Agent {}: {} modules, {}, {}>", a.task(),
                           a.module_names().size(), arbiter_name(a.config().arbiter),
                           learner_name(a.config().learner.kind));
      });
}

}  // namespace rewardc::python
