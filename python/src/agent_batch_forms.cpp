// rewardc.Agent's lanes and batch forms: act and observe on K rows, row k for lane k, every
// argument checked (agent_batch.hpp) before any lane changes.
#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "agent_batch.hpp"
#include "python_agent.hpp"

namespace rewardc::python {

void PythonAgent::ensure_lanes(std::size_t k) {
  while (lane_count() < k) {
    extra_.push_back(
        Lane{agent_->episode_context(), std::vector<std::int32_t>(layout_.size()), false});
  }
}

void PythonAgent::abandon_all() {
  for (std::size_t k = 0; k < lane_count(); ++k) {
    swap_lane(k);
    agent_->abandon_episode();
    swap_lane(k);
    in_episode_of(k) = false;
  }
}

void PythonAgent::check_rows_are_current(std::size_t rows, const char* call, const char* what) {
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

py::object PythonAgent::act_batch(py::handle obs) {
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

void PythonAgent::run_rows_act(std::size_t rows, std::size_t slots, std::int32_t* o) {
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

py::object PythonAgent::step_lanes(std::size_t rows, const std::vector<std::int32_t>* actions,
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

void PythonAgent::run_rows_observe(std::size_t rows, std::size_t slots, std::int32_t* o,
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

void PythonAgent::check_ends(std::size_t rows, const std::vector<std::uint8_t>& terminated) {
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

py::object PythonAgent::observe_batch(py::handle next, py::handle terminated,
                                      py::handle truncated) {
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

py::object PythonAgent::observe_transition_batch(py::handle obs, py::handle action, py::handle next,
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

}  // namespace rewardc::python
