// rewardc.Agent's construction, its single-observation calls (lane 0), save and load, and
// what it tells of itself (names, report, merged modules).
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "agent_batch.hpp"
#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/report/report.hpp"
#include "command_line/command_line.hpp"
#include "driver/output_file.hpp"
#include "driver/run_agent.hpp"
#include "driver/run_preactivation.hpp"
#include "python_agent.hpp"
#include "rewardc/checkpoint.hpp"

namespace rewardc::python {

namespace {

constexpr driver::run_detail::ApproximateSpelling python_approximate{"with approximate=True",
                                                                     "with approximate=False"};

std::string path_argument(py::handle path) {
  const py::object os = py::module_::import("os");
  if (!py::isinstance<py::str>(path) && !py::isinstance(path, os.attr("PathLike"))) {
    throw py::type_error("path: expected a str or an os.PathLike");
  }
  return py::str(os.attr("fspath")(path));
}

}  // namespace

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

PythonAgent::PythonAgent(grammar::SourceFile source, py::handle defines,
                         const driver::AgentSettings& settings, py::dict settings_kwargs)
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

std::int32_t PythonAgent::begin_episode(py::handle obs) {
  check_episodes("begin_episode");
  read_observation(obs, layout_, scratch_, "obs");
  return begin();
}

py::object PythonAgent::act(py::handle obs) {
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

py::object PythonAgent::observe(py::handle next, py::handle terminated, py::handle truncated) {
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

py::tuple PythonAgent::observe_scored(py::handle next, py::handle terminated,
                                      py::handle truncated) {
  check_episodes("_observe_scored");
  const bool term = flag_argument(terminated, "terminated");
  const bool trunc = flag_argument(truncated, "truncated");
  if (!in_episode_) {
    throw std::logic_error(
        "observe(): no episode in progress; start one with act(obs) or begin_episode(obs)");
  }
  read_observation(next, layout_, scratch_, "next_obs");
  const std::span<const std::int32_t> before =
      reads_previous() ? std::span<const std::int32_t>(current_) : std::span<const std::int32_t>();
  const double reward = evaluator_->reward(scratch_, agent_->act(), before) + 0.0;
  py::object next_action = learn(term, trunc);
  return py::make_tuple(next_action, reward);
}

py::object PythonAgent::observe_transition(py::handle obs, py::handle action, py::handle next,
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

void PythonAgent::end_episode() {
  check_episodes("end_episode");
  abandon_all();
}

py::object PythonAgent::check_observation(py::handle obs) {
  check_free("check_observation");
  read_observation(obs, layout_, scratch_, "obs");
  return observation_array(scratch_);
}

py::object PythonAgent::greedy(py::handle obs) {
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

py::array_t<float> PythonAgent::q_values(py::handle obs) {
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

double PythonAgent::spec_reward(py::handle obs, py::handle action, py::handle previous) {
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

void PythonAgent::save(py::handle path) {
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
void PythonAgent::load(py::handle path) {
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

void PythonAgent::restart_ties(py::handle seed) {
  check_free("restart_ties");
  tie_breaker_.emplace(seed.is_none() ? seed_ : seed_argument(seed),
                       driver::run_detail::evaluation_stream);
}

std::vector<std::string> PythonAgent::module_names() {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < agent_->module_count(); ++k) {
    const ModuleRef& ref = agent_->module(k);
    const auto index = agent_->modules().module_index(ref.group, ref.member);
    names.push_back(analyzed_->decomposition.modules[static_cast<std::size_t>(index)].name);
  }
  return names;
}

std::vector<std::string> PythonAgent::slot_names() const {
  std::vector<std::string> names;
  for (const SensorLayout& s : layout_) {
    names.push_back(s.name);
  }
  return names;
}

std::vector<std::string> PythonAgent::action_name_list() const {
  std::vector<std::string> names;
  for (const analyzer::Action& a : analyzed_->agent_model().actions) {
    names.push_back(a.name);
  }
  return names;
}

py::object PythonAgent::report() const {
  return py::module_::import("json").attr("loads")(analyzer::report_json(
      analyzed_->agent_model(), analyzed_->decomposition, analyzed_->spec.source));
}

py::list PythonAgent::merged_modules() {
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

std::uint64_t PythonAgent::table_entries() const {
  std::uint64_t entries = 0;
  for (const QTable& t : agent_->tables()) {
    entries += static_cast<std::uint64_t>(t.rows()) * static_cast<std::uint64_t>(t.actions());
  }
  return entries;
}

bool PythonAgent::flag_argument(py::handle flag, const char* what) {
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

std::int32_t PythonAgent::begin() {
  const std::int32_t a = agent_->begin_episode(scratch_);
  current_ = scratch_;
  in_episode_ = true;
  owner_ = PyThread_get_thread_ident();
  return a;
}

py::object PythonAgent::learn(bool terminated, bool truncated) {
  // A truncated episode is observed as not terminated: it bootstraps, as in `rewardc run`.
  const std::int32_t next = agent_->observe(scratch_, terminated);
  if (terminated || truncated) {
    in_episode_ = false;
    return py::none();
  }
  current_.swap(scratch_);
  return py::int_(next);
}

std::span<const std::string_view> PythonAgent::action_names() {
  if (action_views_.empty()) {
    for (const analyzer::Action& a : analyzed_->agent_model().actions) {
      action_views_.emplace_back(a.name);
    }
  }
  return action_views_;
}

}  // namespace rewardc::python
