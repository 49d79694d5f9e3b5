// Who is paid the constant terms (a step cost, a bonus), which no module holds: one module that
// sees the episode's end where there is one, so that the modules' rewards sum to the spec's on
// every transition; else every module, up to its goal or the end (payment_rules.hpp).
#include <algorithm>
#include <string>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

// A payer learns every transition up to the end and can tell from its own state when the end
// comes: it is no achievement (one stops learning at its goal, and the costs after it would go
// unpaid), no family member (each member would pay), and every slot the episode's end reads is
// among its sensors ('terminates never' reads none). Without a declared end no module can see
// it. The first such module in module order pays, so that k is counted once.
void Decomposer::choose_constant_payer() {
  result_.constant_payer = -1;
  if (result_.constant_offset == 0 || model_.termination_kind == Model::Termination::undeclared) {
    return;
  }
  for (std::size_t k = 0; k < result_.modules.size(); ++k) {
    const Module& m = result_.modules[k];
    if (m.achievement || m.family >= 0) {
      continue;
    }
    const bool sees_end = std::all_of(
        model_.termination_slots.begin(), model_.termination_slots.end(), [&](SlotId slot) {
          return std::any_of(m.sensors.begin(), m.sensors.end(),
                             [&](const SensorUse& use) { return use.slot == slot; });
        });
    if (sees_end) {
      result_.constant_payer = static_cast<std::int32_t>(k);
      return;
    }
  }
}

void Decomposer::warn_constants() {
  const std::string fate =
      result_.constant_payer >= 0
          ? fmt::format(
                "no module holds it: the agent pays it to module '{}' alone, on each "
                "step up to the episode's end, which that module sees",
                result_.modules[static_cast<std::size_t>(result_.constant_payer)].name)
          : "no module holds it: the agent pays it to every module on each step the module "
            "learns, up to its goal or the episode's end";
  for (auto& [span, head] : constant_warnings_) {
    warning(span, fmt::format("constant term: {}; {}", head, fate));
  }
  constant_warnings_.clear();
}

}  // namespace rewardc::analyzer::decompose_internal
