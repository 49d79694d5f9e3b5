// Which arbiter combines the modules' values well depends on their rewards' signs, so the
// analysis recommends one (the user may override it) and explains why.
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

// Only a proved negative reward recommends greatest mass: an interval enclosure that reaches
// below 0 may be wider than the true range (a square's enclosure, say), so such a module's sign
// is undecided and the reason says so.
void Decomposer::recommend_arbiter() {
  const Module* negative = nullptr;
  const Module* undecided = nullptr;
  for (const Module& m : result_.modules) {
    const double low = range_exact(m) ? m.reward_low : m.seen_low;
    if (proved_negative(m) &&
        (negative == nullptr ||
         low < (range_exact(*negative) ? negative->reward_low : negative->seen_low))) {
      negative = &m;
    }
    // An enclosure that reaches below 0 where no reward below 0 was seen proves nothing.
    if (m.reward_low < 0 && !proved_negative(m) && undecided == nullptr) {
      undecided = &m;
    }
  }
  auto name_of = [&](const Module& m) {
    return m.family >= 0 ? result_.families[static_cast<std::size_t>(m.family)].name : m.name;
  };
  if (negative == nullptr && undecided != nullptr) {
    result_.recommended = ArbiterKind::nearest_neighbor;
    result_.arbiter_reason = fmt::format(
        "no module's reward is proved negative (module '{}''s rewards lie in the interval "
        "enclosure {} .. {}, which may be wider than the true range, and none below 0 was "
        "seen), so "
        "nearest neighbor, which takes the maximum of the modules' values, is recommended (the "
        "paper's section 5.4); if that module does pay penalties, greatest mass sums them "
        "(--arbiter greatest_mass)",
        name_of(*undecided), undecided->reward_low, undecided->reward_high);
  } else if (negative == nullptr) {
    result_.recommended = ArbiterKind::nearest_neighbor;
    result_.arbiter_reason =
        "every module's reward is non-negative, so the module with the most to gain should "
        "decide: nearest neighbor takes the maximum of the modules' values (the paper's "
        "section 5.4)";
  } else {
    const std::string name = name_of(*negative);
    result_.recommended = ArbiterKind::greatest_mass;
    const std::string down_to =
        range_exact(*negative)
            ? fmt::format("down to {}", negative->reward_low)
            : fmt::format("{} at one of its states; its interval enclosure reaches down to {}",
                          negative->seen_low, negative->reward_low);
    result_.arbiter_reason = fmt::format(
        "module '{}' has negative rewards ({}): under a maximum over modules its penalties "
        "never win, so greatest mass, which sums the modules' values, is recommended (the "
        "paper's section 5.4)",
        name, down_to);
  }
  result_.arbiter = options_.arbiter.value_or(result_.recommended);
  result_.arbiter_overridden = options_.arbiter.has_value();
}

}  // namespace rewardc::analyzer::decompose_internal
