#include "codegen/header.hpp"

#include <fmt/format.h>

#include "analyzer/decompose/residual_regions.hpp"
#include "codegen/header_writer.hpp"
#include "codegen/names.hpp"

namespace rewardc::codegen {

std::string generate_header(const analyzer::Model& model,
                            const analyzer::Decomposition& decomposition,
                            const HeaderOptions& options) {
  HeaderContext h(model, decomposition, options);
  // Checked in this order, so that a spec with several problems reports the same one first.
  h.ns = options.name_space.empty() ? cpp_name(model.task) : checked_namespace(options.name_space);
  if (decomposition.modules.empty()) {
    throw CodegenError(model.task_span,
                       "the reward is constant: no module has anything to learn, so there "
                       "is no agent to generate");
  }
  h.names = declaration_names(model);
  h.residual_pairs = analyzer::residual_pair_regions(decomposition);

  std::string out;
  write_header_preamble(h, out);
  out += fmt::format("namespace {} {{\n\n", h.ns);
  write_task_constants(h, out);
  write_detail_namespace(h, out);
  write_observation_class(h, out);
  const std::vector<ModuleGroup> groups = write_module_structs(h, out);
  write_agent_glue(h, groups, out);
  write_residual_data(h, out);
  write_dispatchers(h, groups, out);
  out += fmt::format("}}  // namespace {}\n", h.ns);
  return out;
}

}  // namespace rewardc::codegen
