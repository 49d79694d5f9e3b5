// Observations given on the command line as `--set NAME=VALUE`, in the spec's own names and
// values: what `eval` and `explain` share.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "analyzer/model/model.hpp"

namespace rewardc::driver {

// Applies one `--set` (`x=3`, `visited[2]=true`, `light=red`, or an array's name for all of its
// elements) to the observation and returns the slots it set; throws UsageError naming what is
// wrong: the form, an unknown sensor (with a suggestion, or the sensors' names), an element
// outside the sensor's indices, a value outside its domain (with the domain).
// `option` names the option in messages (`--set`, `--prev`).
std::vector<analyzer::SlotId> apply_assignment(const analyzer::Model& model,
                                               const std::string& text,
                                               std::vector<std::int32_t>& observation,
                                               std::string_view option = "--set");

}  // namespace rewardc::driver
