// The voters of an agent that does not merge: every base module learning in a state votes
// there, and no one else learns. The step's stand-in for the merged modules (merged_modules.hpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "rewardc/arbiter.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"

namespace rewardc::modular {

// The voters' interface (Rooms, core.hpp); the merged modules' room has the same one.
struct BaseVoters {
  static constexpr bool kBaseOnly = true;
  static constexpr bool kMerging = false;

  // Each voter's row in obs, which need not be the episode's: modules vote whose achievement
  // slot is false there and that are active.
  template <class Core, class F>
  void for_each_greedy_voter(Core& core, Observation obs, F&& f) {
    core.for_each_group([&](auto g, std::size_t first) {
      const auto table = core.table_of(g);
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const ModuleState& m = core.states[first + std::size_t(i)];
        if (!core.achieved(g, i, m, obs) && core.is_active(g, i, obs)) {
          f(table.row(i, core.index_of(g, i, obs)), std::uint32_t(first + std::size_t(i)));
        }
      }
    });
  }
  // Each voter's row in s (or s'), with its number k.
  template <class Core, class F>
  void for_each_voter(Core& core, bool in_next_state, F&& f) const {
    core.for_each_group([&](auto g, std::size_t first) {
      const auto table = core.table_of(g);
      const std::int64_t members = core.members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::size_t k = first + std::size_t(i);
        const ModuleState& m = core.states[k];
        if (in_next_state ? m.next_active : m.active) {
          f(table.row(i, in_next_state ? m.next_state : m.state), std::uint32_t(k));
        }
      }
    });
  }
  template <class Core>
  std::size_t voter_bound(const Core& core) const {
    return core.refs.size();
  }
  static auto scale(const auto& base_scales, std::uint32_t who) { return base_scales[who]; }
  static constexpr bool superseded(std::size_t, bool) { return false; }

  void look_ahead(const auto&, bool) {}
  template <LearnerKind, ArbiterKind>
  void learn(const auto&, const auto&, Observation, std::int32_t, bool, std::int32_t) {}
  void advance() {}
  void decided(bool) {}
  void mark(const auto&, std::uint32_t, std::uint32_t, auto, double) {}
};

}  // namespace rewardc::modular
