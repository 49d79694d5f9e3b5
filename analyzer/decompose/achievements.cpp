// An achievement module stops voting once its latched goal is reached, which is only sound
// when its reward has exactly that shape; this recognizes it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

namespace {
// Static bool slots beyond this many are not tried: 2^k reward evaluations per action.
constexpr std::size_t max_static_slots = 12;
}  // namespace

// c * [s], c > 0, over a latched bool s: zero while s is false, c once it is true, whatever
// the action; or c * became(s), paid once (below). Or, with static slots P beside s (constant
// within an episode: `present[i] * visited[i]`), zero while s is false and c(P) >= 0 once it is
// true, whatever the action, with c(P) > 0 for some P: within an episode P does not change, so
// after s the module's reward is the same on every step whatever the agent does, and it has nothing
// left to decide.
void Decomposer::find_achievement(Module& m) {
  std::optional<SlotId> latched;
  std::vector<SlotId> fixed;
  for (SlotId s : m.reward_slots) {
    const Slot& slot = model_.slots[static_cast<std::size_t>(s)];
    const Sensor& sensor = model_.sensors[static_cast<std::size_t>(slot.sensor)];
    if (slot.domain.kind != DomainKind::boolean) {
      return;
    }
    if (sensor.latched) {
      if (latched) {
        return;
      }
      latched = s;
    } else if (sensor.is_static) {
      fixed.push_back(s);
    } else {
      return;
    }
  }
  if (!latched || fixed.size() > max_static_slots) {
    return;
  }
  std::int32_t actions = m.reads_action ? static_cast<std::int32_t>(model_.actions.size()) : 1;
  auto i = static_cast<std::size_t>(*latched);
  // Paid once (`c * became(s)`): the module reads s on the previous observation too, and pays
  // c(P) on the transition that sets s, nothing before and nothing after (s stays true: a
  // transition from true to false cannot happen). Static slots read through prev have the
  // same value before and after, so the previous observation is the reached one but for s.
  const bool once = !m.previous_slots.empty();
  std::vector<std::int32_t> previous = lowest_;
  auto value = [&](std::int32_t before, std::int32_t after, std::int32_t a) {
    lowest_[i] = after;
    if (!once) {
      return evaluator_->module(m, lowest_, a);
    }
    previous = lowest_;
    previous[i] = before;
    return evaluator_->module(m, lowest_, a, previous);
  };
  bool pays = false;
  bool shaped = true;
  const std::uint64_t assignments = std::uint64_t{1} << fixed.size();
  for (std::uint64_t p = 0; p < assignments && shaped; ++p) {
    for (std::size_t k = 0; k < fixed.size(); ++k) {
      lowest_[static_cast<std::size_t>(fixed[k])] = static_cast<std::int32_t>((p >> k) & 1);
    }
    std::optional<double> c;
    for (std::int32_t a = 0; a < actions; ++a) {
      const double off = value(0, 0, a);
      const double on = once ? value(0, 1, a) : value(1, 1, a);
      const double after = once ? value(1, 1, a) : 0.0;
      lowest_[i] = 0;
      // Without static slots the goal must pay (c > 0); with them some P may pay nothing.
      if (off != 0 || after != 0 || !(on >= 0) || (fixed.empty() && !(on > 0)) || (c && *c != on)) {
        shaped = false;
        break;
      }
      c = on;
      pays = pays || on > 0;
    }
  }
  for (SlotId s : fixed) {
    lowest_[static_cast<std::size_t>(s)] = 0;
  }
  lowest_[i] = 0;
  if (!shaped || !pays) {
    return;
  }
  m.achievement = true;
  m.achievement_slot = *latched;
  m.achievement_pays_once = once;
}

void Decomposer::unify_family_achievements() {
  for (const Family& family : result_.families) {
    if (family.size == 0) {
      continue;
    }
    const auto first = static_cast<std::size_t>(family.first_module);
    const auto members = static_cast<std::size_t>(family.size);
    std::vector<std::string> refused;
    std::size_t achieving = 0;
    for (std::size_t m = 0; m < members; ++m) {
      const Module& module = result_.modules[first + m];
      if (module.achievement) {
        ++achieving;
      } else {
        std::string binders;
        for (std::size_t a = 0; a < family.axes.size(); ++a) {
          binders +=
              fmt::format("{}{} = {}", a == 0 ? "" : ", ",
                          model_.binders[static_cast<std::size_t>(family.axes[a].binder)].name,
                          family.value(static_cast<std::int64_t>(m), a));
        }
        refused.push_back(binders);
      }
    }
    if (achieving == 0 || achieving == members) {
      continue;
    }
    const std::string why = fmt::format(
        "{} of its {} members {} not one (for {}: the reward is not 0 until its latched sensor is "
        "true and then the same amount >= 0 whatever the action, nor that amount paid once, on "
        "the transition that sets it), and a family's members share one kind, so none is one",
        refused.size(), members, refused.size() == 1 ? "is" : "are", fmt::join(refused, "; "));
    for (std::size_t m = 0; m < members; ++m) {
      Module& module = result_.modules[first + m];
      module.achievement = false;
      module.achievement_slot = -1;
      module.achievement_pays_once = false;
      module.achievement_refusal = why;
    }
  }
}

}  // namespace rewardc::analyzer::decompose_internal
