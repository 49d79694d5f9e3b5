// Spec names as C++ identifiers: a name C++ reserves or uses, or one the generated header
// defines itself, is mangled by a fixed rule (docs/codegen.md), so users can predict it.
#pragma once

#include <string>

namespace rewardc::codegen {

// `class` -> `class_`, `reward` -> `reward_`, `_Tmp` -> `rwd_9Tmp`, `a__b` -> `rwda_9_9b`.
// Two spec names may still meet (`class` and `class_`); the header generator refuses that.
std::string cpp_name(const std::string& name);

}  // namespace rewardc::codegen
