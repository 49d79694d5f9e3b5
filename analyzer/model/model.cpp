#include "analyzer/model/model.hpp"

#include <algorithm>
#include <charconv>

#include <fmt/format.h>

namespace rewardc::analyzer {

double ConstArray::low() const {
  return *std::min_element(values.begin(), values.end());
}

double ConstArray::high() const {
  return *std::max_element(values.begin(), values.end());
}

std::optional<std::int32_t> Model::find_sensor(std::string_view name) const {
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    if (sensors[i].name == name) {
      return static_cast<std::int32_t>(i);
    }
  }
  return std::nullopt;
}

std::optional<std::int32_t> Model::find_action(std::string_view name) const {
  for (std::size_t i = 0; i < actions.size(); ++i) {
    if (actions[i].name == name) {
      return static_cast<std::int32_t>(i);
    }
  }
  return std::nullopt;
}

std::optional<SlotId> Model::find_slot(std::int32_t sensor,
                                       std::span<const std::int32_t> index) const {
  const Sensor& s = sensors[static_cast<std::size_t>(sensor)];
  if (index.size() != s.dimensions.size()) {
    return std::nullopt;
  }
  std::int64_t offset = 0;
  for (std::size_t d = 0; d < index.size(); ++d) {
    const Dimension& dim = s.dimensions[d];
    if (index[d] < dim.low || index[d] > dim.high) {
      return std::nullopt;
    }
    offset = offset * dim.size() + (index[d] - dim.low);
  }
  return static_cast<SlotId>(s.first_slot + offset);
}

std::optional<std::int32_t> Model::parse_value(SlotId slot, std::string_view text) const {
  const Domain& domain = slots[static_cast<std::size_t>(slot)].domain;
  switch (domain.kind) {
    case DomainKind::boolean:
      if (text == "true" || text == "1") {
        return 1;
      }
      if (text == "false" || text == "0") {
        return 0;
      }
      return std::nullopt;
    case DomainKind::integer: {
      std::int32_t value = 0;
      auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
      if (error != std::errc{} || end != text.data() + text.size() || value < domain.low ||
          value > domain.high) {
        return std::nullopt;
      }
      return value;
    }
    case DomainKind::enumeration: {
      const auto& members = enumerations[static_cast<std::size_t>(domain.enumeration)].members;
      for (std::size_t i = 0; i < members.size(); ++i) {
        if (members[i] == text) {
          return static_cast<std::int32_t>(i);
        }
      }
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::vector<std::string> Model::slot_names(std::span<const SlotId> ids) const {
  std::vector<std::string> names;
  for (SlotId s : ids) {
    names.push_back(slots[static_cast<std::size_t>(s)].name);
  }
  return names;
}

std::string Model::format_value(SlotId slot, std::int32_t value) const {
  const Domain& domain = slots[static_cast<std::size_t>(slot)].domain;
  switch (domain.kind) {
    case DomainKind::boolean:
      return value != 0 ? "true" : "false";
    case DomainKind::integer:
      return std::to_string(value);
    case DomainKind::enumeration:
      return enumerations[static_cast<std::size_t>(domain.enumeration)]
          .members[static_cast<std::size_t>(value)];
  }
  return std::to_string(value);
}

std::string Model::type_name(const Type& type) const {
  switch (type.kind) {
    case TypeKind::number:
      return "number";
    case TypeKind::boolean:
      return "bool";
    case TypeKind::action:
      return "action";
    case TypeKind::enumeration: {
      const auto& members = enumerations[static_cast<std::size_t>(type.enumeration)].members;
      return fmt::format("enumeration {{{}}}", fmt::join(members, ", "));
    }
  }
  return "number";
}

}  // namespace rewardc::analyzer
