#include "analyzer/dynamic/dynamic_modules.hpp"

#include <limits>

namespace rewardc::analyzer {

ObservationLayout observation_layout(const Model& model) {
  ObservationLayout layout;
  for (const Slot& slot : model.slots) {
    layout.push_back({slot.name, slot.domain.size(), slot.domain.low});
  }
  return layout;
}

DynamicModules::DynamicModules(const Model& model, const Decomposition& decomposition,
                               Rewards rewards)
    : model_(&model),
      decomposition_(&decomposition),
      evaluator_(model, decomposition.terms, decomposition.pin_values),
      termination_(model) {
  const auto& modules = decomposition.modules;
  for (std::size_t k = 0; k < modules.size();) {
    const Module& m = modules[k];
    Group g{static_cast<std::int32_t>(k), 1};
    if (m.family >= 0) {
      g.size = decomposition.families[static_cast<std::size_t>(m.family)].size;
    }
    if (static_cast<std::int32_t>(k) == decomposition.constant_payer) {
      payer_group_ = static_cast<std::int32_t>(groups_.size());
    }
    groups_.push_back(g);
    k += static_cast<std::size_t>(g.size);
  }
  // Each module's digits (slot, stride): the first sensor most significant, strides from the
  // last digit back.
  std::vector<std::vector<IndexDigit>> digits;
  std::vector<std::vector<std::int32_t>> lows;
  for (const Module& m : modules) {
    reads_previous_ = reads_previous_ || !m.previous_slots.empty();
    std::vector<IndexDigit> own(m.sensors.size());
    std::vector<std::int32_t> low(m.sensors.size());
    std::uint64_t stride = 1;
    for (std::size_t u = m.sensors.size(); u-- > 0;) {
      const SlotId slot = m.sensors[u].slot;
      const Domain& d = model.slots[static_cast<std::size_t>(slot)].domain;
      own[u] = {slot, stride};
      low[u] = d.low;
      stride *= static_cast<std::uint64_t>(d.size());
    }
    digits.push_back(std::move(own));
    lows.push_back(std::move(low));
  }
  // A family's members mostly read some sensors alike (the agent's position): those digits,
  // the same slot with the same stride in every member, are summed once a group (shared_index),
  // the rest a member (member_index). The bases make each sum modulo 2^64 what the mixed radix
  // gives; the index itself is below the module's states.
  auto add = [&](std::vector<IndexDigit>& to, std::uint64_t& base, const IndexDigit& digit,
                 std::int32_t low) {
    to.push_back(digit);
    base -= static_cast<std::uint64_t>(std::int64_t{low}) * digit.stride;
  };
  for (const Group& g : groups_) {
    const auto first = static_cast<std::size_t>(g.first);
    const auto members = static_cast<std::size_t>(g.size);
    auto shared_by_all = [&](const IndexDigit& digit) {
      for (std::size_t k = first + 1; k < first + members; ++k) {
        bool found = false;
        for (const IndexDigit& other : digits[k]) {
          found = found || (other.slot == digit.slot && other.stride == digit.stride);
        }
        if (!found) {
          return false;
        }
      }
      return true;
    };
    StateDigits shared{static_cast<std::uint32_t>(index_digits_.size()), 0, 0};
    std::vector<bool> is_shared(digits[first].size(), false);
    for (std::size_t u = 0; u < digits[first].size(); ++u) {
      if (members > 1 && shared_by_all(digits[first][u])) {
        is_shared[u] = true;
        add(index_digits_, shared.base, digits[first][u], lows[first][u]);
      }
    }
    shared.end = static_cast<std::uint32_t>(index_digits_.size());
    shared_digits_.push_back(shared);
    for (std::size_t k = first; k < first + members; ++k) {
      StateDigits own{static_cast<std::uint32_t>(index_digits_.size()), 0, 0};
      for (std::size_t u = 0; u < digits[k].size(); ++u) {
        bool skip = false;
        for (std::size_t v = 0; v < digits[first].size(); ++v) {
          skip = skip || (is_shared[v] && digits[first][v].slot == digits[k][u].slot);
        }
        if (!skip) {
          add(index_digits_, own.base, digits[k][u], lows[k][u]);
        }
      }
      own.end = static_cast<std::uint32_t>(index_digits_.size());
      state_digits_.push_back(own);
    }
  }
  if (rewards == Rewards::tabulated) {
    tabulate_rewards();
  } else {
    reward_tables_.assign(modules.size(), RewardTable{});
  }
}

DynamicModules::DynamicModules(const DynamicModules& other)
    : model_(other.model_),
      decomposition_(other.decomposition_),
      groups_(other.groups_),
      payer_group_(other.payer_group_),
      shared_digits_(other.shared_digits_),
      state_digits_(other.state_digits_),
      index_digits_(other.index_digits_),
      reward_tables_(other.reward_tables_),
      reward_digits_(other.reward_digits_),
      reward_values_(other.reward_values_),
      evaluator_(*other.model_, other.decomposition_->terms, other.decomposition_->pin_values),
      termination_(*other.model_),
      reads_previous_(other.reads_previous_) {}

void DynamicModules::tabulate_rewards() {
  const Model& model = *model_;
  const auto actions = static_cast<std::uint64_t>(model.actions.size());
  // The slots outside a module's reward slots do not change its reward (its pieces read
  // only those, the rest pinned), nor do those outside its previous slots on the observation
  // before: they stay at their lowest values in both.
  std::vector<std::int32_t> obs;
  for (const Slot& slot : model.slots) {
    obs.push_back(slot.domain.low);
  }
  std::vector<std::int32_t> previous = obs;
  auto domain = [&](SlotId slot) -> const Domain& {
    return model.slots[static_cast<std::size_t>(slot)].domain;
  };
  for (const Module& m : decomposition_->modules) {
    RewardTable& table = reward_tables_.emplace_back();
    // A reward that reads prev is a function of the transition: a digit more for each slot it
    // reads there, on the observation before.
    std::uint64_t size = m.reads_action ? actions : 1;
    auto count = [&](const std::vector<SlotId>& slots) {
      for (SlotId slot : slots) {
        const auto values = static_cast<std::uint64_t>(domain(slot).size());
        size = values > max_tabulated_per_module ? max_tabulated_per_module + 1 : size * values;
        if (size > max_tabulated_per_module) {
          return;
        }
      }
    };
    count(m.reward_slots);
    if (size <= max_tabulated_per_module) {
      count(m.previous_slots);
    }
    if (size == 0 || size > max_tabulated_per_module ||
        reward_values_.size() + size > max_tabulated_total ||
        reward_digits_.size() + m.reward_slots.size() + m.previous_slots.size() >
            std::numeric_limits<std::uint32_t>::max()) {
      continue;
    }
    (m.previous_slots.empty() ? table.values : table.transition_values) =
        static_cast<std::int64_t>(reward_values_.size());
    table.first_digit = static_cast<std::uint32_t>(reward_digits_.size());
    table.by_action = m.reads_action;
    for (SlotId slot : m.reward_slots) {
      reward_digits_.push_back(
          {slot, domain(slot).low, static_cast<std::uint64_t>(domain(slot).size())});
    }
    table.previous_digit = static_cast<std::uint32_t>(reward_digits_.size());
    for (SlotId slot : m.previous_slots) {
      reward_digits_.push_back(
          {slot, domain(slot).low, static_cast<std::uint64_t>(domain(slot).size())});
    }
    table.end_digit = static_cast<std::uint32_t>(reward_digits_.size());
    // A module without prev is tabulated as before transition rewards, with no previous
    // observation: it reads none.
    const Observation before = m.previous_slots.empty() ? Observation{} : Observation(previous);
    const std::uint64_t per_state = m.reads_action ? actions : 1;
    for (std::uint64_t index = 0; index < size; ++index) {
      // Decode the index as the look-ups encode it: the last digit fastest, then the action.
      std::uint64_t rest = index / per_state;
      for (std::size_t d = table.end_digit; d-- > table.first_digit;) {
        const Digit& digit = reward_digits_[d];
        std::vector<std::int32_t>& into = d < table.previous_digit ? obs : previous;
        into[static_cast<std::size_t>(digit.slot)] =
            digit.low + static_cast<std::int32_t>(rest % digit.size);
        rest /= digit.size;
      }
      const auto action = static_cast<std::int32_t>(index % per_state);
      reward_values_.push_back(evaluator_.module_at(m, obs, action, before));
    }
    for (SlotId slot : m.reward_slots) {
      obs[static_cast<std::size_t>(slot)] = domain(slot).low;
    }
    for (SlotId slot : m.previous_slots) {
      previous[static_cast<std::size_t>(slot)] = domain(slot).low;
    }
  }
}

double DynamicModules::interpreted(std::size_t k, Observation previous, Observation obs,
                                   std::int32_t action) {
  return evaluator_.module_at(decomposition_->modules[k], obs, action, previous);
}

}  // namespace rewardc::analyzer
