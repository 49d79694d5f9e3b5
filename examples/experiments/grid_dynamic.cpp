// Figure 1's modular agent for any N: the runtime's ModularAgent over analyzer::DynamicModules,
// the decomposition of examples/gridworld_latched.rwd with -D N interpreted. It learns bit for bit
// as the generated agent does (tests/codegen; the experiments' smoke test checks it again here).
#include <mutex>
#include <optional>
#include <stdexcept>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/dynamic/dynamic_modules.hpp"
#include "analyzer/model/resolve.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"
#include "grammar/source_file.hpp"
#include "grid_spec.hpp"
#include "grid_task.hpp"
#include "rewardc/modular_agent.hpp"

namespace rewardc::experiments {

GridOutcome train_dynamic_grid(const GridSetup& setup, AgentConfig config) {
  grammar::SourceFile file("gridworld_latched.rwd", grid_spec_text);
  grammar::Diagnostics diagnostics;
  std::optional<ast::Spec> spec = grammar::parse(file, diagnostics);
  std::optional<analyzer::Model> model;
  if (spec) {
    model = analyzer::resolve(*spec, {{"N", double(setup.goals)}, {"SIZE", double(setup.size)}},
                              diagnostics);
  }
  std::optional<analyzer::Decomposition> decomposition;
  if (model) {
    decomposition = analyzer::decompose(*model, {}, diagnostics);
  }
  if (!decomposition) {
    throw std::runtime_error("examples/gridworld_latched.rwd does not analyze:\n" +
                             grammar::format_diagnostics(file, diagnostics));
  }
  const FixedGoalGrid grid = make_grid(setup);
  ModularAgent<analyzer::DynamicModules> agent(analyzer::DynamicModules(*model, *decomposition),
                                               grid.layout(), config);
  return train_to_criterion(agent, setup);
}

}  // namespace rewardc::experiments
