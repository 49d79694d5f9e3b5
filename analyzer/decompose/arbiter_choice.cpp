// Which arbiter combines the modules' values well depends on their rewards' signs, so the
// analysis recommends one (the user may override it) and explains why.
#include <optional>
#include <string>
#include <string_view>

#include <fmt/format.h>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

void Decomposer::recommend_arbiter() {
  const Module* negative = nullptr;
  for (const Module& m : result_.modules) {
    if (m.reward_low < 0 && (negative == nullptr || m.reward_low < negative->reward_low)) {
      negative = &m;
    }
  }
  if (negative == nullptr) {
    result_.recommended = ArbiterKind::nearest_neighbor;
    result_.arbiter_reason =
        "every module's reward is non-negative, so the module with the most to gain should "
        "decide: nearest neighbor takes the maximum of the modules' values (the paper's "
        "section 5.4)";
  } else {
    std::string name = negative->family >= 0
                           ? result_.families[static_cast<std::size_t>(negative->family)].name
                           : negative->name;
    result_.recommended = ArbiterKind::greatest_mass;
    result_.arbiter_reason = fmt::format(
        "module '{}' has negative rewards (down to {}): under a maximum over modules its "
        "penalties never win, so greatest mass, which sums the modules' values, is "
        "recommended (the paper's section 5.4)",
        name, negative->reward_low);
  }
  result_.arbiter = options_.arbiter.value_or(result_.recommended);
  result_.arbiter_overridden = options_.arbiter.has_value();
}

}  // namespace rewardc::analyzer::decompose_internal
