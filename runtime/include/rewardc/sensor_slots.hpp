// A declared sensor as observation layout slots, one per element, named as a spec writes them
// (`visited[3]`, `road[-1][0]`): what a generated header's layout() is built from.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>
#include <vector>

#include <rewardc/observation_layout.hpp>

namespace rewardc {

// Appends a sensor's slots to `out`, row-major (the last dimension fastest): `dims` holds each
// dimension's {low, high}, none for a scalar; every slot holds `values` values from `lowest`.
inline void add_sensor(ObservationLayout& out, std::string_view name,
                       std::initializer_list<std::array<std::int32_t, 2>> dims, std::int64_t values,
                       std::int32_t lowest) {
  std::vector<std::array<std::int32_t, 2>> d(dims);
  std::vector<std::int32_t> index;
  std::int64_t count = 1;
  for (const auto& dim : d) {
    index.push_back(dim[0]);
    count *= std::int64_t{dim[1]} - dim[0] + 1;
  }
  for (std::int64_t k = 0; k < count; ++k) {
    std::string element(name);
    for (std::int32_t i : index) {
      // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, falsely) on "[" + ... + "]".
      element += '[';
      element += std::to_string(i);
      element += ']';
    }
    out.push_back({element, values, lowest});
    for (std::size_t i = d.size(); i-- > 0;) {
      if (index[i] < d[i][1]) {
        ++index[i];
        break;
      }
      index[i] = d[i][0];
    }
  }
}

}  // namespace rewardc
