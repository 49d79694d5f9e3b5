// The spec's declared end of an episode (`terminates when` / `terminates never`,
// module_set.hpp's HasTermination): every transition's terminated flag is checked against it
// before anything learns, so that the agent learns the episodes the spec describes.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "rewardc/modular/core.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/slot_runs.hpp"

namespace rewardc::modular {

// Interface: built from the core; declared(); check(core, next, terminated) on a step when
// declared; undeclared_end(core), the refusal of relabelling in a world that ends episodes the
// spec says nothing of; an Episode (fresh_episode, swap_episode) like the other rooms'.
template <ModuleSet Modules>
class EpisodeEnd {
 public:
  // The condition's last value with the values of its slots, per episode context, where the
  // module set interprets it (TerminatesSlowly): most steps leave those slots as they were
  // (latched flags, a fixed world), and a compare is cheaper than the interpreter. The value
  // is a function of those slots alone, so what comes back is what terminates() would say.
  struct Episode {
    std::vector<std::int32_t> key;
    bool known = false;
    bool ends = false;
  };

  EpisodeEnd() = default;
  explicit EpisodeEnd(const Core<Modules>& core) {
    if constexpr (HasTermination<Modules>) {
      kind_ = core.modules.termination_kind();
      if constexpr (TerminatesSlowly<Modules>) {
        if (kind_ == TerminationKind::when) {
          runs_ = SlotRuns(core.modules.termination_slots());
          memo_.key.assign(runs_.size(), 0);
        }
      }
    }
  }

  bool declared() const { return kind_ != TerminationKind::undeclared; }

  Episode fresh_episode() const { return {memo_.key, false, false}; }
  void swap_episode(Episode& e) noexcept {
    memo_.key.swap(e.key);
    std::swap(memo_.known, e.known);
    std::swap(memo_.ends, e.ends);
  }

  // Out of line: one call a step where the spec declares its end, none otherwise.
  [[gnu::noinline]] void check(Core<Modules>& core, Observation next, bool terminated) {
    bool ends = false;
    if constexpr (HasTermination<Modules>) {
      if (kind_ == TerminationKind::when) {
        if constexpr (TerminatesSlowly<Modules>) {
          ends = remembered(core, next);
        } else {
          ends = core.modules.terminates(next);
        }
      }
    }
    if (ends != terminated) {
      mismatch(core, next, terminated);
    }
  }

  [[noreturn, gnu::noinline, gnu::cold]] static void undeclared_end(const Core<Modules>& core) {
    throw std::logic_error(
        "step " + std::to_string(core.steps + 1) +
        ": the environment ended the episode, and relabelling needs the spec to say when "
        "episodes end ('terminates when ...' or 'terminates never'): a relabelled transition "
        "takes its end from that condition, not from the observed one");
  }

 private:
  bool remembered(Core<Modules>& core, Observation next) {
    const bool same = runs_.refresh(memo_.key.data(), next) && memo_.known;
    if (!same) {
      memo_.ends = core.modules.terminates(next);
      memo_.known = true;
    }
    return memo_.ends;
  }

  [[noreturn, gnu::noinline, gnu::cold]] void mismatch(const Core<Modules>& core, Observation next,
                                                       bool terminated) const {
    std::string state;
    if constexpr (HasTermination<Modules>) {
      for (const std::int32_t slot : core.modules.termination_slots()) {
        state += (state.empty() ? "" : ", ") + core.layout[std::size_t(slot)].name + " = " +
                 std::to_string(next[std::size_t(slot)]);
      }
    }
    const std::string step = "step " + std::to_string(core.steps + 1) + ": ";
    if (kind_ == TerminationKind::never) {
      throw std::logic_error(step +
                             "the environment ended the episode, but the spec says "
                             "'terminates never' (a step cap is a truncation: observe it as "
                             "not terminated)");
    }
    throw std::logic_error(
        step +
        (terminated ? "the environment ended the episode where the spec's 'terminates when' "
                      "condition is false ("
                    : "the spec's 'terminates when' condition is true, but the environment "
                      "went on (") +
        state + ")");
  }

  TerminationKind kind_ = TerminationKind::undeclared;
  SlotRuns runs_;  // the condition's slots
  Episode memo_;
};

}  // namespace rewardc::modular
