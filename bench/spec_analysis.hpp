// The benchmarks' way into the compiler: read an example spec, run the front end and the
// decomposition in-process, as `rewardc analyze` does, and fail loudly on any error.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::bench {

inline std::string example_path(const std::string& name) {
  return std::string(REWARDC_SOURCE_DIR) + "/examples/" + name;
}

// A benchmark of a spec that does not load measures nothing: stop the program.
[[noreturn]] inline void fail(const std::string& what) {
  std::fprintf(stderr, "bench: %s\n", what.c_str());
  std::exit(1);
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    fail("cannot read " + path);
  }
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

inline analyzer::Model front_end(const grammar::SourceFile& file,
                                 const std::vector<analyzer::ConstOverride>& overrides) {
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Model> model;
  if (std::optional<ast::Spec> spec = grammar::parse(file, diagnostics)) {
    model = analyzer::resolve(*spec, overrides, diagnostics);
  }
  if (!model) {
    fail(file.name() + " does not resolve:\n" + grammar::format_diagnostics(file, diagnostics));
  }
  return std::move(*model);
}

inline analyzer::Decomposition decompose(const grammar::SourceFile& file,
                                         const analyzer::Model& model) {
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Decomposition> decomposition =
      analyzer::decompose(model, analyzer::DecomposeOptions{}, diagnostics);
  if (!decomposition) {
    fail(file.name() + " does not decompose:\n" + grammar::format_diagnostics(file, diagnostics));
  }
  return std::move(*decomposition);
}

// Everything the dynamic agent and the reports need, kept together because the module set
// and the reports hold references into the model and the decomposition.
struct SpecAnalysis {
  grammar::SourceFile source;
  analyzer::Model model;
  analyzer::Decomposition decomposition;
};

inline SpecAnalysis analyze_example(const std::string& name,
                                    const std::vector<analyzer::ConstOverride>& overrides = {}) {
  grammar::SourceFile source(name, read_text(example_path(name)));
  analyzer::Model model = front_end(source, overrides);
  analyzer::Decomposition decomposition = decompose(source, model);
  return {std::move(source), std::move(model), std::move(decomposition)};
}

}  // namespace rewardc::bench
