#include "driver/commands.hpp"

#include <charconv>
#include <iostream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/report/report.hpp"
#include "codegen/header.hpp"
#include "driver/observation_input.hpp"
#include "driver/output_file.hpp"
#include "driver/run_options.hpp"
#include "driver/spec_input.hpp"
#include "grammar/diagnostics.hpp"

namespace rewardc::driver {

int run_check(const CheckOptions& options) {
  std::optional<analyzer::Model> model = load_model(options.spec, options.defines);
  if (!model) {
    return exit_spec_error;
  }
  std::cout << fmt::format("{}: {} sensor{}, {} slot{}, {} action{}\n", model->task,
                           model->sensors.size(), model->sensors.size() == 1 ? "" : "s",
                           model->slots.size(), model->slots.size() == 1 ? "" : "s",
                           model->actions.size(), model->actions.size() == 1 ? "" : "s");
  return exit_ok;
}

int run_eval(const EvalOptions& options) {
  std::optional<analyzer::Model> model = load_model(options.spec, options.defines);
  if (!model) {
    return exit_spec_error;
  }
  std::vector<std::int32_t> observation;
  for (const analyzer::Slot& slot : model->slots) {
    observation.push_back(slot.domain.low);
  }
  for (const std::string& assignment : options.assignments) {
    apply_assignment(*model, assignment, observation);
  }
  std::int32_t action = 0;
  if (!options.action.empty()) {
    std::optional<std::int32_t> found = model->find_action(options.action);
    if (!found) {
      std::vector<std::string> names;
      for (const auto& a : model->actions) {
        names.push_back(a.name);
      }
      std::string message = fmt::format("--action {}: unknown action", options.action);
      message += grammar::did_you_mean(options.action, names);
      throw UsageError{message};
    }
    action = *found;
  }
  std::vector<std::int32_t> previous = observation;
  for (const std::string& assignment : options.previous) {
    apply_assignment(*model, assignment, previous, "--prev");
  }
  analyzer::Evaluator evaluator(*model);
  double reward = evaluator.reward(observation, action, previous);
  if (options.format == "json") {
    nlohmann::ordered_json out;
    out["task"] = model->task;
    out["action"] = model->actions[static_cast<std::size_t>(action)].name;
    // A slot's value as JSON: bools as bools, integers as numbers, members by name.
    auto value_json = [&](std::size_t s, std::int32_t value) -> nlohmann::ordered_json {
      switch (model->slots[s].domain.kind) {
        case analyzer::DomainKind::boolean:
          return value != 0;
        case analyzer::DomainKind::integer:
          return value;
        case analyzer::DomainKind::enumeration:
          break;
      }
      return model->format_value(static_cast<analyzer::SlotId>(s), value);
    };
    nlohmann::ordered_json sensors = nlohmann::ordered_json::object();
    for (std::size_t s = 0; s < model->slots.size(); ++s) {
      sensors[model->slots[s].name] = value_json(s, observation[s]);
    }
    out["observation"] = sensors;
    if (!options.previous.empty()) {
      nlohmann::ordered_json before = nlohmann::ordered_json::object();
      for (std::size_t s = 0; s < model->slots.size(); ++s) {
        if (previous[s] != observation[s]) {
          before[model->slots[s].name] = value_json(s, previous[s]);
        }
      }
      out["previous_differs"] = before;
    }
    out["reward"] = reward + 0.0;
    std::cout << out.dump(2) << "\n";
  } else {
    std::cout << fmt::format("{}\n", reward + 0.0);  // -0 prints as 0
  }
  return exit_ok;
}

int run_analyze(const AnalyzeOptions& options) {
  check_output_is_not_input(options.output, {options.spec});
  std::optional<Analyzed> analyzed = analyze_spec(options.spec, options.defines, options.analysis);
  if (!analyzed) {
    return exit_spec_error;
  }
  const LoadedSpec* spec = &analyzed->spec;
  const analyzer::Model& model = analyzed->agent_model();
  const analyzer::Decomposition* decomposition = &analyzed->decomposition;
  std::string text;
  if (options.format == "json") {
    text = analyzer::report_json(model, *decomposition, spec->source);
  } else if (options.format == "dot") {
    text = analyzer::report_dot(model, *decomposition, spec->source);
  } else {
    text = analyzer::report_text(model, *decomposition, spec->source);
  }
  return write_output(options.output, text) ? exit_ok : exit_spec_error;
}

int run_compile(const CompileOptions& options) {
  check_output_is_not_input(options.output, {options.spec});
  // The default configuration's settings, as run checks them.
  AgentSettings settings;
  settings.learner.kind = options.learner;
  settings.relabel = options.relabel;
  settings.replay = options.replay;
  check_agent_settings(settings);
  std::optional<Analyzed> analyzed = analyze_spec(options.spec, options.defines, options.analysis);
  if (!analyzed) {
    return exit_spec_error;
  }
  const LoadedSpec* spec = &analyzed->spec;
  const analyzer::Decomposition* decomposition = &analyzed->decomposition;
  if (const std::optional<SettingError> error = check_settings(settings, *decomposition)) {
    print_error(setting_message(*error, settings, command_line_spelling));
    return exit_spec_error;
  }
  codegen::HeaderOptions header_options;
  header_options.name_space = options.name_space;
  header_options.learner = options.learner;
  header_options.relabel = options.relabel;
  header_options.replay = options.replay;
  header_options.source_name = spec->source.name();
  std::string header;
  try {
    header = codegen::generate_header(analyzed->agent_model(), *decomposition, header_options);
  } catch (const codegen::CodegenError& e) {
    if (!e.span) {
      throw UsageError{e.what()};  // an option the header cannot honour
    }
    grammar::Diagnostics failure;
    failure.error(*e.span, e.what());
    std::cerr << grammar::format_diagnostics(spec->source, failure);
    return exit_spec_error;
  }
  return write_output(options.output, header) ? exit_ok : exit_spec_error;
}

}  // namespace rewardc::driver
