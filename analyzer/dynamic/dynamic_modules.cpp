#include "analyzer/dynamic/dynamic_modules.hpp"

namespace rewardc::analyzer {

ObservationLayout observation_layout(const Model& model) {
  ObservationLayout layout;
  for (const Slot& slot : model.slots) {
    layout.push_back({slot.name, slot.domain.size(), slot.domain.low});
  }
  return layout;
}

DynamicModules::DynamicModules(const Model& model, const Decomposition& decomposition)
    : model_(&model),
      decomposition_(&decomposition),
      evaluator_(model, decomposition.terms, decomposition.pin_values) {
  const auto& modules = decomposition.modules;
  for (std::size_t k = 0; k < modules.size();) {
    const Module& m = modules[k];
    Group g{static_cast<std::int32_t>(k), 1};
    if (m.family >= 0) {
      g.size = decomposition.families[static_cast<std::size_t>(m.family)].size;
    }
    groups_.push_back(g);
    k += static_cast<std::size_t>(g.size);
  }
  for (const Module& m : modules) {
    offsets_.push_back(digits_.size());
    for (const SensorUse& use : m.sensors) {
      const Domain& d = model.slots[static_cast<std::size_t>(use.slot)].domain;
      digits_.push_back({use.slot, d.low, static_cast<std::uint64_t>(d.size())});
    }
  }
  offsets_.push_back(digits_.size());
}

DynamicModules::DynamicModules(const DynamicModules& other)
    : model_(other.model_),
      decomposition_(other.decomposition_),
      groups_(other.groups_),
      digits_(other.digits_),
      offsets_(other.offsets_),
      evaluator_(*other.model_, other.decomposition_->terms, other.decomposition_->pin_values) {}

std::uint64_t DynamicModules::index(std::int32_t g, std::int64_t i, Observation obs) const {
  auto k = static_cast<std::size_t>(module_index(g, i));
  std::uint64_t index = 0;
  for (std::size_t d = offsets_[k]; d < offsets_[k + 1]; ++d) {
    const Digit& digit = digits_[d];
    index = index * digit.size +
            static_cast<std::uint64_t>(obs[static_cast<std::size_t>(digit.slot)] - digit.low);
  }
  return index;
}

}  // namespace rewardc::analyzer
