// Spec names as C++ identifiers: a name C++ reserves or uses, or one the generated header
// defines itself, is mangled by a fixed rule (docs/codegen.md), so users can predict it.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "analyzer/model/model.hpp"

namespace rewardc::codegen {

// `class` -> `class_`, `reward` -> `reward_`, `_Tmp` -> `rwd_9Tmp`, `a__b` -> `rwda_9_9b`.
// Two spec names may still meet (`class` and `class_`); the header generator refuses that.
std::string cpp_name(const std::string& name);

// `a::b` as given by --namespace: each part an identifier that C++ neither reserves nor uses (a
// CodegenError otherwise).
std::string checked_namespace(const std::string& text);

// One scope of generated names: two spec names that mangle to the same C++ name are an error.
class Scope {
 public:
  explicit Scope(std::string what) : what_(std::move(what)) {}
  // The C++ name of `name`; a CodegenError at `span` when another name of the scope has it.
  std::string add(const std::string& name, analyzer::Span span);

 private:
  std::string what_;
  std::map<std::string, std::string> seen_;
};

// The C++ names of a spec's declarations, each kind a scope of its own.
struct DeclarationNames {
  std::vector<std::string> sensors;
  std::vector<std::string> actions;
  std::vector<std::string> lets;
  std::vector<std::string> enums;  // per enumeration: the first sensor declared with it
  std::map<std::int32_t, analyzer::Span> enum_spans;  // that sensor's place, per enumeration
};

DeclarationNames declaration_names(const analyzer::Model& model);

}  // namespace rewardc::codegen
