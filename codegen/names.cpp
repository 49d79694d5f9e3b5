#include "codegen/names.hpp"

#include <algorithm>
#include <array>
#include <string_view>

namespace rewardc::codegen {

namespace {

// C++20 keywords and alternative tokens, plus the names the generated header defines in a
// task's namespace and in its Observation: a spec name equal to one of these gets a `_`.
constexpr std::array<std::string_view, 125> taken = {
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
    "detail", "enums", "action_names", "std", "rewardc", "obs_", "data",
    // common macros and names a header must not shadow
    "assert", "errno", "NULL", "EOF", "stdin", "stdout", "stderr", "main"};

// Names C++ reserves for the implementation: a leading underscore (at namespace scope, which
// is where most generated names live) or two underscores anywhere.
bool reserved(const std::string& name) {
  return (!name.empty() && name[0] == '_') || name.find("__") != std::string::npos;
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

}  // namespace rewardc::codegen
