// The observation's two faces in the header: layout(), the slots an environment must provide, and
// class Observation, named access to a flat observation.
#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

namespace {

void write_layout(const HeaderContext& h, std::string& out) {
  out += "inline rewardc::ObservationLayout layout() {\n  rewardc::ObservationLayout out;\n";
  out += "  out.reserve(slot_count);\n";
  for (const analyzer::Sensor& s : h.model.sensors) {
    std::string dims;
    for (const analyzer::Dimension& d : s.dimensions) {
      dims += fmt::format("{}{{{}, {}}}", dims.empty() ? "" : ", ", d.low, d.high);
    }
    out += fmt::format("  rewardc::add_sensor(out, {}, {{{}}}, {}, {});\n", string_literal(s.name),
                       dims, s.domain.size(), s.domain.low);
  }
  out += "  return out;\n}\n\n";
}

// Sensor k's accessor: its element's slot from the indices, read as the sensor's type.
std::string accessor(const HeaderContext& h, std::size_t k) {
  const analyzer::Sensor& s = h.model.sensors[k];
  std::string params;
  std::string offset;
  for (std::size_t d = 0; d < s.dimensions.size(); ++d) {
    const analyzer::Dimension& dim = s.dimensions[d];
    params += fmt::format("{}std::int32_t i{}", d == 0 ? "" : ", ", d);
    std::string term = fmt::format("(i{} - {})", d, dim.low);
    offset = d == 0 ? term : fmt::format("({} * {} + {})", offset, dim.size(), term);
  }
  std::string at = s.dimensions.empty() ? fmt::format("obs_[{}]", s.first_slot)
                                        : fmt::format("obs_[static_cast<std::size_t>({} + {})]",
                                                      s.first_slot, offset);
  const std::string& name = h.names.sensors[k];
  switch (s.domain.kind) {
    case analyzer::DomainKind::boolean:
      return fmt::format("  bool {}({}) const {{ return {} != 0; }}\n", name, params, at);
    case analyzer::DomainKind::integer:
      return fmt::format("  std::int32_t {}({}) const {{ return {}; }}\n", name, params, at);
    case analyzer::DomainKind::enumeration: {
      const std::string& type = h.names.enums[static_cast<std::size_t>(s.domain.enumeration)];
      return fmt::format("  enums::{0} {1}({2}) const {{ return static_cast<enums::{0}>({3}); }}\n",
                         type, name, params, at);
    }
  }
  return "";
}

}  // namespace

void write_observation_class(const HeaderContext& h, std::string& out) {
  write_layout(h, out);
  out +=
      "// Named access to a flat observation.\n"
      "class Observation {\n public:\n"
      "  explicit Observation(const std::int32_t* slots) : obs_(slots) {}\n"
      "  const std::int32_t* data() const { return obs_; }\n";
  for (std::size_t k = 0; k < h.model.sensors.size(); ++k) {
    out += accessor(h, k);
  }
  out += "\n private:\n  const std::int32_t* obs_;\n};\n\n";
}

}  // namespace rewardc::codegen
