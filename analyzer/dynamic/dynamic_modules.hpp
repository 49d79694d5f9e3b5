// The module set that interprets a Decomposition at run time: the runtime's ModularAgent
// instantiated with it is the dynamic agent of `rewardc run`, and the reference that
// generated agents are compared with, bit for bit. It lives on the compiler side because it
// needs the IR; the runtime includes nothing of it.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/model/evaluator.hpp"
#include "rewardc/modular_agent.hpp"
#include "rewardc/module_set.hpp"

namespace rewardc::analyzer {

// The spec's observation layout: slot names and domains, in slot order.
ObservationLayout observation_layout(const Model& model);

// Groups are the decomposition's families and lone modules, in module order. Holds references
// to the model and the decomposition, which must outlive it.
class DynamicModules {
 public:
  // How module rewards are computed: from tables built once by the interpreter where they
  // fit (the default), or by the interpreter on every call (the reference, for tests and the
  // benchmark). Both give the same values, bit for bit.
  enum class Rewards { tabulated, interpreted };

  DynamicModules(const Model& model, const Decomposition& decomposition,
                 Rewards rewards = Rewards::tabulated);
  DynamicModules(const DynamicModules& other);
  DynamicModules& operator=(const DynamicModules&) = delete;

  std::int32_t group_count() const { return static_cast<std::int32_t>(groups_.size()); }
  std::int64_t family_size(std::int32_t g) const { return group(g).size; }
  std::uint64_t states(std::int32_t g) const { return module(g, 0).states; }
  std::int32_t achievement_slot(std::int32_t g, std::int64_t i) const {
    const Module& m = module(g, i);
    return m.achievement ? m.achievement_slot : -1;
  }
  // Module::achievement_pays_once of the group's first member: a family's members share one
  // kind.
  bool achievement_pays_once(std::int32_t g) const {
    const Module& m = module(g, 0);
    return m.achievement && m.achievement_pays_once;
  }
  // The static slot the member may relabel (analyzer::Module::relabel_slot), or -1.
  std::int32_t relabel_slot(std::int32_t g, std::int64_t i) const {
    return module(g, i).relabel_slot;
  }
  std::int32_t action_count() const { return static_cast<std::int32_t>(model_->actions.size()); }
  ObservationLayout layout() const { return observation_layout(*model_); }
  // The constant terms no module holds; the agent pays them on each module's steps, or on
  // the payer's alone (Decomposition::constant_payer, as its group; -1: every module).
  double constant_offset() const { return decomposition_->constant_offset; }
  std::int32_t constant_payer() const { return payer_group_; }
  // The module's reward range as the analysis reports it: the arbitration statistics' scale.
  RewardRange reward_range(std::int32_t g, std::int64_t i) const {
    const Module& m = module(g, i);
    return {m.reward_low, m.reward_high};
  }

  // When the spec says an episode ends (Model::termination_kind).
  TerminationKind termination_kind() const {
    switch (model_->termination_kind) {
      case Model::Termination::when:
        return TerminationKind::when;
      case Model::Termination::never:
        return TerminationKind::never;
      case Model::Termination::undeclared:
        break;
    }
    return TerminationKind::undeclared;
  }
  // Interpreted: the agent remembers the last answer with its slots' values
  // (module_set.hpp's TerminatesSlowly).
  static constexpr bool terminates_slowly = true;
  bool terminates(Observation obs) {
    return model_->termination != no_expr &&
           termination_.evaluate(model_->termination, obs, 0) != 0;
  }
  std::span<const std::int32_t> termination_slots() const { return model_->termination_slots; }

  // The mixed-radix state: the module's sensors in slot order, the first most significant.
  // Inline, with a stride a digit: the agent computes one for every module on every step.
  std::uint64_t index(std::int32_t g, std::int64_t i, Observation obs) const {
    return member_index(g, i, obs, shared_index(g, obs));
  }
  // The same in two parts (module_set.hpp's HasSharedIndex): what every member of group g
  // adds alike, computed once a group, and member i's index from it.
  std::uint64_t shared_index(std::int32_t g, Observation obs) const {
    return digit_sum(shared_digits_[static_cast<std::size_t>(g)], obs);
  }
  std::uint64_t member_index(std::int32_t g, std::int64_t i, Observation obs,
                             std::uint64_t shared) const {
    return shared + digit_sum(state_digits_[static_cast<std::size_t>(module_index(g, i))], obs);
  }
  // From the module's reward table when it has one (tabulate_rewards), else interpreted:
  // the same values either way, bit for bit. A module that reads the previous observation
  // reads obs there (a transition without a predecessor).
  double reward(std::int32_t g, std::int64_t i, Observation obs, std::int32_t action) {
    return transition_reward(g, i, obs, obs, action);
  }
  // Whether any module reads the previous observation: without one the agent keeps no copy of
  // it, and its step costs what it did before transition rewards.
  bool reads_previous() const { return reads_previous_; }
  // The reward of the transition from previous to obs (previous empty: from obs itself, as
  // the agent passes it when reads_previous() is false). previous is an Observation or what
  // converts to one (the agent passes its vector; Core::module_reward says why), converted only
  // past the branch to the modules without a table over obs alone, so that for the others this
  // is the one look-up reward was before transition rewards. Always inline, into the agent's
  // update: the compiler would not, for its size.
  template <class Previous>
  [[gnu::always_inline]] double transition_reward(std::int32_t g, std::int64_t i,
                                                  const Previous& previous, Observation obs,
                                                  std::int32_t action) {
    const auto k = static_cast<std::size_t>(module_index(g, i));
    const RewardTable& table = reward_tables_[k];
    if (table.values < 0) [[unlikely]] {
      const Observation before(previous);
      const Observation from = before.empty() ? obs : before;
      if (table.transition_values < 0) [[unlikely]] {
        return interpreted(k, from, obs, action);
      }
      return over_transition(table, from, obs, action);
    }
    return over_reached(table, obs, action);
  }

  // Whether module k's reward is read from a table (tests, benchmarks): over the observation
  // reached, or over the transition where it reads prev.
  bool reward_tabulated(std::size_t k) const {
    const RewardTable& table = reward_tables_.at(k);
    return table.values >= 0 || table.transition_values >= 0;
  }

  // A module's reward table holds at most this many values, and all of them together at most
  // max_tabulated_total; modules past either bound are interpreted.
  static constexpr std::uint64_t max_tabulated_per_module = 1 << 12;
  static constexpr std::uint64_t max_tabulated_total = 1 << 22;

  // The decomposition's module behind member i of group g.
  std::int32_t module_index(std::int32_t g, std::int64_t i) const {
    return group(g).first + static_cast<std::int32_t>(i);
  }

 private:
  struct Group {
    std::int32_t first = 0;
    std::int64_t size = 1;
  };
  struct Digit {
    SlotId slot = 0;
    std::int32_t low = 0;
    std::uint64_t size = 1;
  };

  const Group& group(std::int32_t g) const { return groups_[static_cast<std::size_t>(g)]; }
  const Module& module(std::int32_t g, std::int64_t i) const {
    return decomposition_->modules[static_cast<std::size_t>(module_index(g, i))];
  }

  // Module k's reward over its reward slots (and the action when it reads it), in mixed radix
  // like its state: reward_values_[values + index], or values -1 when it has no such table.
  // A module that reads prev has instead a table over the transition (transition_values, -1
  // when it has none): its reward slots on the observation reached, then its previous slots on
  // the one before, then the action. Its digits are reward_digits_[first_digit .. end_digit),
  // those from previous_digit on read on the observation before. 32 bits a digit index, so
  // that a table takes 32 bytes, the size it had with one kind of table.
  struct RewardTable {
    std::int64_t values = -1;
    std::uint32_t first_digit = 0;
    std::uint32_t end_digit = 0;
    std::uint32_t previous_digit = 0;
    bool by_action = false;
    std::int64_t transition_values = -1;
  };
  static_assert(sizeof(RewardTable) == 32);

  // A module's reward from its table over the observation reached.
  double over_reached(const RewardTable& table, Observation obs, std::int32_t action) const {
    std::uint64_t index = 0;
    for (std::size_t d = table.first_digit; d < table.end_digit; ++d) {
      index = push_digit(index, reward_digits_[d], obs);
    }
    return reward_values_[static_cast<std::size_t>(table.values) +
                          with_action(table, index, action)];
  }
  // A module's reward from its table over the transition from previous to obs.
  double over_transition(const RewardTable& table, Observation previous, Observation obs,
                         std::int32_t action) const {
    std::uint64_t index = 0;
    for (std::size_t d = table.first_digit; d < table.previous_digit; ++d) {
      index = push_digit(index, reward_digits_[d], obs);
    }
    for (std::size_t d = table.previous_digit; d < table.end_digit; ++d) {
      index = push_digit(index, reward_digits_[d], previous);
    }
    return reward_values_[static_cast<std::size_t>(table.transition_values) +
                          with_action(table, index, action)];
  }
  static std::uint64_t push_digit(std::uint64_t index, const Digit& digit, Observation obs) {
    return index * digit.size +
           static_cast<std::uint64_t>(obs[static_cast<std::size_t>(digit.slot)] - digit.low);
  }
  std::uint64_t with_action(const RewardTable& table, std::uint64_t index,
                            std::int32_t action) const {
    if (table.by_action) {
      return index * static_cast<std::uint64_t>(action_count()) +
             static_cast<std::uint64_t>(action);
    }
    return index;
  }
  // Module k's reward by the interpreter. Out of line and cold, so that the inline
  // transition_reward holds the table look-ups alone.
  [[gnu::noinline, gnu::cold]] double interpreted(std::size_t k, Observation previous,
                                                  Observation obs, std::int32_t action);

  // The interpreter makes the dynamic agent's step several times slower than a generated
  // one's; a module's reward reads few slots, so most tables are a handful of values,
  // computed once here by the interpreter itself.
  void tabulate_rewards();

  // A module's state index is its group's shared sum plus its own, each a base plus the sum of
  // slot value times stride over digits index_digits_[first .. end): the mixed radix of its
  // sensors, without a chain of multiplies.
  struct IndexDigit {
    SlotId slot = 0;
    std::uint64_t stride = 1;
  };
  struct StateDigits {
    std::uint32_t first = 0;
    std::uint32_t end = 0;
    std::uint64_t base = 0;  // minus the sum of each digit's lowest value times its stride
  };

  const Model* model_;
  const Decomposition* decomposition_;
  std::vector<Group> groups_;
  std::int32_t payer_group_ = -1;
  std::uint64_t digit_sum(const StateDigits& digits, Observation obs) const {
    std::uint64_t sum = digits.base;
    for (std::uint32_t d = digits.first; d < digits.end; ++d) {
      const IndexDigit& digit = index_digits_[d];
      sum += static_cast<std::uint64_t>(std::int64_t{obs[static_cast<std::size_t>(digit.slot)]}) *
             digit.stride;
    }
    return sum;
  }

  std::vector<StateDigits> shared_digits_;  // per group: the digits all its members read alike
  std::vector<StateDigits> state_digits_;   // per module: the others
  std::vector<IndexDigit> index_digits_;
  std::vector<RewardTable> reward_tables_;  // per module
  std::vector<Digit> reward_digits_;
  std::vector<double> reward_values_;
  TermEvaluator evaluator_;
  Evaluator termination_;
  bool reads_previous_ = false;
};

static_assert(ModuleSet<DynamicModules> && HasConstantOffset<DynamicModules> &&
              HasSharedIndex<DynamicModules> && HasRewardRanges<DynamicModules> &&
              TerminatesSlowly<DynamicModules> && SaysWhetherItReadsPrevious<DynamicModules> &&
              HasPayOnceAchievements<DynamicModules>);

}  // namespace rewardc::analyzer

// The dynamic agent is compiled once, in dynamic_agent.cpp, and not again in every translation
// unit that trains or explains one (about 11 s of the compiler's time each).
extern template class rewardc::ModularAgent<rewardc::analyzer::DynamicModules>;
