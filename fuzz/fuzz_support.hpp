// What the fuzz targets share: the pipeline a spec goes through, stage by stage, in-process,
// as `rewardc check`, `analyze` and `compile` run it. Every stage may refuse the input with
// diagnostics; a crash, a sanitizer report, a hang or an escaped exception is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/model/model.hpp"
#include "analyzer/model/resolve.hpp"
#include "analyzer/report/report.hpp"
#include "codegen/header.hpp"
#include "grammar/diagnostics.hpp"
#include "grammar/parse.hpp"

namespace rewardc::fuzz {

enum class Stage { check, analyze, compile };

// Runs one input through the phases up to `last`. Formats the diagnostics as a user would see
// them, so that the printer (spans, carets, line table) is fuzzed with every phase.
inline void run_pipeline(const std::uint8_t* data, std::size_t size, Stage last) {
  grammar::SourceFile file("fuzz.rwd", std::string(reinterpret_cast<const char*>(data), size));
  grammar::Diagnostics diagnostics;
  std::optional<ast::Spec> spec = grammar::parse(file, diagnostics);
  std::optional<analyzer::Model> model;
  if (spec) {
    model = analyzer::resolve(*spec, {}, diagnostics);
  }
  grammar::format_diagnostics(file, diagnostics);
  if (!model || last == Stage::check) {
    return;
  }
  grammar::Diagnostics analysis;
  std::optional<analyzer::Decomposition> decomposition =
      analyzer::decompose(*model, analyzer::DecomposeOptions{}, analysis);
  grammar::format_diagnostics(file, analysis);
  // A failed verification is reported to the user as an internal error, not a crash; to the
  // fuzzer it is a finding like any other broken invariant.
  for (const grammar::Diagnostic& diagnostic : analysis.all()) {
    if (diagnostic.message.rfind("internal error", 0) == 0) {
      std::fprintf(stderr, "%s\n", grammar::format_diagnostic(file, diagnostic).c_str());
      std::abort();
    }
  }
  if (!decomposition) {
    return;
  }
  if (last == Stage::analyze) {
    analyzer::report_text(*model, *decomposition, file);
    analyzer::report_json(*model, *decomposition, file);
    analyzer::report_dot(*model, *decomposition, file);
    return;
  }
  codegen::HeaderOptions options;
  options.source_name = file.name();
  try {
    codegen::generate_header(*model, *decomposition, options);
  } catch (const codegen::CodegenError& error) {
    // A spec the generator refuses with a message, as `rewardc compile` reports it.
    if (error.span) {
      grammar::Diagnostics failure;
      failure.error(*error.span, error.what());
      grammar::format_diagnostics(file, failure);
    }
  }
}

}  // namespace rewardc::fuzz
