#include "driver/run_preactivation.hpp"

#include <cstdint>
#include <vector>

#include "analyzer/dynamic/preactivation.hpp"
#include "rewardc/residual_region.hpp"

namespace rewardc::driver::run_detail {

Json preactivate_agent(Agent& agent, const analyzer::Decomposition& decomposition) {
  const std::vector<analyzer::ResidualPairRegion> pairs =
      analyzer::residual_pair_regions(decomposition);
  std::vector<ResidualRegion> regions;
  regions.reserve(pairs.size());
  for (const analyzer::ResidualPairRegion& p : pairs) {
    regions.push_back(p.view());
  }
  const std::size_t merged_before = agent.merged_modules().size();
  // The same function a generated agent's preactivate_residuals calls, so that both start alike.
  const std::vector<PreactivationOutcome> outcomes = preactivate_residuals(agent, regions);
  const std::uint64_t bound = agent.config().merge.max_merged_states;
  Json list = Json::array();
  std::uint64_t states = 0;
  std::uint64_t skipped = 0;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const analyzer::ResidualPairRegion& p = pairs[i];
    const PreactivationOutcome& o = outcomes[i];
    Json e;
    e["split"] = p.split;
    e["pair"] = p.pair;
    e["modules"] = Json::array({p.modules[0], p.modules[1]});
    e["names"] = Json::array(
        {decomposition.modules[p.modules[0]].name, decomposition.modules[p.modules[1]].name});
    e["states"] = o.states;
    e["applied"] = o.applied;
    e["added_states"] = o.added;
    e["max_abs_residual"] = p.max_abs;
    e["skipped"] =
        o.applied ? Json() : Json(analyzer::preactivation_skip_reason(o.states, o.room, bound));
    states += o.added;
    skipped += o.applied ? 0 : 1;
    list.push_back(e);
  }
  Json j;
  j["pairs"] = list;
  j["merged_modules"] = agent.merged_modules().size() - merged_before;
  j["states"] = states;
  j["skipped_pairs"] = skipped;
  return j;
}

}  // namespace rewardc::driver::run_detail
