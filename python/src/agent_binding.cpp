// bind_agent: rewardc.Agent (python_agent.hpp) as Python sees it, its methods' arguments and
// docstrings, and the seeding functions rewardc.train's Python loops share with it.
#include <string>
#include <vector>

#include <fmt/format.h>
#include <pybind11/stl.h>

#include "agent_lanes.hpp"
#include "driver/run_training.hpp"
#include "python_agent.hpp"
#include "vector_environment.hpp"

namespace rewardc::python {

void bind_agent(py::module_& m) {
  m.def(
      "_training_seed",
      [](std::uint64_t seed, std::uint64_t step, bool fixed) {
        return driver::run_detail::Seeding{fixed, seed}.training(step);
      },
      py::arg("seed"), py::arg("step"), py::arg("fixed"),
      "The reset seed of the training episode that begins at agent step `step`, as `rewardc "
      "run` draws it.");
  m.def("_lane_seed", &lane_seed, py::arg("seed"), py::arg("fixed"), py::arg("start_steps"),
        py::arg("lane"), py::arg("episode"),
        "The reset seed of lane `lane`'s episode number `episode` (from 0) in a lockstep "
        "training call (Agent._train_vector) that began at agent step `start_steps`: `seed` in a "
        "fixed world, else a SplitMix64 chain over the four.");
  py::class_<PythonAgent> agent_class(
      m, "Agent",
      "The dynamic modular agent of a spec: one tabular learner per module of "
      "the spec's decomposition, combined by an arbiter, stepped from Python "
      "(act, observe) or trained in C++ on a built-in Environment. It "
      "pickles and copies (spec text, settings, tables, streams). Used by "
      "one thread at a time: another thread's call raises RuntimeError.");
  agent_class
      .def(py::init([](py::handle spec, py::handle defines, py::object arbiter, py::object learner,
                       py::object alpha, py::object gamma, py::object epsilon, py::object seed,
                       py::object max_states, py::object approximate, py::object fit_weights,
                       py::object merge, py::object max_merged_states, py::object arbitration_stats,
                       py::object relevance, py::object loss_threshold,
                       py::object surprise_threshold, py::object warmup, py::object preactivate,
                       py::object relabel, py::object replay) {
             py::dict k;
             k["arbiter"] = arbiter.is_none() ? py::object(py::none())
                                              : py::object(py::str(arbiter.cast<std::string>()));
             k["learner"] = py::str(learner.cast<std::string>());
             k["alpha"] = alpha;
             k["gamma"] = gamma.cast<double>();
             k["epsilon"] = epsilon.cast<double>();
             k["seed"] = seed;
             k["max_states"] = max_states;
             k["approximate"] = approximate.cast<bool>();
             k["fit_weights"] = fit_weights.cast<std::vector<std::string>>();
             k["merge"] = py::str(merge.cast<std::string>());
             k["max_merged_states"] = max_merged_states;
             k["arbitration_stats"] = arbitration_stats.cast<bool>();
             auto optional_float = [](const py::object& v) {
               return v.is_none() ? py::object(py::none())
                                  : py::object(py::float_(v.cast<double>()));
             };
             k["relevance"] = optional_float(relevance);
             k["loss_threshold"] = optional_float(loss_threshold);
             k["surprise_threshold"] = optional_float(surprise_threshold);
             k["warmup"] = warmup.is_none() ? py::object(py::none())
                                            : py::object(py::int_(warmup.cast<std::int64_t>()));
             k["preactivate"] = preactivate.cast<bool>();
             k["relabel"] = relabel.cast<bool>();
             k["replay"] = replay;
             const driver::AgentSettings a = settings_from(k);
             k["replay"] = py::int_(a.replay);
             // Kept as plain values, so that the state pickles whatever the caller passed.
             k["alpha"] = py::isinstance<py::str>(alpha) ? py::object(alpha)
                                                         : py::object(py::float_(a.learner.alpha));
             k["seed"] = py::int_(a.seed);
             k["max_states"] = a.analysis.max_states ? py::object(py::int_(*a.analysis.max_states))
                                                     : py::object(py::none());
             k["max_merged_states"] = a.max_merged_states
                                          ? py::object(py::int_(*a.max_merged_states))
                                          : py::object(py::none());
             return std::make_unique<PythonAgent>(spec_source(spec), defines, a, k);
           }),
           py::arg("spec"), py::arg("defines") = py::none(), py::kw_only(),
           py::arg("arbiter") = py::none(), py::arg("learner") = "q",
           py::arg("alpha") = py::float_(0.1), py::arg("gamma") = 0.9, py::arg("epsilon") = 0.1,
           py::arg("seed") = 0, py::arg("max_states") = py::none(), py::arg("approximate") = false,
           py::arg("fit_weights") = std::vector<std::string>{}, py::arg("merge") = "off",
           py::arg("max_merged_states") = py::none(), py::arg("arbitration_stats") = false,
           py::arg("relevance") = py::none(), py::arg("loss_threshold") = py::none(),
           py::arg("surprise_threshold") = py::none(), py::arg("warmup") = py::none(),
           py::arg("preactivate") = false, py::arg("relabel") = false, py::arg("replay") = 0,
           "The dynamic agent of `spec` (a path, os.PathLike, or the spec's text), with `defines` "
           "(a dict of const overrides, {'N': 5}) and the settings of `rewardc run`: arbiter "
           "(None: the decomposition's recommendation), learner (q, sarsa, mean, global_greedy), "
           "alpha (a number in (0, 1] or '1/n'), gamma, epsilon, seed, max_states, approximate "
           "and fit_weights (the approximate decomposition), merge (off, auto, detected) and "
           "max_merged_states, arbitration_stats with relevance, loss_threshold, "
           "surprise_threshold and warmup, preactivate, relabel, replay (an int in 0 .. 100: "
           "passes over each episode's updates when it ends, as --replay). Raises "
           "rewardc.SpecError for a spec with errors (its warnings are rewardc.SpecWarning), "
           "ValueError or TypeError for a setting, naming it.")
      .def("begin_episode", &PythonAgent::begin_episode, py::arg("obs"),
           "Starts an episode in obs (lane 0), abandoning the one in progress; returns the action "
           "the agent takes there (exploring). Raises TypeError/ValueError for an observation "
           "that does not fit the spec, RuntimeError while another thread uses the agent.")
      .def("act", &PythonAgent::act, py::arg("obs") = py::none(),
           "The action the agent takes now. act() or act(obs) with a single observation (lane "
           "0): an int; obs begins an episode when none is in progress, else it must be the "
           "observation the agent is in. act(obs) with a 2-D array of K rows: a numpy int32 "
           "array of K actions, row k for lane k (a lane not in an episode begins one in its "
           "row, a lane in one must be given its current observation); every row is checked "
           "before any lane changes. Raises TypeError (dtype, type), ValueError (shape, a value "
           "outside its slot's domain, naming the row), RuntimeError (no episode, another "
           "thread).")
      .def("observe", &PythonAgent::observe, py::arg("next_obs"), py::arg("terminated") = false,
           py::arg("truncated") = false,
           "Learns from the transition of the action act() returned to next_obs; returns the "
           "next action, or None when the episode ended (terminated or truncated; a truncated "
           "episode bootstraps). With a 2-D next_obs of K rows: K transitions, lane k's to row "
           "k, terminated and truncated each a bool or K bools; returns a numpy int32 array of "
           "the K next actions, -1 where the lane's episode ended. Every argument is checked "
           "before any lane changes.")
      .def("observe", &PythonAgent::observe_transition, py::arg("obs"), py::arg("action"),
           py::arg("next_obs"), py::arg("terminated"), py::arg("truncated") = false,
           "Learns from (obs, action, next_obs): obs is where the agent is (or begins the "
           "episode), action the one taken (Sarsa bootstraps on it); returns the next action, or "
           "None when the episode ended. With 2-D obs and next_obs of K rows and K actions: K "
           "transitions, one per lane, returning a numpy int32 array of the K next actions (-1 "
           "where the lane's episode ended); every argument is checked before any lane "
           "changes.")
      .def("_observe_scored", &PythonAgent::observe_scored, py::arg("next_obs"),
           py::arg("terminated") = false, py::arg("truncated") = false,
           "observe(next_obs, terminated, truncated) on lane 0, returning (next action or None, "
           "the spec's reward of the transition): what rewardc.train's Python loop sums.")
      .def("end_episode", &PythonAgent::end_episode,
           "Abandons every lane's episode in progress; the next act(obs) begins one. Raises "
           "RuntimeError when another thread's episodes are in progress.")
      .def("check_observation", &PythonAgent::check_observation, py::arg("obs"),
           "obs as the agent reads it (a numpy int32 array), or the error act(obs) would raise.")
      .def("greedy", &PythonAgent::greedy, py::arg("obs"),
           "The arbiter's greedy action in obs, learning nothing: an int for one observation, a "
           "numpy int32 array for a 2-D array of K rows (in row order). Ties are broken by a "
           "stream of its own (restart_ties restarts it), so that it never changes training.")
      .def("restart_ties", &PythonAgent::restart_ties, py::arg("seed") = py::none(),
           "Restarts greedy()'s tie-breaking stream from `seed` (None: the agent's seed), as "
           "each evaluation does, so that the same greedy calls give the same actions.")
      .def("q_values", &PythonAgent::q_values, py::arg("obs"),
           "Every module's Q-values in obs: a float32 array of shape (modules, actions), or "
           "(K, modules, actions) for a 2-D array of K observations.")
      .def("spec_reward", &PythonAgent::spec_reward, py::arg("obs"), py::arg("action"),
           py::arg("previous") = py::none(),
           "The spec's reward on arriving in obs by action from `previous` (which prev and "
           "became read; by default obs itself, as on an episode's first step), what the "
           "modules learn from.")
      .def("save", &PythonAgent::save, py::arg("path"),
           "Writes a checkpoint to path (str or os.PathLike), the format `rewardc run --save` "
           "writes, with how the agent was trained; raises rewardc.CheckpointError when it "
           "cannot.")
      .def("load", &PythonAgent::load, py::arg("path"),
           "Reads a checkpoint of this spec (`rewardc run --save`, or save()) into the agent, "
           "abandoning every lane's episode; a rewardc.CheckpointWarning for each setting it "
           "was trained otherwise with, rewardc.CheckpointError for another spec's or a "
           "damaged file (the agent unchanged).")
      .def("evaluate", &PythonAgent::evaluate, py::arg("env"), py::arg("episodes") = 10,
           py::kw_only(), py::arg("seed") = py::none(), py::arg("world") = py::none(),
           py::arg("deterministic") = true, py::arg("observation") = py::none(),
           py::arg("action") = py::none(),
           "Runs `episodes` episodes learning nothing and returns their statistics (a dict: "
           "mean spec and environment return, mean length, terminated rate, goals reached). "
           "deterministic=True: greedy actions, ties broken by a stream restarted from the "
           "evaluation seed every call, so that two calls agree; False: epsilon-greedy with the "
           "agent's epsilon, drawn from a stream of that seed (reproducible too). On a built-in "
           "Environment it runs in C++, as `rewardc run`'s summary evaluates; any other "
           "Gymnasium-style environment, or an observation or action mapping (as train's), goes "
           "through "
           "rewardc._training._evaluate_python. seed defaults to the agent's, world to the "
           "environment's default (\"fixed\" or \"random\").")
      .def("_train_builtin", &PythonAgent::train_builtin, py::arg("env"), py::arg("steps"),
           py::arg("seed"), py::arg("world"), py::arg("progress"),
           "rewardc.train's C++ loop on a built-in Environment, the GIL released.")
      .def("_train_lanes", &PythonAgent::train_lanes_list, py::arg("envs"), py::arg("steps"),
           py::arg("seed") = py::none(), py::arg("world") = py::none(), py::arg("progress") = false,
           "The lockstep C++ training over lanes 0 .. K-1 on a list of K built-in Environments "
           "of one kind (what _train_vector runs on a VectorEnvironment): `steps` transitions in "
           "all, a round of one step per lane at a time, each lane's episodes reset with "
           "_lane_seed; returns the dict _train_builtin returns, episodes in the order they "
           "finish.")
      .def(
          "_train_vector",
          [](PythonAgent& a, PythonVectorEnvironment& venv, std::int64_t steps, py::handle seed,
             py::handle world, bool progress) {
            std::vector<AnyEnvironment*> envs;
            for (std::size_t k = 0; k < venv.size(); ++k) {
              envs.push_back(&venv.env(k));
            }
            return a.train_lanes_on(envs, venv.name(), steps, seed, world, progress);
          },
          py::arg("venv"), py::arg("steps"), py::arg("seed") = py::none(),
          py::arg("world") = py::none(), py::arg("progress") = false,
          "The lockstep C++ training of lanes 0 .. K-1 on a built-in VectorEnvironment's K "
          "environments, the GIL released: `steps` transitions in all, as _train_lanes takes "
          "them; returns the dict _train_builtin returns. The environments are left where the "
          "training left them: reset the VectorEnvironment before stepping it yourself.")
      .def(py::pickle([](PythonAgent& a) { return a.state(); },
                      [](const py::tuple& state) { return PythonAgent::from_state(state); }),
           "Pickling's rebuild from __getstate__'s state: the spec built from its text with the "
           "same defines and settings, then the state's tables, steps, merged modules and "
           "streams. Raises ValueError for a state of another layout, rewardc.CheckpointError "
           "for damaged or another spec's tables.")
      .def(
          "__copy__", [](PythonAgent& a) { return PythonAgent::from_state(a.state()); },
          "An equal, independent agent (as pickling gives): no episode in progress.")
      .def(
          "__deepcopy__",
          [](PythonAgent& a, py::handle) { return PythonAgent::from_state(a.state()); },
          py::arg("memo"),
          "An equal, independent agent (as pickling gives): no episode in progress.")
      .def_property_readonly("steps", &PythonAgent::steps,
                             "Transitions observed so far (a loaded checkpoint's included): the t "
                             "of the exploration schedule.")
      .def_property_readonly("seed", &PythonAgent::seed,
                             "The agent's seed: its exploration stream's, and the default seed of "
                             "train and evaluate.")
      .def_property_readonly("in_episode", &PythonAgent::in_episode,
                             "Whether lane 0 (single observations) has an episode in progress.")
      .def_property_readonly("lanes", &PythonAgent::lanes,
                             "How many lanes (independent episodes) the agent has now: 1, or the "
                             "most rows a batch call has given it.")
      .def_property_readonly(
          "epsilon", [](const PythonAgent& a) { return a.epsilon(); },
          "The exploration rate: the probability of a uniformly random action.")
      .def_property_readonly(
          "gamma", [](const PythonAgent& a) { return a.config().learner.gamma; },
          "The discount factor the modules learn with.")
      .def_property_readonly(
          "alpha",
          [](const PythonAgent& a) -> py::object {
            if (a.config().learner.step_size == StepSizeKind::constant) {
              return py::float_(a.config().learner.alpha);
            }
            return py::str("1/n");
          },
          "The step size: a float, or '1/n' for 1 / visits.")
      .def_property_readonly(
          "reads_previous", [](const PythonAgent& a) { return a.reads_previous(); },
          "Whether the spec's reward reads the observation before a transition (prev, "
          "became): spec_reward then needs it.")
      .def_property_readonly("task", &PythonAgent::task, "The spec's task name.")
      .def_property_readonly("modules", &PythonAgent::module_names,
                             "The modules' names, in the order of q_values' rows.")
      .def_property_readonly("slots", &PythonAgent::slot_names,
                             "The observation's slots by name, in the order an observation "
                             "gives them.")
      .def_property_readonly("actions", &PythonAgent::action_name_list,
                             "The actions' names, by index.")
      .def_property_readonly("table_entries", &PythonAgent::table_entries,
                             "The Q-values the modules' tables hold in all.")
      .def_property_readonly(
          "arbiter",
          [](const PythonAgent& a) { return std::string(arbiter_name(a.config().arbiter)); },
          "The arbiter's name (greatest_mass, nearest_neighbor, min_worst_loss).")
      .def_property_readonly(
          "learner",
          [](const PythonAgent& a) { return std::string(learner_name(a.config().learner.kind)); },
          "The learner's name (q, sarsa, mean, global_greedy).")
      .def_property_readonly(
          "relabel", [](const PythonAgent& a) { return a.config().relabel; },
          "Whether the agent also learns from each transition relabelled.")
      .def_property_readonly(
          "replay", [](const PythonAgent& a) { return a.config().replay; },
          "How many times the agent learns each episode's updates again when it ends (0: "
          "never).")
      .def_property_readonly("merged_modules", &PythonAgent::merged_modules,
                             "The merged modules in creation order, each a dict: modules (the "
                             "pair's names), created_step, trigger, active_states.")
      .def("report", &PythonAgent::report,
           "The decomposition the agent is built on, as rewardc.analyze returns it.")
      .def(
          "__repr__",
          [](PythonAgent& a) {
            return fmt::format("<rewardc.Agent {}: {} modules, {}, {}>", a.task(),
                               a.module_names().size(), arbiter_name(a.config().arbiter),
                               learner_name(a.config().learner.kind));
          },
          "The task, the module count, the arbiter and the learner.");
  // py::pickle gives __getstate__ no docstring: the same function again, with one.
  agent_class.attr("__getstate__") = py::cpp_function(
      [](PythonAgent& a) { return a.state(); }, py::is_method(agent_class),
      py::name("__getstate__"),
      "The agent's state for pickling: (version, spec text, source name, defines, settings, its "
      "checkpoint's bytes, the tie stream's state), copies the agent does not share. The copy is "
      "an equal, independent agent with no episode in progress.");
}

}  // namespace rewardc::python
