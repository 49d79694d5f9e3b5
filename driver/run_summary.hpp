// The learning summary of `rewardc run` as one JSON document, so that its text and JSON forms
// always say the same thing.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace rewardc::driver::run_detail {

using Json = nlohmann::ordered_json;

// The summary for a reader: the document laid out as lines and tables.
std::string text_summary(const Json& j);

}  // namespace rewardc::driver::run_detail
