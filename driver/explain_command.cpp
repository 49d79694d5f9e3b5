// `rewardc explain`: the agent `rewardc run` builds, loaded from a checkpoint, taken apart in
// one state. The explanation is computed first as plain data (Explanation), then written as
// text or JSON from it, so the two forms cannot disagree.
#include "driver/explain_command.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <iostream>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "driver/agent_settings.hpp"
#include "driver/observation_input.hpp"
#include "driver/run_agent.hpp"
#include "driver/run_summary.hpp"
#include "driver/spec_input.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/training_record.hpp"

namespace rewardc::driver {

using run_detail::Json;

namespace {

// One voice in the arbitration: one of the analysis's modules, or a merged module, voting
// where the agent's resolution says so; nothing below the list depends on where an entry
// came from.
struct Voice {
  std::string kind = "module";
  std::string name;    // the module's, as the report names it: `visited[3]`, `obstacle`
  std::string family;  // the family's name (`visited[i]`), or empty
  // The family's binders, outermost first, and this member's values of them.
  std::vector<std::pair<std::string, std::int32_t>> binders;
  bool votes = true;
  std::string silent_because;  // why it does not vote, when it does not
  std::vector<float> q;        // one per action, as the table holds it
};

// Where the arbiter came from, and what the checkpoint says of its training: the lines under
// the title.
struct Provenance {
  std::uint32_t version = 0;
  std::optional<TrainingRecord> training;
  bool arbiter_given = false;     // --arbiter
  std::uint64_t spec_reward = 0;  // the reward fingerprint of the spec explained
};

struct Explanation {
  std::vector<std::string> actions;
  std::vector<Voice> voices;
  ArbiterKind arbiter = ArbiterKind::greatest_mass;
  bool arbiter_recommended = true;
  std::vector<double> scores;      // the arbiter's combination per action
  std::vector<std::int32_t> best;  // the actions with the best score: one, or a tie
  // Nearest neighbor: per best action, the voices whose value for it is the score (none when
  // no voice votes).
  std::vector<std::vector<std::size_t>> deciders;
};

// The sensors that no --set gave, whole sensors by name when none of their slots was given.
std::string missing_slots(const analyzer::Model& model, const std::vector<bool>& given) {
  std::vector<std::string> names;
  for (const analyzer::Sensor& sensor : model.sensors) {
    std::vector<std::string> missing;
    for (std::int32_t k = 0; k < sensor.slot_count; ++k) {
      const auto slot = static_cast<std::size_t>(sensor.first_slot + k);
      if (!given[slot]) {
        missing.push_back(model.slots[slot].name);
      }
    }
    if (!sensor.dimensions.empty() &&
        static_cast<std::int32_t>(missing.size()) == sensor.slot_count) {
      names.push_back(fmt::format("{} (all {} elements)", sensor.name, sensor.slot_count));
    } else {
      names.insert(names.end(), missing.begin(), missing.end());
    }
  }
  // One line even for a large spec: the first few, then how many more.
  constexpr std::size_t shown = 8;
  std::string text = fmt::format(
      "{}",
      fmt::join(names.begin(),
                names.begin() + static_cast<std::ptrdiff_t>(std::min(shown, names.size())), ", "));
  if (names.size() > shown) {
    text += fmt::format(" and {} more", names.size() - shown);
  }
  return text;
}

// The state from the --set assignments; every slot must be given (a default value would
// explain a state the user did not ask about).
std::vector<std::int32_t> read_state(const analyzer::Model& model,
                                     const std::vector<std::string>& assignments) {
  std::vector<std::int32_t> observation;
  for (const analyzer::Slot& slot : model.slots) {
    observation.push_back(slot.domain.low);
  }
  std::vector<bool> given(model.slots.size(), false);
  for (const std::string& assignment : assignments) {
    for (analyzer::SlotId slot : apply_assignment(model, assignment, observation)) {
      given[static_cast<std::size_t>(slot)] = true;
    }
  }
  if (std::find(given.begin(), given.end(), false) != given.end()) {
    throw UsageError{
        fmt::format("missing --set for explain: {}; explain needs every sensor's value",
                    missing_slots(model, given))};
  }
  return observation;
}

Explanation explain(run_detail::Agent& agent, const analyzer::Model& model,
                    const analyzer::Decomposition& decomposition, Observation obs) {
  Explanation e;
  for (const analyzer::Action& a : model.actions) {
    e.actions.push_back(a.name);
  }
  e.arbiter = agent.config().arbiter;
  e.arbiter_recommended = e.arbiter == decomposition.recommended;
  for (std::size_t k = 0; k < agent.module_count(); ++k) {
    const ModuleRef& ref = agent.module(k);
    const std::int32_t index = agent.modules().module_index(ref.group, ref.member);
    const analyzer::Module& m = decomposition.modules[static_cast<std::size_t>(index)];
    Voice v;
    v.name = m.name;
    if (m.family >= 0) {
      const analyzer::Family& f = decomposition.families[static_cast<std::size_t>(m.family)];
      v.family = f.name;
      for (std::size_t a = 0; a < f.axes.size(); ++a) {
        v.binders.emplace_back(model.binders[static_cast<std::size_t>(f.axes[a].binder)].name,
                               f.value(m.member, a));
      }
    }
    // As the agent decides: a module whose latched achievement is true has nothing left to
    // learn and does not vote (ModularAgent::greedy).
    if (ref.achievement_slot >= 0 && obs[static_cast<std::size_t>(ref.achievement_slot)] != 0) {
      v.votes = false;
      v.silent_because = fmt::format(
          "achieved: {} is true", model.slots[static_cast<std::size_t>(ref.achievement_slot)].name);
    }
    const std::span<const float> q = agent.module_q_values(k, obs);
    v.q.assign(q.begin(), q.end());
    e.voices.push_back(std::move(v));
  }
  // Merged modules (docs/merging.md): each one with a row in this state and both constituents
  // learning votes instead of them, in creation order, as the agent resolves them.
  for (std::size_t j = 0; j < agent.merged_modules().size(); ++j) {
    const MergedModule& mm = agent.merged_modules()[j];
    Voice v;
    v.kind = "merged module";
    v.name = fmt::format("{} + {}", e.voices[mm.first].name, e.voices[mm.second].name);
    if (const float* row = agent.merged_q_values(j, obs)) {
      v.q.assign(row, row + e.actions.size());
      e.voices[mm.first].votes = e.voices[mm.second].votes = false;
      e.voices[mm.first].silent_because = e.voices[mm.second].silent_because =
          fmt::format("merged module {} votes for it", v.name);
    } else {
      v.votes = false;
      v.silent_because =
          "not active in this state (no row, a constituent achieved, or taken "
          "by an earlier merged module)";
      v.q.assign(e.actions.size(), 0.0f);
    }
    e.voices.push_back(std::move(v));
  }

  // The runtime's own combination, over the voting rows in module order: the scores the
  // agent's greedy choice compares, bit for bit.
  std::vector<const float*> rows;
  std::vector<std::size_t> voting;
  for (std::size_t k = 0; k < e.voices.size(); ++k) {
    if (e.voices[k].votes) {
      rows.push_back(e.voices[k].q.data());
      voting.push_back(k);
    }
  }
  e.scores.assign(e.actions.size(), 0.0);
  arbiter_scores(e.arbiter, rows, e.scores);
  const double top = *std::max_element(e.scores.begin(), e.scores.end());
  for (std::size_t a = 0; a < e.scores.size(); ++a) {
    if (e.scores[a] == top) {
      e.best.push_back(static_cast<std::int32_t>(a));
    }
  }
  if (e.arbiter == ArbiterKind::nearest_neighbor && !rows.empty()) {
    for (std::int32_t a : e.best) {
      std::vector<std::size_t> who;
      for (std::size_t k : voting) {
        if (double(e.voices[k].q[static_cast<std::size_t>(a)]) ==
            e.scores[static_cast<std::size_t>(a)]) {
          who.push_back(k);
        }
      }
      e.deciders.push_back(std::move(who));
    }
  }
  return e;
}

const char* combination_rule(ArbiterKind arbiter) {
  switch (arbiter) {
    case ArbiterKind::nearest_neighbor:
      return "the largest Q(a) of any voting module: the most confident module decides";
    case ArbiterKind::greatest_mass:
      return "the sum of the voting modules' Q(a)";
    case ArbiterKind::min_worst_loss:
      return "min over the voting modules of Q(a) - max_b Q(b): minus the worst loss a module "
             "suffers, 0 when no module loses";
  }
  return "";
}

// `-0.2500 #####|` or `0.5310 |##########`: a value and its bar on a shared axis, negative
// values to the left of it, scaled so that `scale` fills `width` characters.
std::string bar_line(const std::string& label, std::size_t label_width, double value,
                     double scale) {
  constexpr int width = 24;
  int length = 0;
  if (scale > 0 && std::isfinite(value)) {
    length = static_cast<int>(std::lround(std::fabs(value) / scale * width));
    length = std::min(length, width);
  }
  const std::string bar(static_cast<std::size_t>(length), '#');
  const std::string left = value < 0 ? bar : std::string();
  const std::string right = value < 0 ? std::string() : bar;
  return fmt::format("  {:<{}}  {:>11.4f}  {:>{}}|{}\n", label, label_width, value + 0.0, left,
                     width, right);
}

std::string voice_title(const Voice& v) {
  std::string title = fmt::format("{} {}", v.kind, v.name);
  if (!v.family.empty()) {
    title += fmt::format(" (family {}", v.family);
    for (const auto& [binder, value] : v.binders) {
      title += fmt::format(", {} = {}", binder, value);
    }
    title += ")";
  }
  return title;
}

std::string action_list(const Explanation& e, const std::vector<std::int32_t>& actions) {
  std::vector<std::string> names;
  for (std::int32_t a : actions) {
    names.push_back(e.actions[static_cast<std::size_t>(a)]);
  }
  return fmt::format("{}", fmt::join(names, ", "));
}

// The training record as the JSON form holds it: what the checkpoint says of its training.
Json training_json(const Provenance& p) {
  Json j;
  j["format_version"] = p.version;
  j["recorded"] = p.training.has_value();
  j["arbiter_source"] = p.arbiter_given ? "option" : p.training ? "checkpoint" : "recommended";
  if (!p.training) {
    return j;
  }
  const TrainingRecord& r = *p.training;
  j["arbiter"] = arbiter_name(r.arbiter);
  j["learner"] = learner_name(r.learner.kind);
  j["alpha"] =
      r.learner.step_size == StepSizeKind::inverse_visits ? Json("1/n") : Json(r.learner.alpha);
  j["gamma"] = r.learner.gamma;
  j["exploration"] = training_record_detail::exploration_text(r.exploration);
  j["merge"] = merge_record_names[static_cast<std::size_t>(r.merge)];
  j["relabel"] = r.relabel;
  j["replay"] = r.replay;
  j["approximate"] = r.approximate ? Json(*r.approximate) : Json();
  j["reward_fingerprint"] =
      r.reward_fingerprint ? Json(fmt::format("{:#x}", *r.reward_fingerprint)) : Json();
  // The values shown are the recorded reward's, which may not be this spec's.
  j["reward_differs"] =
      r.reward_fingerprint ? Json(*r.reward_fingerprint != p.spec_reward) : Json();
  j["spec_reward_fingerprint"] = fmt::format("{:#x}", p.spec_reward);
  return j;
}

// `arbiter   nearest_neighbor, recorded in the checkpoint` and the other settings it records,
// or what was assumed where it records none.
std::string provenance_lines(const Json& t, std::string_view arbiter) {
  const bool recorded = t["recorded"].get<bool>();
  const std::string source = t["arbiter_source"].get<std::string>();
  std::string out;
  if (!recorded) {
    return fmt::format(
        "arbiter   {}, {}: checkpoint format version {} does not record how it was trained\n",
        arbiter, source == "option" ? "from --arbiter" : "assumed the recommended one",
        t["format_version"].get<std::uint32_t>());
  }
  const std::string trained = t["arbiter"].get<std::string>();
  if (source == "checkpoint") {
    out = fmt::format("arbiter   {}, recorded in the checkpoint\n", arbiter);
  } else if (trained == arbiter) {
    out = fmt::format("arbiter   {}, from --arbiter, as the checkpoint records\n", arbiter);
  } else {
    out = fmt::format("arbiter   {}, from --arbiter; the checkpoint was trained with {}\n", arbiter,
                      trained);
  }
  const Json& alpha = t["alpha"];
  const Json& approximate = t["approximate"];
  const std::string exploration = t["exploration"].get<std::string>();
  out += fmt::format(
      "trained   learner {}, alpha {}, gamma {}, {}, merge {}, relabel {}, replay {}{}\n",
      t["learner"].get<std::string>(),
      alpha.is_string() ? alpha.get<std::string>() : fmt::format("{}", alpha.get<double>()),
      t["gamma"].get<double>(),
      exploration.rfind("Boltzmann", 0) == 0 ? exploration : "epsilon " + exploration,
      t["merge"].get<std::string>(), t["relabel"].get<bool>() ? "on" : "off",
      t["replay"].get<std::int32_t>(),
      approximate.is_null()     ? ""
      : approximate.get<bool>() ? ", approximate decomposition"
                                : ", exact decomposition");
  if (t["reward_differs"] == true) {
    out += fmt::format(
        "note      trained for another reward (reward fingerprint {}, this spec's is {}): the "
        "values shown were learned for that reward\n",
        t["reward_fingerprint"].get<std::string>(),
        t["spec_reward_fingerprint"].get<std::string>());
  }
  return out;
}

std::string text_form(const Explanation& e, const Json& head) {
  std::size_t label_width = 0;
  for (const std::string& a : e.actions) {
    label_width = std::max(label_width, a.size());
  }
  double q_scale = 0;
  std::size_t votes = 0;
  for (const Voice& v : e.voices) {
    votes += v.votes ? 1 : 0;
    for (float q : v.q) {
      if (std::isfinite(q)) {
        q_scale = std::max(q_scale, std::fabs(double(q)));
      }
    }
  }
  std::string out = fmt::format(
      "{}: checkpoint {} ({} agent steps), arbiter {}{}\n", head["task"].get<std::string>(),
      head["checkpoint"].get<std::string>(), head["agent_steps"].get<std::uint64_t>(),
      arbiter_name(e.arbiter), e.arbiter_recommended ? " (recommended)" : "");
  out += provenance_lines(head["training"], arbiter_name(e.arbiter));
  if (head["approximate"].get<bool>()) {
    out +=
        "approximate decomposition: fitted modules' values, never proved (docs/approximate.md)\n";
  }
  std::vector<std::string> state;
  for (const auto& [slot, value] : head["state"].items()) {
    state.push_back(
        fmt::format("{}={}", slot, value.is_string() ? value.get<std::string>() : value.dump()));
  }
  out += fmt::format("state     {}\n", fmt::join(state, " "));
  out += fmt::format(
      "modules   {} of {} vote; bars are Q-values to one scale, {} the widest, negative ones to "
      "the left of the axis\n",
      votes, e.voices.size(), fmt::format("{:.4f}", q_scale));
  for (const Voice& v : e.voices) {
    out += fmt::format("\n{}: {}\n", voice_title(v),
                       v.votes ? std::string("votes") : "does not vote, " + v.silent_because);
    for (std::size_t a = 0; a < e.actions.size(); ++a) {
      out += bar_line(e.actions[a], label_width, double(v.q[a]), q_scale);
    }
  }
  double score_scale = 0;
  for (double s : e.scores) {
    if (std::isfinite(s)) {
      score_scale = std::max(score_scale, std::fabs(s));
    }
  }
  out += fmt::format("\n{}: {}\n", arbiter_name(e.arbiter),
                     votes == 0 ? std::string("no module votes, so every action scores 0")
                                : std::string(combination_rule(e.arbiter)));
  for (std::size_t a = 0; a < e.actions.size(); ++a) {
    out += bar_line(e.actions[a], label_width, e.scores[a], score_scale);
  }
  if (e.best.size() == 1) {
    out += fmt::format("\ngreedy    {}", e.actions[static_cast<std::size_t>(e.best[0])]);
  } else {
    out += fmt::format("\ngreedy    a tie between {}: the agent draws one of them at random",
                       action_list(e, e.best));
  }
  out += "\n";
  for (std::size_t b = 0; b < e.deciders.size(); ++b) {
    std::vector<std::string> names;
    for (std::size_t k : e.deciders[b]) {
      names.push_back(e.voices[k].name);
    }
    out += fmt::format("decided   {0}: by {1}, whose Q({0}) is the score\n",
                       e.actions[static_cast<std::size_t>(e.best[b])], fmt::join(names, " and "));
  }
  return out;
}

Json json_form(const Explanation& e, Json head) {
  head["arbiter"] = arbiter_name(e.arbiter);
  head["arbiter_recommended"] = e.arbiter_recommended;
  head["actions"] = e.actions;
  Json voices = Json::array();
  for (const Voice& v : e.voices) {
    Json j;
    j["kind"] = v.kind;
    j["name"] = v.name;
    if (v.family.empty()) {
      j["family"] = nullptr;
    } else {
      // `binder` and `value` for a 1-D family's one binder (null with several); `binders[]`
      // for every family.
      Json binders = Json::array();
      for (const auto& [binder, value] : v.binders) {
        binders.push_back({{"name", binder}, {"value", value}});
      }
      const bool one = v.binders.size() == 1;
      j["family"] = {{"name", v.family},
                     {"binder", one ? Json(v.binders[0].first) : Json(nullptr)},
                     {"value", one ? Json(v.binders[0].second) : Json(nullptr)},
                     {"binders", binders}};
    }
    j["votes"] = v.votes;
    j["silent_because"] = v.votes ? Json() : Json(v.silent_because);
    Json q = Json::array();
    for (float value : v.q) {
      q.push_back(double(value));
    }
    j["q"] = q;
    voices.push_back(j);
  }
  head["modules"] = voices;
  Json combination;
  combination["arbiter"] = arbiter_name(e.arbiter);
  combination["rule"] = combination_rule(e.arbiter);
  combination["scores"] = e.scores;
  head["combination"] = combination;
  Json greedy;
  Json best = Json::array();
  for (std::int32_t a : e.best) {
    best.push_back(e.actions[static_cast<std::size_t>(a)]);
  }
  greedy["actions"] = best;
  greedy["tie"] = e.best.size() > 1;
  if (e.arbiter == ArbiterKind::nearest_neighbor) {
    Json decided = Json::array();
    for (std::size_t b = 0; b < e.deciders.size(); ++b) {
      Json names = Json::array();
      for (std::size_t k : e.deciders[b]) {
        names.push_back(e.voices[k].name);
      }
      decided.push_back(
          {{"action", e.actions[static_cast<std::size_t>(e.best[b])]}, {"modules", names}});
    }
    greedy["decided_by"] = decided;
  } else {
    greedy["decided_by"] = nullptr;
  }
  head["greedy"] = greedy;
  return head;
}

}  // namespace

int run_explain(const ExplainOptions& options) {
  // run's agent with run's defaults; only the arbiter matters to a greedy choice.
  AgentSettings settings;
  settings.arbiter = options.arbiter;
  settings.analysis = options.analysis;
  std::optional<Analyzed> analyzed = analyze_spec(options.spec, options.defines, settings.analysis);
  if (!analyzed) {
    return exit_spec_error;
  }
  // The fitted model for an approximate agent: its modules' rewards are the fitted tables.
  const analyzer::Model& model = analyzed->agent_model();
  const analyzer::Decomposition& decomposition = analyzed->decomposition;
  const std::vector<std::int32_t> state = read_state(model, options.assignments);

  // Merging whenever there are two modules, with room for any checkpoint's merged modules, so
  // that they load and vote.
  if (decomposition.modules.size() >= 2) {
    settings.merge = MergeMode::grow;
    settings.max_merged_states = 4'000'000'000ULL;
  }
  // The checkpoint's own arbiter and learner unless --arbiter says otherwise: the agent
  // explained is the one trained. Its other settings do not change a greedy choice.
  Provenance provenance;
  provenance.arbiter_given = options.arbiter.has_value();
  provenance.spec_reward = analyzer::reward_fingerprint(analyzed->spec.model);
  try {
    const CheckpointInfo info = read_checkpoint_info(options.load);
    provenance.version = info.version;
    provenance.training = info.training;
  } catch (const CheckpointError& e) {
    print_error(e.what());
    return exit_spec_error;
  }
  if (provenance.training) {
    if (!settings.arbiter) {
      settings.arbiter = provenance.training->arbiter;
    }
    settings.learner.kind = provenance.training->learner.kind;
  }
  check_agent_settings(settings);
  const AgentConfig config = agent_config(settings, decomposition.recommended);
  std::optional<run_detail::Agent> agent = run_detail::build_agent(
      model, decomposition, analyzer::observation_layout(model), config, options.spec, "");
  if (!agent) {
    return exit_spec_error;
  }
  if (const run_detail::LoadOutcome loaded = run_detail::load_checkpoint_into(
          *agent, options.load, *analyzed, run_detail::command_line_approximate);
      !loaded.info) {
    print_error(loaded.error);
    return exit_spec_error;
  }

  Json head;
  head["task"] = model.task;
  head["checkpoint"] = options.load;
  head["agent_steps"] = agent->steps();
  head["approximate"] = decomposition.approximation.enabled;
  head["training"] = training_json(provenance);
  Json values = Json::object();
  for (std::size_t s = 0; s < model.slots.size(); ++s) {
    const analyzer::Slot& slot = model.slots[s];
    switch (slot.domain.kind) {
      case analyzer::DomainKind::boolean:
        values[slot.name] = state[s] != 0;
        break;
      case analyzer::DomainKind::integer:
        values[slot.name] = state[s];
        break;
      case analyzer::DomainKind::enumeration:
        values[slot.name] = model.format_value(static_cast<analyzer::SlotId>(s), state[s]);
        break;
    }
  }
  head["state"] = values;
  const Explanation e = explain(*agent, model, decomposition, state);
  if (options.format == "json") {
    std::cout << json_form(e, head).dump(2) << "\n";
  } else {
    std::cout << text_form(e, head);
  }
  return exit_ok;
}

}  // namespace rewardc::driver
