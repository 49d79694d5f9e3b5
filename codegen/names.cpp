#include "codegen/names.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <string_view>

#include <fmt/format.h>

#include "codegen/header.hpp"

namespace rewardc::codegen {

namespace {

// C++20 keywords and alternative tokens, plus the names the generated header defines in a
// task's namespace and in its Observation: a spec name equal to one of these gets a `_`.
constexpr std::array<std::string_view, 127> taken = {
    "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
    "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept",
    "const", "consteval", "constexpr", "constinit", "const_cast", "continue", "co_await",
    "co_return", "co_yield", "decltype", "default", "delete", "do", "double", "dynamic_cast",
    "else", "enum", "explicit", "export", "extern", "false", "float", "for", "friend", "goto", "if",
    "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq", "nullptr",
    "operator", "or", "or_eq", "private", "protected", "public", "register", "reinterpret_cast",
    "requires", "return", "short", "signed", "sizeof", "static", "static_assert", "static_cast",
    "struct", "switch", "template", "this", "thread_local", "throw", "true", "try", "typedef",
    "typeid", "typename", "union", "unsigned", "using", "virtual", "void", "volatile", "wchar_t",
    "while", "xor", "xor_eq", "final", "override", "import", "module",
    // the generated header's own names
    "Observation", "Action", "Agent", "Modules", "Task", "layout", "reward", "module_reward",
    "default_config", "sensor_count", "slot_count", "action_count", "module_count", "fingerprint",
    "reward_fingerprint", "training_record", "detail", "enums", "action_names", "std", "rewardc",
    "obs_", "data",
    // common macros and names a header must not shadow
    "assert", "errno", "NULL", "EOF", "stdin", "stdout", "stderr", "main"};

// Names C++ reserves for the implementation: a leading underscore (at namespace scope, which
// is where most generated names live) or two underscores anywhere.
bool reserved(const std::string& name) {
  return (!name.empty() && name[0] == '_') || name.find("__") != std::string::npos;
}

bool is_identifier(const std::string& text) {
  if (text.empty() || !(std::isalpha(static_cast<unsigned char>(text[0])) || text[0] == '_')) {
    return false;
  }
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

}  // namespace

std::string cpp_name(const std::string& name) {
  if (reserved(name)) {
    // Every `_` becomes `_9` behind the prefix `rwd`: no `__` is left, nothing begins with an
    // underscore, and the escape reads back, so two reserved names stay distinct.
    std::string result = "rwd";
    for (char c : name) {
      result += c;
      if (c == '_') {
        result += '9';
      }
    }
    return result;
  }
  if (std::find(taken.begin(), taken.end(), name) != taken.end()) {
    return name + "_";
  }
  return name;
}

std::string checked_namespace(const std::string& text) {
  std::size_t start = 0;
  while (true) {
    std::size_t end = text.find("::", start);
    std::string part = text.substr(start, end == std::string::npos ? end : end - start);
    if (!is_identifier(part) || cpp_name(part) != part) {
      throw CodegenError(std::nullopt,
                         fmt::format("--namespace {}: '{}' is not a C++ identifier that a "
                                     "namespace may use",
                                     text, part));
    }
    if (end == std::string::npos) {
      return text;
    }
    start = end + 2;
  }
}

std::string Scope::add(const std::string& name, analyzer::Span span) {
  std::string mangled = cpp_name(name);
  auto [it, fresh] = seen_.emplace(mangled, name);
  if (!fresh && it->second != name) {
    throw CodegenError(span, fmt::format("{} '{}' and '{}' both become '{}' in C++; rename one",
                                         what_, it->second, name, mangled));
  }
  return mangled;
}

DeclarationNames declaration_names(const analyzer::Model& model) {
  DeclarationNames names;
  Scope sensors("sensors");
  for (const analyzer::Sensor& s : model.sensors) {
    names.sensors.push_back(sensors.add(s.name, s.span));
  }
  Scope actions("actions");
  for (const analyzer::Action& a : model.actions) {
    names.actions.push_back(actions.add(a.name, a.span));
  }
  Scope lets("lets");
  for (const analyzer::Let& l : model.lets) {
    names.lets.push_back(lets.add(l.name, l.span));
  }
  names.enums.assign(model.enumerations.size(), "");
  for (std::size_t s = 0; s < model.sensors.size(); ++s) {
    const analyzer::Domain& domain = model.sensors[s].domain;
    if (domain.kind == analyzer::DomainKind::enumeration &&
        names.enums[static_cast<std::size_t>(domain.enumeration)].empty()) {
      names.enums[static_cast<std::size_t>(domain.enumeration)] = names.sensors[s];
      names.enum_spans.emplace(domain.enumeration, model.sensors[s].span);
    }
  }
  return names;
}

}  // namespace rewardc::codegen
