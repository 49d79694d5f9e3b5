// A module's table is indexed by the sensors it sees: it must see what its reward's sensors
// evolve with, and no more, or the table grows for nothing.
//
// One rule for every sensor, so that a clause on one sensor changes only the modules whose
// closure reaches it: a slot whose sensor declares `depends on` depends on its list; a slot
// whose sensor does not is taken to depend on every slot that no *other* module rewards (the
// paper's heuristic, per sensor and relative to the module being computed). The module sees
// the closure of its reward slots under that relation.
#include <algorithm>
#include <vector>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

void Decomposer::find_sensors(Module& m, std::int32_t id) {
  if (stamp_.empty()) {
    stamp_.assign(model_.slots.size(), -1);
    parent_.assign(model_.slots.size(), -1);
    // Every module's reward slots are known by now. Relative to module m, the slots that no
    // other module rewards are these plus m's own reward slots, which m sees anyway: so one
    // list serves every module.
    std::vector<bool> rewarded(model_.slots.size(), false);
    for (const Module& module : result_.modules) {
      for (SlotId s : module.reward_slots) {
        rewarded[static_cast<std::size_t>(s)] = true;
      }
    }
    for (std::size_t s = 0; s < rewarded.size(); ++s) {
      if (!rewarded[s]) {
        unrewarded_.push_back(static_cast<SlotId>(s));
      }
    }
  }
  std::vector<SlotId> seen;
  for (SlotId s : m.reward_slots) {
    stamp_[static_cast<std::size_t>(s)] = id;
    parent_[static_cast<std::size_t>(s)] = -1;
    seen.push_back(s);
  }
  // The default's slots are the same from every slot without a clause, so they are added
  // once, from the first such slot the search meets (the shortest chain to them).
  bool default_added = false;
  for (std::size_t next = 0; next < seen.size(); ++next) {
    SlotId u = seen[next];
    const Slot& slot = model_.slots[static_cast<std::size_t>(u)];
    bool has_clause = model_.sensors[static_cast<std::size_t>(slot.sensor)].has_depends;
    if (!has_clause && default_added) {
      continue;
    }
    default_added = default_added || !has_clause;
    for (SlotId v : has_clause ? slot.depends_on : unrewarded_) {
      if (stamp_[static_cast<std::size_t>(v)] != id) {
        stamp_[static_cast<std::size_t>(v)] = id;
        parent_[static_cast<std::size_t>(v)] = u;
        seen.push_back(v);
      }
    }
  }
  std::sort(seen.begin(), seen.end());
  for (SlotId s : seen) {
    SensorUse use;
    use.slot = s;
    SlotId parent = parent_[static_cast<std::size_t>(s)];
    if (parent < 0) {
      use.why = Why::reward;
    } else {
      // The rule of the last link: the clause of the slot it was reached from, or the default.
      const Slot& from = model_.slots[static_cast<std::size_t>(parent)];
      use.why = model_.sensors[static_cast<std::size_t>(from.sensor)].has_depends ? Why::depends
                                                                                  : Why::by_default;
      for (SlotId at = s; at >= 0; at = parent_[static_cast<std::size_t>(at)]) {
        use.chain.push_back(at);
      }
      std::reverse(use.chain.begin(), use.chain.end());
    }
    m.sensors.push_back(std::move(use));
  }
}

}  // namespace rewardc::analyzer::decompose_internal
