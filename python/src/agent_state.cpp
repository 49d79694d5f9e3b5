// rewardc.Agent's pickling: the state (spec text, defines, settings, checkpoint bytes, tie
// stream) and the agent rebuilt from it.
#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "command_line/command_line.hpp"
#include "python_agent.hpp"
#include "rewardc/checkpoint.hpp"

namespace rewardc::python {

namespace {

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

// The pickled state's version, so that a state of another layout is refused in words.
constexpr int pickle_version = 1;

}  // namespace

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
  // A state pickled before replay has no such key: that agent did not replay.
  if (k.contains("replay")) {
    a.replay = replay_argument(get("replay"));
  }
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

py::tuple PythonAgent::state() {
  check_free("__getstate__");
  const std::vector<unsigned char> bytes = checkpoint_bytes(*agent_, fingerprint_, training_);
  py::list ties;
  for (std::uint64_t w : tie_breaker_->state()) {
    ties.append(w);
  }
  const grammar::SourceFile& source = analyzed_->spec.source;
  // Copies of what the agent keeps, so that changing the state changes no agent.
  return py::make_tuple(pickle_version, source.text(), source.name(), normalized_defines(defines_),
                        kwargs_.attr("copy")(),
                        py::bytes(reinterpret_cast<const char*>(bytes.data()), bytes.size()), ties);
}

}  // namespace rewardc::python
