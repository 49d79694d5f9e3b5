// The code generator: a Decomposition in, the text of one self-contained C++ header out, with
// the modules as compile-time types for the runtime's ModularAgent.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "rewardc/learner.hpp"

namespace rewardc::codegen {

struct HeaderOptions {
  std::string name_space;                         // empty: the task's name
  LearnerKind learner = LearnerKind::q_learning;  // the default configuration's
  std::string source_name;                        // the spec's name, for the header's first comment
  bool relabel = false;                           // the default configuration relabels (--relabel)
  std::int32_t replay = 0;                        // the default configuration's (--replay)
  std::string generator = "rewardc";
};

// A spec the generator cannot write as C++ (two names that mangle alike, an over-long
// split term), with the place in the spec when there is one.
struct CodegenError : std::runtime_error {
  CodegenError(std::optional<analyzer::Span> where, const std::string& message)
      : std::runtime_error(message), span(where) {}
  std::optional<analyzer::Span> span;
};

std::string generate_header(const analyzer::Model& model,
                            const analyzer::Decomposition& decomposition,
                            const HeaderOptions& options);

}  // namespace rewardc::codegen
