#include "driver/observation_input.hpp"

#include <charconv>
#include <optional>
#include <string_view>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "command_line/usage_error.hpp"
#include "grammar/diagnostics.hpp"

namespace rewardc::driver {

using command_line::UsageError;

std::vector<analyzer::SlotId> apply_assignment(const analyzer::Model& model,
                                               const std::string& text,
                                               std::vector<std::int32_t>& observation,
                                               std::string_view option) {
  auto equals = text.find('=');
  if (equals == std::string::npos) {
    throw UsageError{
        fmt::format("{} {}: expected NAME=VALUE, as in {} 'x=3'", option, text, option)};
  }
  std::string target = text.substr(0, equals);
  std::string value = text.substr(equals + 1);
  std::string name = target.substr(0, target.find('['));
  if (name.empty()) {
    // `--set =3`: no sensor named at all, so no name is near it to suggest.
    throw UsageError{fmt::format("{} {}: no sensor before '='; write SENSOR=VALUE, as in {}=...",
                                 option, text,
                                 model.sensors.empty() ? "x" : model.sensors[0].name)};
  }
  std::optional<std::int32_t> sensor_id = model.find_sensor(name);
  if (!sensor_id) {
    std::vector<std::string> names;
    for (const auto& s : model.sensors) {
      names.push_back(s.name);
    }
    std::string message = fmt::format("{} {}: unknown sensor '{}'", option, text, name);
    const std::string suggestion = grammar::did_you_mean(name, names);
    // Without a near name, the names there are: a spec declares few sensors.
    message += suggestion.empty() ? fmt::format("; the sensors are {}", fmt::join(names, ", "))
                                  : suggestion;
    throw UsageError{message};
  }
  const analyzer::Sensor& sensor = model.sensors[static_cast<std::size_t>(*sensor_id)];
  std::vector<std::int32_t> index;
  std::size_t at = name.size();
  while (at < target.size()) {
    auto close = target.find(']', at);
    std::int32_t i = 0;
    const char* begin = target.data() + at + 1;
    const char* end = close == std::string::npos ? nullptr : target.data() + close;
    if (target[at] != '[' || end == nullptr || std::from_chars(begin, end, i).ptr != end ||
        begin == end) {
      throw UsageError{
          fmt::format("{} {}: expected integer indices, as in '{}[0]'", option, text, name)};
    }
    index.push_back(i);
    at = close + 1;
  }
  std::vector<analyzer::SlotId> slots;
  if (index.empty() && !sensor.dimensions.empty()) {
    for (std::int32_t k = 0; k < sensor.slot_count; ++k) {
      slots.push_back(sensor.first_slot + k);  // the whole array
    }
  } else if (auto slot = model.find_slot(*sensor_id, index)) {
    slots.push_back(*slot);
  } else {
    std::vector<std::string> ranges;
    for (const auto& d : sensor.dimensions) {
      ranges.push_back(fmt::format("[{} .. {}]", d.low, d.high));
    }
    throw UsageError{fmt::format("{} {}: '{}' is indexed {}", option, text, name,
                                 ranges.empty() ? std::string("without brackets")
                                                : fmt::format("{}", fmt::join(ranges, "")))};
  }
  for (analyzer::SlotId slot : slots) {
    std::optional<std::int32_t> parsed = model.parse_value(slot, value);
    if (!parsed) {
      const analyzer::Domain& domain = model.slots[static_cast<std::size_t>(slot)].domain;
      std::string expected;
      switch (domain.kind) {
        case analyzer::DomainKind::boolean:
          expected = "true or false";
          break;
        case analyzer::DomainKind::integer:
          expected = fmt::format("an integer in {} .. {}", domain.low, domain.high);
          break;
        case analyzer::DomainKind::enumeration:
          expected = fmt::format(
              "one of {}",
              fmt::join(model.enumerations[static_cast<std::size_t>(domain.enumeration)].members,
                        ", "));
          break;
      }
      throw UsageError{fmt::format("{} {}: '{}' takes {}", option, text, name, expected)};
    }
    observation[static_cast<std::size_t>(slot)] = *parsed;
  }
  return slots;
}

}  // namespace rewardc::driver
