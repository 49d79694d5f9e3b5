// rewardc.Agent (the class PythonAgent): the dynamic agent of `rewardc run`, stepped from
// Python one observation or K lanes at a time, trained and evaluated in C++, pickled.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "analyzer/model/evaluator.hpp"
#include "driver/agent_settings.hpp"
#include "driver/run_environment.hpp"
#include "driver/run_summary.hpp"
#include "driver/run_training.hpp"
#include "python_environment.hpp"
#include "python_module.hpp"
#include "rewardc/rng.hpp"
#include "rewardc/training_record.hpp"

namespace rewardc::python {

// A thread's name for an error message, from threading's table of running threads.
std::string thread_name(unsigned long ident);

// defines as the spec reads them: each const's number or numbers (floats), so that what an
// agent keeps of them always pickles, whatever number-like objects the caller passed.
py::object normalized_defines(py::handle defines);

// The settings from the constructor's keyword arguments (as Agent() takes them, or as an agent's
// state keeps them), checked one by one with errors that name the argument.
driver::AgentSettings settings_from(const py::dict& k);

class PythonAgent {
 public:
  using Agent = driver::run_detail::Agent;

  PythonAgent(grammar::SourceFile source, py::handle defines, const driver::AgentSettings& settings,
              py::dict settings_kwargs);

  // ---- Threads: one user at a time ------------------------------------------------------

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

  // ---- Lanes ----------------------------------------------------------------------------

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

  // ---- Single observations (lane 0; python_agent.cpp) -----------------------------------

  std::int32_t begin_episode(py::handle obs);
  py::object act(py::handle obs);
  py::object observe(py::handle next, py::handle terminated, py::handle truncated);
  // As observe(next_obs, ...), and the spec's reward of the transition (read on next_obs, the
  // action act() returned, and the observation the agent was in): what train's Python loop
  // sums, in one call.
  py::tuple observe_scored(py::handle next, py::handle terminated, py::handle truncated);
  // The transition form: (obs, action, next_obs). obs must be where the agent is (or begins
  // the episode); an action other than the agent's own is taken as given (Sarsa bootstraps on
  // it), as ModularAgent::override_action does.
  py::object observe_transition(py::handle obs, py::handle action, py::handle next,
                                py::handle terminated, py::handle truncated);
  void end_episode();
  py::object check_observation(py::handle obs);
  py::object greedy(py::handle obs);
  py::array_t<float> q_values(py::handle obs);

  bool reads_previous() const { return evaluator_->model().reads_previous; }

  double spec_reward(py::handle obs, py::handle action, py::handle previous);
  void save(py::handle path);
  void load(py::handle path);

  // ---- Training and evaluation (agent_training.cpp) -------------------------------------

  // Checks that the environment feeds this agent: the same slots and the same actions.
  void check_environment(AnyEnvironment& env, const std::string& name);
  void check_environment(PythonEnvironment& env);
  driver::run_detail::Seeding seeding(const std::string& env_name, py::handle seed,
                                      py::handle world);
  // `steps` steps of a built-in environment in C++, exactly as `rewardc run` trains.
  py::dict train_builtin(PythonEnvironment& env, std::int64_t steps, py::handle seed,
                         py::handle world, bool progress);
  // `steps` transitions over K built-in environments in lockstep, lane k on envs[k], in C++
  // (agent_lanes.hpp's train_lanes): what _train_vector runs on a VectorEnvironment.
  py::dict train_lanes_on(std::span<AnyEnvironment* const> envs, const std::string& name,
                          std::int64_t steps, py::handle seed, py::handle world, bool progress);
  py::dict train_lanes_list(py::list envs, std::int64_t steps, py::handle seed, py::handle world,
                            bool progress);
  // Greedy (or, not deterministic, epsilon-greedy) episodes on a built-in environment, learning
  // nothing; another environment, or an observation or action mapping, goes to the Python
  // evaluation.
  static py::object evaluate(py::object self, py::handle env, std::int64_t episodes,
                             py::handle seed, py::handle world, bool deterministic,
                             py::handle observation, py::handle action);
  // driver::run_detail::evaluate with epsilon-greedy actions: the agent's epsilon, drawn (and
  // ties broken) from a stream of the evaluation seed restarted every call.
  driver::run_detail::Json evaluate_exploring(AnyEnvironment& env, std::int64_t count,
                                              const driver::run_detail::Seeding& seeding);

  void restart_ties(py::handle seed);

  // ---- Pickle and copy (agent_state.cpp) ------------------------------------------------

  py::tuple state();

  // An agent from state(): built from the spec's text as the original was (its warnings, issued
  // then, are not issued again), then its tables, steps, merged modules and streams.
  static std::unique_ptr<PythonAgent> from_state(const py::tuple& t);

  // The copies' constructor arguments.
  const py::dict& kwargs() const { return kwargs_; }

  // ---- What the agent tells of itself (python_agent.cpp) --------------------------------

  std::vector<std::string> module_names();
  std::vector<std::string> slot_names() const;
  std::vector<std::string> action_name_list() const;
  py::object report() const;
  py::list merged_modules();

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
  std::uint64_t table_entries() const;

 private:
  // Lane k > 0: its episode while it waits, and the observation it is in.
  struct Lane {
    Agent::EpisodeContext context;
    std::vector<std::int32_t> current;
    bool in_episode = false;
  };

  // terminated / truncated of a single transition: a bool (numpy's too, or anything with a
  // truth value but an array, as the binding's bool arguments took before).
  static bool flag_argument(py::handle flag, const char* what);

  // ---- Lanes and batch forms (agent_batch_forms.cpp) ------------------------------------

  void ensure_lanes(std::size_t k);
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
  void abandon_all();
  // Checks that every lane in an episode gets its own current observation as row k.
  void check_rows_are_current(std::size_t rows, const char* call, const char* what);
  py::object act_batch(py::handle obs);
  void run_rows_act(std::size_t rows, std::size_t slots, std::int32_t* o);
  // The steps of a batch, once every argument is checked: lane k learns from (its observation,
  // actions[k] or its own, next row k); -1 where its episode ended.
  py::object step_lanes(std::size_t rows, const std::vector<std::int32_t>* actions,
                        const std::vector<std::uint8_t>& terminated,
                        const std::vector<std::uint8_t>& truncated);
  void run_rows_observe(std::size_t rows, std::size_t slots, std::int32_t* o,
                        const std::vector<std::int32_t>* actions,
                        const std::vector<std::uint8_t>& terminated,
                        const std::vector<std::uint8_t>& truncated);
  // The spec's end of an episode against each row's terminated flag, as the agent checks it
  // on each step (modular/episode_end.hpp), here before any lane steps.
  void check_ends(std::size_t rows, const std::vector<std::uint8_t>& terminated);
  py::object observe_batch(py::handle next, py::handle terminated, py::handle truncated);
  py::object observe_transition_batch(py::handle obs, py::handle action, py::handle next,
                                      py::handle terminated, py::handle truncated);

  py::dict training_result(const driver::run_detail::TrainingTail& tail,
                           const driver::run_detail::EpisodeLog& history, std::uint64_t before);
  std::int32_t begin();
  py::object learn(bool terminated, bool truncated);
  std::span<const std::string_view> action_names();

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

}  // namespace rewardc::python
