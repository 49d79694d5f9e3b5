// What the three reports say about each merge candidate, worded once: the sides' names, the
// pair shown, its union's sensors and the reasons.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

struct MergeView {
  const MergeCandidate* candidate = nullptr;
  std::array<std::string, 2> sides;  // a family's name or a module's, as modules[].name
  // The side each module of the pair shown belongs to, as an index into module_views().
  std::array<std::size_t, 2> views{};
  // The binder values of the pair shown within its families, one per axis (outermost first);
  // none for a module outside one.
  std::array<std::vector<std::int32_t>, 2> binder_values;
  std::string title;                 // `on_road + obstacle`, `two members of family visited[i]`
  std::vector<std::string> sensors;  // the union's slots, named
  std::vector<std::string> shared;
  std::vector<std::string> discarded;  // the sides the maximum ignores, by name
};

// The first `limit` candidates' views (all by default).
std::vector<MergeView> merge_views(const Model& model, const Decomposition& decomposition,
                                   std::size_t limit = std::numeric_limits<std::size_t>::max());

// `opposite_signs`, `shared_sensors`, `discarded`: the JSON names.
const char* merge_reason_name(MergeReason reason);

// `opposite signs; shared sensors x, y; nearest neighbor ignores obstacle`.
std::string merge_reasons_text(const MergeView& view);

}  // namespace rewardc::analyzer
