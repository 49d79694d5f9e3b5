// The header generator's sections, one file each (named after what it writes), and what they share;
// header.cpp calls them in the header's order. Internal to codegen.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/residual_regions.hpp"
#include "analyzer/model/model.hpp"
#include "codegen/expression_emitter.hpp"
#include "codegen/header.hpp"
#include "codegen/names.hpp"

namespace rewardc::codegen {

// What the sections read, filled in before the first one. One emitter serves them all: it
// indexes the model's lets and nodes once, when it is built.
struct HeaderContext {
  HeaderContext(const analyzer::Model& model_in, const analyzer::Decomposition& d_in,
                const HeaderOptions& options_in)
      : model(model_in), d(d_in), options(options_in), emitter(model_in, d_in.pin_values) {}

  const analyzer::Model& model;
  const analyzer::Decomposition& d;
  const HeaderOptions& options;
  ExpressionEmitter emitter;
  std::string ns;  // the namespace, checked
  DeclarationNames names;
  std::vector<analyzer::ResidualPairRegion> residual_pairs;
};

// One module struct and the modules it serves: a lone module, a whole family, or one member of a
// family whose members differ in shape.
struct ModuleGroup {
  std::string type;
  std::size_t first = 0;
  std::size_t size = 1;
  bool reads_previous = false;  // its reward takes the observation before the transition first
};

// The sections, in the header's order: write_X in X.cpp (write_module_structs in
// module_struct.cpp). Each appends its text to `out`.
void write_header_preamble(const HeaderContext& h, std::string& out);
void write_task_constants(const HeaderContext& h, std::string& out);
void write_detail_namespace(HeaderContext& h, std::string& out);
void write_observation_class(const HeaderContext& h, std::string& out);
std::vector<ModuleGroup> write_module_structs(HeaderContext& h, std::string& out);
void write_agent_glue(HeaderContext& h, const std::vector<ModuleGroup>& groups, std::string& out);
void write_residual_data(const HeaderContext& h, std::string& out);
void write_dispatchers(HeaderContext& h, const std::vector<ModuleGroup>& groups, std::string& out);

// A module struct's reward_range(m), for `first` alone or the family starting there
// (reward_range.cpp).
std::string reward_range_code(HeaderContext& h, std::size_t first, const analyzer::Family* family);

inline std::string string_literal(const std::string& text) {
  return "\"" + text + "\"";  // spec names are identifiers and digits: nothing to escape
}

}  // namespace rewardc::codegen
