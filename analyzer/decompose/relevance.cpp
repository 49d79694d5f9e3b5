// A module's table is indexed by the sensors it sees: it must see what its reward's sensors
// evolve with, and no more, or the table grows for nothing.
#include <algorithm>
#include <vector>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

// The sensors a module sees: its reward's, plus the `depends on` closure or the paper's
// shared context.
void Decomposer::find_sensors(Module& m, std::int32_t id) {
  if (stamp_.empty()) {
    stamp_.assign(model_.slots.size(), -1);
    parent_.assign(model_.slots.size(), -1);
    std::vector<bool> read(model_.slots.size(), false);
    for (const Term& t : result_.terms) {
      for (SlotId s : t.reads) {
        read[static_cast<std::size_t>(s)] = true;
      }
    }
    for (std::size_t s = 0; s < read.size(); ++s) {
      if (!read[s]) {
        context_.push_back(static_cast<SlotId>(s));
      }
    }
  }
  std::vector<SlotId> seen;
  for (SlotId s : m.reward_slots) {
    stamp_[static_cast<std::size_t>(s)] = id;
    parent_[static_cast<std::size_t>(s)] = -1;
    seen.push_back(s);
  }
  if (result_.uses_depends) {
    for (std::size_t next = 0; next < seen.size(); ++next) {
      SlotId u = seen[next];
      const Slot& slot = model_.slots[static_cast<std::size_t>(u)];
      if (!model_.sensors[static_cast<std::size_t>(slot.sensor)].has_depends) {
        continue;  // depends on itself and the action only
      }
      for (SlotId v : slot.depends_on) {
        if (stamp_[static_cast<std::size_t>(v)] != id) {
          stamp_[static_cast<std::size_t>(v)] = id;
          parent_[static_cast<std::size_t>(v)] = u;
          seen.push_back(v);
        }
      }
    }
  } else {
    for (SlotId s : context_) {
      stamp_[static_cast<std::size_t>(s)] = id;
      parent_[static_cast<std::size_t>(s)] = -1;
      seen.push_back(s);
    }
  }
  std::sort(seen.begin(), seen.end());
  for (SlotId s : seen) {
    SensorUse use;
    use.slot = s;
    if (std::binary_search(m.reward_slots.begin(), m.reward_slots.end(), s)) {
      use.why = Why::reward;
    } else if (result_.uses_depends) {
      use.why = Why::depends;
      for (SlotId at = s; at >= 0; at = parent_[static_cast<std::size_t>(at)]) {
        use.chain.push_back(at);
      }
      std::reverse(use.chain.begin(), use.chain.end());
    } else {
      use.why = Why::context;
    }
    m.sensors.push_back(std::move(use));
  }
}

}  // namespace rewardc::analyzer::decompose_internal
