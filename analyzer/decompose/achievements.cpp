// An achievement module stops voting once its latched goal is reached, which is only sound
// when its reward has exactly that shape; this recognizes it.
#include <optional>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

// c * [s], c > 0, over a latched bool s: zero while s is false, c once it is true, whatever
// the action.
void Decomposer::find_achievement(Module& m) {
  if (m.reward_slots.size() != 1) {
    return;
  }
  SlotId s = m.reward_slots[0];
  const Slot& slot = model_.slots[static_cast<std::size_t>(s)];
  const Sensor& sensor = model_.sensors[static_cast<std::size_t>(slot.sensor)];
  if (!sensor.latched || slot.domain.kind != DomainKind::boolean) {
    return;
  }
  std::int32_t actions = m.reads_action ? static_cast<std::int32_t>(model_.actions.size()) : 1;
  std::optional<double> c;
  auto i = static_cast<std::size_t>(s);
  for (std::int32_t a = 0; a < actions; ++a) {
    lowest_[i] = 0;
    double off = evaluator_->module(m, lowest_, a);
    lowest_[i] = 1;
    double on = evaluator_->module(m, lowest_, a);
    lowest_[i] = 0;
    if (off != 0 || !(on > 0) || (c && *c != on)) {
      return;
    }
    c = on;
  }
  m.achievement = true;
  m.achievement_slot = s;
}

}  // namespace rewardc::analyzer::decompose_internal
