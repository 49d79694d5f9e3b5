// The resolver: syntax tree in, Model out. Resolves names, evaluates constants, lays out
// sensors as slots, checks types and indices, and reports every error it finds.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "analyzer/model/model.hpp"
#include "grammar/diagnostics.hpp"

// Declared only: a caller passes the parser's tree through, and need not compile the tree's
// Boost variants for it (grammar/ast.hpp has the definition).
namespace rewardc::ast {
struct Spec;
}

namespace rewardc::analyzer {

// `-D NAME=VALUE` from the command line: replaces the value of the const NAME; `-D
// 'NAME={V0, V1, ...}'` (`is_array`) replaces every value of the const array NAME.
struct ConstOverride {
  ConstOverride() = default;
  ConstOverride(std::string name, double value) : name(std::move(name)), value(value) {}
  ConstOverride(std::string name, std::vector<double> values)
      : name(std::move(name)), is_array(true), values(std::move(values)) {}

  std::string name;
  double value = 0;
  bool is_array = false;
  std::vector<double> values;  // when is_array
};

// Returns the model when the spec has no errors; every error found is in `diagnostics`.
std::optional<Model> resolve(const ast::Spec& spec, const std::vector<ConstOverride>& overrides,
                             grammar::Diagnostics& diagnostics);

}  // namespace rewardc::analyzer
