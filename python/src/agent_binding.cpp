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

#include "agent_batch.hpp"
#include "agent_lanes.hpp"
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
#include "vector_environment.hpp"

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

// The front end and the decomposition of a spec's source (as analyze() of a spec argument), for
// an agent rebuilt from its pickled text.
driver::Analyzed analyze_source(grammar::SourceFile source, py::handle defines,
                                const driver::AnalysisOptions& options) {
  const std::vector<analyzer::ConstOverride> overrides = const_overrides(defines);
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Model> model = driver::front_end(source, overrides, diagnostics);
  if (!model) {
    raise_spec_error(source, diagnostics);
  }
  warn_about(source, diagnostics);
  if (options.max_states &&
      (*options.max_states == 0 || (*options.max_states & (*options.max_states - 1)) != 0)) {
    throw py::value_error(
        fmt::format("max_states {}: expected a power of two, at least 1", *options.max_states));
  }
  const grammar::SourceFile kept = source;
  grammar::Diagnostics analysis;
  std::optional<driver::Analyzed> analyzed;
  try {
    analyzed = driver::analyze_loaded(driver::LoadedSpec{std::move(source), std::move(*model)},
                                      options, analysis);
  } catch (const driver::UsageError& e) {
    throw py::value_error(python_message(e.message));
  }
  if (!analyzed) {
    raise_spec_error(kept, analysis);
  }
  warn_about(kept, analysis);
  return std::move(*analyzed);
}

// defines as the spec reads them: each const's number or numbers (floats), so that what an
// agent keeps of them always pickles, whatever number-like objects the caller passed.
py::object normalized_defines(py::handle defines) {
  if (defines.is_none()) {
    return py::none();
  }
  py::dict out;
  for (const analyzer::ConstOverride& o : const_overrides(defines)) {
    if (o.is_array) {
      py::list values;
      for (double v : o.values) {
        values.append(v);
      }
      out[py::str(o.name)] = values;
    } else {
      out[py::str(o.name)] = o.value;
    }
  }
  return out;
}

// A thread's name for an error message, from threading's table of running threads.
std::string thread_name(unsigned long ident) {
  try {
    const py::object threading = py::module_::import("threading");
    for (py::handle t : threading.attr("enumerate")()) {
      const py::object id = t.attr("ident");
      if (!id.is_none() && id.cast<unsigned long>() == ident) {
        return py::str(t.attr("name"));
      }
    }
  } catch (const py::error_already_set&) {
    // The message names the thread by its id then.
  }
  return fmt::format("thread id {}", ident);
}

// The pickled state's version, so that a state of another layout is refused in words.
constexpr int pickle_version = 1;

class PythonAgent {
 public:
  PythonAgent(grammar::SourceFile source, py::handle defines, const driver::AgentSettings& settings,
              py::dict settings_kwargs)
      : defines_(normalized_defines(defines)), kwargs_(std::move(settings_kwargs)) {
    raise_if_refused(driver::check_settings(settings), settings);
    analyzed_ = std::make_unique<driver::Analyzed>(
        analyze_source(std::move(source), defines, settings.analysis));
    epsilon_ = settings.epsilon;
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

  // ---- Threads: one user at a time -----------------------------------------------------

  // Refuses a call while another call that released the GIL runs (training, a batch).
  void check_free(const char* call) const {
    if (busy_) [[unlikely]] {
      throw std::runtime_error(fmt::format(
          "{}: this rewardc.Agent is in use by thread '{}' ({}); an Agent is used by one thread "
          "at a time",
          call, thread_name(busy_thread_), busy_call_));
    }
  }
  // The same, and refuses a call that touches the episodes while another thread's are in
  // progress: interleaved, two threads' episodes would learn from each other's transitions.
  void check_episodes(const char* call) const {
    check_free(call);
    if (owner_ != PyThread_get_thread_ident() && any_in_episode()) [[unlikely]] {
      throw std::runtime_error(fmt::format(
          "{}: thread '{}' has episodes of this rewardc.Agent in progress; an Agent is used by "
          "one thread at a time (that thread ends them with end_episode())",
          call, thread_name(owner_)));
    }
  }
  // Marks the agent in use for the span of a call that releases the GIL.
  class Busy {
   public:
    Busy(PythonAgent& agent, const char* call) : agent_(agent) {
      agent_.busy_ = true;
      agent_.busy_thread_ = PyThread_get_thread_ident();
      agent_.busy_call_ = call;
    }
    ~Busy() { agent_.busy_ = false; }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;

   private:
    PythonAgent& agent_;
  };

  // ---- Lanes -------------------------------------------------------------------------

  std::size_t lane_count() const { return 1 + extra_.size(); }
  bool any_in_episode() const {
    if (in_episode_) {
      return true;
    }
    for (const Lane& l : extra_) {
      if (l.in_episode) {
        return true;
      }
    }
    return false;
  }

  // ---- Single observations (lane 0) ---------------------------------------------------

  std::int32_t begin_episode(py::handle obs) {
    check_episodes("begin_episode");
    read_observation(obs, layout_, scratch_, "obs");
    return begin();
  }

  py::object act(py::handle obs) {
    check_episodes("act");
    if (!obs.is_none() && is_batch(obs)) {
      return act_batch(obs);
    }
    if (obs.is_none()) {
      if (!in_episode_) {
        throw std::logic_error(
            "act(): no episode in progress; start one with act(obs) or begin_episode(obs)");
      }
      return py::int_(agent_->act());
    }
    read_observation(obs, layout_, scratch_, "obs");
    if (!in_episode_) {
      return py::int_(begin());
    }
    if (scratch_ != current_) {
      throw py::value_error(
          "act(obs): obs is not the observation the agent is in (the last next_obs it "
          "observed); to start a new episode there, call begin_episode(obs)");
    }
    return py::int_(agent_->act());
  }

  py::object observe(py::handle next, py::handle terminated, py::handle truncated) {
    check_episodes("observe");
    if (is_batch(next)) {
      return observe_batch(next, terminated, truncated);
    }
    const bool term = flag_argument(terminated, "terminated");
    const bool trunc = flag_argument(truncated, "truncated");
    if (!in_episode_) {
      throw std::logic_error(
          "observe(): no episode in progress; start one with act(obs) or begin_episode(obs)");
    }
    read_observation(next, layout_, scratch_, "next_obs");
    return learn(term, trunc);
  }

  // As observe(next_obs, ...), and the spec's reward of the transition (read on next_obs, the
  // action act() returned, and the observation the agent was in): what train's Python loop
  // sums, in one call.
  py::tuple observe_scored(py::handle next, py::handle terminated, py::handle truncated) {
    check_episodes("_observe_scored");
    const bool term = flag_argument(terminated, "terminated");
    const bool trunc = flag_argument(truncated, "truncated");
    if (!in_episode_) {
      throw std::logic_error(
          "observe(): no episode in progress; start one with act(obs) or begin_episode(obs)");
    }
    read_observation(next, layout_, scratch_, "next_obs");
    const std::span<const std::int32_t> before = reads_previous()
                                                     ? std::span<const std::int32_t>(current_)
                                                     : std::span<const std::int32_t>();
    const double reward = evaluator_->reward(scratch_, agent_->act(), before) + 0.0;
    py::object next_action = learn(term, trunc);
    return py::make_tuple(next_action, reward);
  }

  // The transition form: (obs, action, next_obs). obs must be where the agent is (or begins
  // the episode); an action other than the agent's own is taken as given (Sarsa bootstraps on
  // it), as ModularAgent::override_action does.
  py::object observe_transition(py::handle obs, py::handle action, py::handle next,
                                py::handle terminated, py::handle truncated) {
    check_episodes("observe");
    if (is_batch(obs)) {
      return observe_transition_batch(obs, action, next, terminated, truncated);
    }
    const bool term = flag_argument(terminated, "terminated");
    const bool trunc = flag_argument(truncated, "truncated");
    read_observation(obs, layout_, scratch_, "obs");
    if (in_episode_ && scratch_ != current_) {
      throw py::value_error(
          "observe(obs, action, next_obs, ...): obs is not the observation the agent is in "
          "(the previous step's next_obs); to start a new episode there, call "
          "begin_episode(obs)");
    }
    const std::int32_t a = action_argument(action, agent_->action_count(), action_names());
    std::vector<std::int32_t> next_values;
    read_observation(next, layout_, next_values, "next_obs");
    if (!in_episode_) {
      begin();
    }
    if (a != agent_->act()) {
      agent_->override_action(a);
    }
    scratch_.swap(next_values);
    return learn(term, trunc);
  }

  void end_episode() {
    check_free("end_episode");
    if (owner_ != PyThread_get_thread_ident() && any_in_episode()) {
      throw std::runtime_error(fmt::format(
          "end_episode: thread '{}' has episodes of this rewardc.Agent in progress; an Agent is "
          "used by one thread at a time (that thread ends them with end_episode())",
          thread_name(owner_)));
    }
    abandon_all();
  }

  py::object check_observation(py::handle obs) {
    check_free("check_observation");
    read_observation(obs, layout_, scratch_, "obs");
    return observation_array(scratch_);
  }

  py::object greedy(py::handle obs) {
    check_free("greedy");
    if (is_batch(obs)) {
      const std::size_t rows = read_batch(obs, layout_, batch_, "obs");
      py::array_t<std::int32_t> out(static_cast<py::ssize_t>(rows));
      std::int32_t* o = out.mutable_data();
      const std::size_t slots = layout_.size();
      {
        const Busy busy(*this, "greedy");
        const py::gil_scoped_release unlocked;
        for (std::size_t k = 0; k < rows; ++k) {
          o[k] = agent_->greedy(Observation(batch_.data() + k * slots, slots), *tie_breaker_);
        }
      }
      return out;
    }
    read_observation(obs, layout_, scratch_, "obs");
    return py::int_(agent_->greedy(scratch_, *tie_breaker_));
  }

  py::array_t<float> q_values(py::handle obs) {
    check_free("q_values");
    const auto modules = static_cast<py::ssize_t>(agent_->module_count());
    const py::ssize_t actions = agent_->action_count();
    const std::size_t slots = layout_.size();
    auto fill = [&](float* data, Observation o) {
      for (py::ssize_t k = 0; k < modules; ++k) {
        const std::span<const float> row = agent_->module_q_values(static_cast<std::size_t>(k), o);
        std::memcpy(data + k * actions, row.data(), row.size() * sizeof(float));
      }
    };
    if (is_batch(obs)) {
      const std::size_t rows = read_batch(obs, layout_, batch_, "obs");
      py::array_t<float> out({static_cast<py::ssize_t>(rows), modules, actions});
      float* data = out.mutable_data();
      {
        const Busy busy(*this, "q_values");
        const py::gil_scoped_release unlocked;
        for (std::size_t r = 0; r < rows; ++r) {
          fill(data + static_cast<py::ssize_t>(r) * modules * actions,
               Observation(batch_.data() + r * slots, slots));
        }
      }
      return out;
    }
    read_observation(obs, layout_, scratch_, "obs");
    py::array_t<float> out({modules, actions});
    fill(out.mutable_data(), scratch_);
    return out;
  }

  bool reads_previous() const { return evaluator_->model().reads_previous; }

  double spec_reward(py::handle obs, py::handle action, py::handle previous) {
    check_free("spec_reward");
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
    check_free("save");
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
    check_episodes("load");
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
    // Every lane between episodes first: the merged modules are restored only then.
    abandon_all();
    const driver::run_detail::LoadOutcome outcome =
        driver::run_detail::load_checkpoint_into(*agent_, file, *analyzed_, python_approximate);
    if (!outcome.info) {
      raise_error("CheckpointError", outcome.error);
    }
  }

  // Checks that the environment feeds this agent: the same slots and the same actions.
  void check_environment(AnyEnvironment& env, const std::string& name) {
    if (auto why = layout_mismatch(layout_, env.layout())) {
      throw py::value_error(
          fmt::format("environment '{}' does not match the agent's spec: {}", name, *why));
    }
    if (auto why = driver::run_detail::action_mismatch(analyzed_->agent_model(), env)) {
      throw py::value_error(
          fmt::format("environment '{}' does not match the agent's spec: {}", name, *why));
    }
  }
  void check_environment(PythonEnvironment& env) { check_environment(env.env(), env.name()); }

  driver::run_detail::Seeding seeding(const std::string& env_name, py::handle seed,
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

  // `steps` steps of a built-in environment in C++, exactly as `rewardc run` trains.
  py::dict train_builtin(PythonEnvironment& env, std::int64_t steps, py::handle seed,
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
      tail =
          driver::run_detail::train(*agent_, env.env(), *evaluator_, s, steps, history, &bar, [] {
            const py::gil_scoped_acquire locked;
            return PyErr_CheckSignals() != 0;
          });
    }
    abandon_all();  // the unfinished episode is abandoned, as `rewardc run` does
    return training_result(tail, history, before);
  }

  // `steps` transitions over K built-in environments in lockstep, lane k on envs[k], in C++
  // (agent_lanes.hpp's train_lanes): what _train_vector runs on a VectorEnvironment.
  py::dict train_lanes_on(std::span<AnyEnvironment* const> envs, const std::string& name,
                          std::int64_t steps, py::handle seed, py::handle world, bool progress) {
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

  py::dict train_lanes_list(py::list envs, std::int64_t steps, py::handle seed, py::handle world,
                            bool progress) {
    std::vector<AnyEnvironment*> list;
    std::string name;
    for (py::handle e : envs) {
      PythonEnvironment& env = e.cast<PythonEnvironment&>();
      if (!name.empty() && env.name() != name) {
        throw py::value_error(fmt::format(
            "envs: environment '{}' among '{}' environments; the lanes train on one kind",
            env.name(), name));
      }
      name = env.name();
      list.push_back(&env.env());
    }
    return train_lanes_on(list, name, steps, seed, world, progress);
  }

  // Greedy (or, not deterministic, epsilon-greedy) episodes on a built-in environment, learning
  // nothing; another environment, or an observation mapping, goes to the Python evaluation.
  static py::object evaluate(py::object self, py::handle env, std::int64_t episodes,
                             py::handle seed, py::handle world, bool deterministic,
                             py::handle observation) {
    PythonAgent& a = self.cast<PythonAgent&>();
    a.check_free("evaluate");
    if (!py::isinstance<PythonEnvironment>(env) || !observation.is_none()) {
      return py::module_::import("rewardc._training")
          .attr("_evaluate_python")(self, env, episodes, seed, world, deterministic, observation);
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

  // driver::run_detail::evaluate with epsilon-greedy actions: the agent's epsilon, drawn (and
  // ties broken) from a stream of the evaluation seed restarted every call.
  driver::run_detail::Json evaluate_exploring(AnyEnvironment& env, std::int64_t count,
                                              const driver::run_detail::Seeding& seeding) {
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

  void restart_ties(py::handle seed) {
    check_free("restart_ties");
    tie_breaker_.emplace(seed.is_none() ? seed_ : seed_argument(seed),
                         driver::run_detail::evaluation_stream);
  }

  // ---- Pickle and copy ---------------------------------------------------------------

  py::tuple state() {
    check_free("__getstate__");
    const std::vector<unsigned char> bytes = checkpoint_bytes(*agent_, fingerprint_, training_);
    py::list ties;
    for (std::uint64_t w : tie_breaker_->state()) {
      ties.append(w);
    }
    const grammar::SourceFile& source = analyzed_->spec.source;
    // Copies of what the agent keeps, so that changing the state changes no agent.
    return py::make_tuple(pickle_version, source.text(), source.name(),
                          normalized_defines(defines_), kwargs_.attr("copy")(),
                          py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size()),
                          ties);
  }

  // An agent from state(): built from the spec's text as the original was (its warnings, issued
  // then, are not issued again), then its tables, steps, merged modules and streams.
  static std::unique_ptr<PythonAgent> from_state(const py::tuple& t);

  // The copies' constructor arguments.
  const py::dict& kwargs() const { return kwargs_; }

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
    check_free("merged_modules");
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

  std::uint64_t steps() const {
    check_free("steps");
    return agent_->steps();
  }
  std::uint64_t seed() const { return seed_; }
  bool in_episode() const { return in_episode_; }
  std::size_t lanes() const { return lane_count(); }
  const AgentConfig& config() const { return config_; }
  double epsilon() const { return epsilon_; }
  std::string task() const { return analyzed_->agent_model().task; }
  std::uint64_t table_entries() const {
    std::uint64_t entries = 0;
    for (const QTable& t : agent_->tables()) {
      entries += static_cast<std::uint64_t>(t.rows()) * static_cast<std::uint64_t>(t.actions());
    }
    return entries;
  }

 private:
  // Lane k > 0: its episode while it waits, and the observation it is in.
  struct Lane {
    Agent::EpisodeContext context;
    std::vector<std::int32_t> current;
    bool in_episode = false;
  };

  // terminated / truncated of a single transition: a bool (numpy's too, or anything with a
  // truth value but an array, as the binding's bool arguments took before).
  static bool flag_argument(py::handle flag, const char* what) {
    const bool array =
        py::isinstance<py::array>(flag) && py::reinterpret_borrow<py::array>(flag).ndim() > 0;
    if (array || PyList_Check(flag.ptr()) || PyTuple_Check(flag.ptr())) {
      throw py::type_error(
          fmt::format("{}: {} flags for a single observation; with one observation it is a bool",
                      what, py::len(flag)));
    }
    const int truth = PyObject_IsTrue(flag.ptr());
    if (truth < 0) {
      throw py::error_already_set();
    }
    return truth == 1;
  }

  void ensure_lanes(std::size_t k) {
    while (lane_count() < k) {
      extra_.push_back(
          Lane{agent_->episode_context(), std::vector<std::int32_t>(layout_.size()), false});
    }
  }
  // Lane k in the agent (lane 0 is always there); the same call puts it back.
  void swap_lane(std::size_t k) {
    if (k > 0) {
      agent_->swap_episode(extra_[k - 1].context);
    }
  }
  std::vector<std::int32_t>& current_of(std::size_t k) {
    return k == 0 ? current_ : extra_[k - 1].current;
  }
  bool& in_episode_of(std::size_t k) { return k == 0 ? in_episode_ : extra_[k - 1].in_episode; }

  void abandon_all() {
    for (std::size_t k = 0; k < lane_count(); ++k) {
      swap_lane(k);
      agent_->abandon_episode();
      swap_lane(k);
      in_episode_of(k) = false;
    }
  }

  // Checks that every lane in an episode gets its own current observation as row k.
  void check_rows_are_current(std::size_t rows, const char* call, const char* what) {
    const std::size_t slots = layout_.size();
    for (std::size_t k = 0; k < std::min(rows, lane_count()); ++k) {
      if (in_episode_of(k) &&
          !std::equal(current_of(k).begin(), current_of(k).end(), batch_.begin() + k * slots)) {
        throw py::value_error(fmt::format(
            "{}: {}[{}] is not the observation lane {} is in (the last next_obs it observed); "
            "to start a new episode there, end_episode() ends every lane's",
            call, what, k, k));
      }
    }
  }

  py::object act_batch(py::handle obs) {
    const std::size_t rows = read_batch(obs, layout_, batch_, "obs");
    check_rows_are_current(rows, "act(obs)", "obs");
    ensure_lanes(rows);
    py::array_t<std::int32_t> out(static_cast<py::ssize_t>(rows));
    std::int32_t* o = out.mutable_data();
    const std::size_t slots = layout_.size();
    if (rows > 0) {
      owner_ = PyThread_get_thread_ident();
    }
    // A block, so that the result is made with the GIL taken back.
    {
      const Busy busy(*this, "act");
      const py::gil_scoped_release unlocked;
      run_rows_act(rows, slots, o);
    }
    return out;
  }

  void run_rows_act(std::size_t rows, std::size_t slots, std::int32_t* o) {
    for (std::size_t k = 0; k < rows; ++k) {
      swap_lane(k);
      if (in_episode_of(k)) {
        o[k] = agent_->act();
      } else {
        const Observation row(batch_.data() + k * slots, slots);
        o[k] = agent_->begin_episode(row);
        current_of(k).assign(row.begin(), row.end());
        in_episode_of(k) = true;
      }
      swap_lane(k);
    }
  }

  // The steps of a batch, once every argument is checked: lane k learns from (its observation,
  // actions[k] or its own, next row k); -1 where its episode ended.
  py::object step_lanes(std::size_t rows, const std::vector<std::int32_t>* actions,
                        const std::vector<std::uint8_t>& terminated,
                        const std::vector<std::uint8_t>& truncated) {
    py::array_t<std::int32_t> out(static_cast<py::ssize_t>(rows));
    std::int32_t* o = out.mutable_data();
    const std::size_t slots = layout_.size();
    if (rows > 0) {
      owner_ = PyThread_get_thread_ident();
    }
    // A block, so that the result is made with the GIL taken back.
    {
      const Busy busy(*this, "observe");
      const py::gil_scoped_release unlocked;
      run_rows_observe(rows, slots, o, actions, terminated, truncated);
    }
    return out;
  }

  void run_rows_observe(std::size_t rows, std::size_t slots, std::int32_t* o,
                        const std::vector<std::int32_t>* actions,
                        const std::vector<std::uint8_t>& terminated,
                        const std::vector<std::uint8_t>& truncated) {
    for (std::size_t k = 0; k < rows; ++k) {
      swap_lane(k);
      try {
        if (actions != nullptr) {
          if (!in_episode_of(k)) {
            agent_->begin_episode(Observation(obs_batch_.data() + k * slots, slots));
            in_episode_of(k) = true;
          }
          if ((*actions)[k] != agent_->act()) {
            agent_->override_action((*actions)[k]);
          }
        }
        const Observation next(batch_.data() + k * slots, slots);
        // A truncated episode is observed as not terminated: it bootstraps, as in `rewardc run`.
        const std::int32_t a = agent_->observe(next, terminated[k] != 0);
        if (terminated[k] != 0 || truncated[k] != 0) {
          in_episode_of(k) = false;
          o[k] = -1;
        } else {
          current_of(k).assign(next.begin(), next.end());
          o[k] = a;
        }
      } catch (const std::exception& e) {
        // The environment broke a promise check_ends cannot see before the steps (a static
        // sensor that changed, with relabelling): this lane's episode is abandoned; the rows
        // before it stepped.
        agent_->abandon_episode();
        in_episode_of(k) = false;
        swap_lane(k);
        throw std::logic_error(fmt::format("row {}: {}", k, e.what()));
      }
      swap_lane(k);
    }
  }

  // The spec's end of an episode against each row's terminated flag, as the agent checks it
  // on each step (modular/episode_end.hpp), here before any lane steps.
  void check_ends(std::size_t rows, const std::vector<std::uint8_t>& terminated) {
    const TerminationKind kind = agent_->modules().termination_kind();
    const std::size_t slots = layout_.size();
    for (std::size_t k = 0; k < rows; ++k) {
      const bool ends = kind == TerminationKind::when &&
                        agent_->modules().terminates(Observation(batch_.data() + k * slots, slots));
      if (kind != TerminationKind::undeclared && ends != (terminated[k] != 0)) {
        throw py::value_error(fmt::format(
            "terminated[{}]: {}", k,
            kind == TerminationKind::never
                ? "True, but the spec says 'terminates never' (a step cap is a truncation)"
            : ends ? "False, but the spec's 'terminates when' condition is true in next_obs[" +
                         std::to_string(k) + "]"
                   : "True, but the spec's 'terminates when' condition is false in next_obs[" +
                         std::to_string(k) + "]"));
      }
      if (kind == TerminationKind::undeclared && config_.relabel && terminated[k] != 0) {
        throw py::value_error(fmt::format(
            "terminated[{}]: True, and relabelling needs the spec to say when episodes end "
            "('terminates when ...' or 'terminates never')",
            k));
      }
    }
  }

  py::object observe_batch(py::handle next, py::handle terminated, py::handle truncated) {
    const std::size_t rows = read_batch(next, layout_, batch_, "next_obs");
    const std::vector<std::uint8_t> term = read_flags(terminated, rows, "terminated");
    const std::vector<std::uint8_t> trunc = read_flags(truncated, rows, "truncated");
    for (std::size_t k = 0; k < rows; ++k) {
      if (k >= lane_count() || !in_episode_of(k)) {
        throw std::logic_error(fmt::format(
            "observe(next_obs, ...): lane {} (next_obs[{}]) has no episode in progress; start "
            "one with act(obs) on the batch, or use observe(obs, action, next_obs, ...)",
            k, k));
      }
    }
    check_ends(rows, term);
    return step_lanes(rows, nullptr, term, trunc);
  }

  py::object observe_transition_batch(py::handle obs, py::handle action, py::handle next,
                                      py::handle terminated, py::handle truncated) {
    const std::size_t rows = read_batch(obs, layout_, batch_, "obs");
    check_rows_are_current(rows, "observe(obs, action, next_obs, ...)", "obs");
    obs_batch_.swap(batch_);
    const std::vector<std::int32_t> actions =
        read_actions(action, rows, agent_->action_count(), action_names(), "obs");
    if (const std::size_t next_rows = read_batch(next, layout_, batch_, "next_obs");
        next_rows != rows) {
      throw py::value_error(fmt::format("next_obs: {} rows; obs has {}", next_rows, rows));
    }
    const std::vector<std::uint8_t> term = read_flags(terminated, rows, "terminated");
    const std::vector<std::uint8_t> trunc = read_flags(truncated, rows, "truncated");
    check_ends(rows, term);
    ensure_lanes(rows);
    return step_lanes(rows, &actions, term, trunc);
  }

  py::dict training_result(const driver::run_detail::TrainingTail& tail,
                           const driver::run_detail::EpisodeLog& history, std::uint64_t before) {
    if (tail.interrupted) {
      // The signal handler's exception (KeyboardInterrupt) is set; the agent keeps what it
      // learnt in the steps made.
      throw py::error_already_set();
    }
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
    out["unfinished_steps"] = tail.unfinished_steps;
    return out;
  }

  std::int32_t begin() {
    const std::int32_t a = agent_->begin_episode(scratch_);
    current_ = scratch_;
    in_episode_ = true;
    owner_ = PyThread_get_thread_ident();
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

  py::object defines_;
  py::dict kwargs_;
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
  double epsilon_ = 0.1;
  std::vector<std::int32_t> current_;
  std::vector<std::int32_t> scratch_;
  std::vector<std::int32_t> batch_;      // a batch's rows (next_obs in observe's)
  std::vector<std::int32_t> obs_batch_;  // observe(obs, action, next_obs)'s obs rows
  std::vector<Lane> extra_;              // lanes 1 .. K-1
  std::vector<std::string_view> action_views_;
  bool in_episode_ = false;
  // Threads (check_free, check_episodes): who runs a call that released the GIL, and whose
  // episodes are in progress. Read and written with the GIL held only.
  bool busy_ = false;
  unsigned long busy_thread_ = 0;
  const char* busy_call_ = "";
  unsigned long owner_ = 0;
};

// The settings from the constructor's keyword arguments (as Agent() takes them, or as an agent's
// state keeps them), checked one by one with errors that name the argument.
driver::AgentSettings settings_from(const py::dict& k) {
  driver::AgentSettings a;
  auto get = [&](const char* name) -> py::object { return k[py::str(name)]; };
  auto optional_double = [&](const char* name) -> std::optional<double> {
    const py::object v = get(name);
    return v.is_none() ? std::nullopt : std::optional<double>(v.cast<double>());
  };
  if (!get("arbiter").is_none()) {
    a.arbiter = arbiter_argument(get("arbiter").cast<std::string>());
  }
  a.learner.kind = learner_argument(get("learner").cast<std::string>());
  set_step_size(get("alpha"), a.learner);
  a.learner.gamma = get("gamma").cast<double>();
  a.epsilon = get("epsilon").cast<double>();
  a.seed = seed_argument(get("seed"));
  a.analysis.max_states = optional_unsigned_argument(get("max_states"), "max_states");
  a.analysis.approximate = get("approximate").cast<bool>();
  a.analysis.fit_weights = get("fit_weights").cast<std::vector<std::string>>();
  a.merge = merge_argument(get("merge").cast<std::string>());
  a.max_merged_states = optional_unsigned_argument(get("max_merged_states"), "max_merged_states");
  a.arbitration_stats = get("arbitration_stats").cast<bool>();
  a.relevance = optional_double("relevance");
  a.loss_threshold = optional_double("loss_threshold");
  a.surprise_threshold = optional_double("surprise_threshold");
  if (const py::object warmup = get("warmup"); !warmup.is_none()) {
    const auto w = warmup.cast<std::int64_t>();
    if (w < 0) {
      throw py::value_error(fmt::format("warmup {}: expected 0 or more steps", w));
    }
    a.warmup = static_cast<std::uint64_t>(w);
  }
  a.preactivate = get("preactivate").cast<bool>();
  a.relabel = get("relabel").cast<bool>();
  return a;
}

std::unique_ptr<PythonAgent> PythonAgent::from_state(const py::tuple& t) {
  if (t.size() != 7 || !py::isinstance<py::int_>(t[0]) || t[0].cast<int>() != pickle_version) {
    throw py::value_error(fmt::format(
        "rewardc.Agent state: not the state of this version's Agent (expected a tuple of 7 "
        "beginning with version {})",
        pickle_version));
  }
  const py::dict kwargs = t[4].cast<py::dict>().attr("copy")();
  const driver::AgentSettings settings = settings_from(kwargs);
  grammar::SourceFile source(t[2].cast<std::string>(), t[1].cast<std::string>());
  // The spec's warnings were the original's to see; the copy is the same spec.
  const py::object warnings = py::module_::import("warnings");
  const py::object quiet = warnings.attr("catch_warnings")();
  quiet.attr("__enter__")();
  std::unique_ptr<PythonAgent> agent;
  try {
    warnings.attr("simplefilter")("ignore");
    agent = std::make_unique<PythonAgent>(std::move(source), t[3], settings, kwargs);
  } catch (...) {
    quiet.attr("__exit__")(py::none(), py::none(), py::none());
    throw;
  }
  quiet.attr("__exit__")(py::none(), py::none(), py::none());
  const std::string bytes = t[5].cast<std::string>();
  try {
    load_checkpoint_bytes(
        *agent->agent_,
        std::span(reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size()),
        agent->fingerprint_, "rewardc.Agent state");
  } catch (const CheckpointError& e) {
    raise_error("CheckpointError", e.what());
  }
  const auto ties = t[6].cast<std::vector<std::uint64_t>>();
  Rng::State state{};
  if (ties.size() != state.size()) {
    throw py::value_error("rewardc.Agent state: the tie stream's state is not 4 words");
  }
  std::copy(ties.begin(), ties.end(), state.begin());
  agent->tie_breaker_->set_state(state);
  return agent;
}

}  // namespace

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
                       py::object relabel) {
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
             const driver::AgentSettings a = settings_from(k);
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
           py::arg("preactivate") = false, py::arg("relabel") = false,
           "The dynamic agent of `spec` (a path, os.PathLike, or the spec's text), with `defines` "
           "(a dict of const overrides, {'N': 5}) and the settings of `rewardc run`: arbiter "
           "(None: the decomposition's recommendation), learner (q, sarsa, mean, global_greedy), "
           "alpha (a number in (0, 1] or '1/n'), gamma, epsilon, seed, max_states, approximate "
           "and fit_weights (the approximate decomposition), merge (off, auto, detected) and "
           "max_merged_states, arbitration_stats with relevance, loss_threshold, "
           "surprise_threshold and warmup, preactivate, relabel. Raises rewardc.SpecError for a "
           "spec with errors (its warnings are rewardc.SpecWarning), ValueError or TypeError for "
           "a setting, naming it.")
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
           "Runs `episodes` episodes learning nothing and returns their statistics (a dict: "
           "mean spec and environment return, mean length, terminated rate, goals reached). "
           "deterministic=True: greedy actions, ties broken by a stream restarted from the "
           "evaluation seed every call, so that two calls agree; False: epsilon-greedy with the "
           "agent's epsilon, drawn from a stream of that seed (reproducible too). On a built-in "
           "Environment it runs in C++, as `rewardc run`'s summary evaluates; any other "
           "Gymnasium-style environment, or an observation mapping (as train's), goes through "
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
