#include "analyzer/report/merge_view.hpp"

#include <algorithm>

#include <fmt/format.h>

namespace rewardc::analyzer {

namespace {

// The names of some slots, at most three, then how many more.
std::string slot_names_text(const std::vector<std::string>& names) {
  std::string text;
  for (std::size_t k = 0; k < names.size() && k < 3; ++k) {
    text += (k > 0 ? ", " : "") + names[k];
  }
  if (names.size() > 3) {
    text += fmt::format(" and {} more", names.size() - 3);
  }
  return text;
}

}  // namespace

std::vector<MergeView> merge_views(const Model& model, const Decomposition& d, std::size_t limit) {
  // Sides are numbered as module_views() numbers its views: by first module.
  std::vector<std::size_t> view_of(d.modules.size());
  std::size_t views = 0;
  for (std::size_t m = 0; m < d.modules.size(); ++m) {
    if (d.modules[m].family < 0 || d.modules[m].member == 0) {
      ++views;
    }
    view_of[m] = views - 1;
  }
  std::vector<MergeView> out;
  for (const MergeCandidate& c : d.merge_candidates) {
    if (out.size() == limit) {
      break;
    }
    MergeView& v = out.emplace_back();
    v.candidate = &c;
    std::array<const Family*, 2> family{};
    for (std::size_t k = 0; k < 2; ++k) {
      const Module& m = d.modules[static_cast<std::size_t>(c.modules[k])];
      v.views[k] = view_of[static_cast<std::size_t>(c.modules[k])];
      if (m.family >= 0) {
        family[k] = &d.families[static_cast<std::size_t>(m.family)];
        v.sides[k] = family[k]->name;
        for (std::size_t a = 0; a < family[k]->axes.size(); ++a) {
          v.binder_values[k].push_back(family[k]->value(m.member, a));
        }
      } else {
        v.sides[k] = m.name;
      }
    }
    auto side = [&](std::size_t k, const char* how_many) {
      return family[k] == nullptr ? v.sides[k]
                                  : fmt::format("{} of the {} members of family {}", how_many,
                                                family[k]->size, v.sides[k]);
    };
    v.title = c.within_family ? side(0, "two") : side(0, "one") + " + " + side(1, "one");
    v.sensors = model.slot_names(c.sensors);
    v.shared = model.slot_names(c.shared);
    for (std::size_t k = 0; k < 2; ++k) {
      if (c.discarded[k]) {
        v.discarded.push_back(v.sides[k]);
      }
    }
  }
  return out;
}

const char* merge_reason_name(MergeReason reason) {
  switch (reason) {
    case MergeReason::opposite_signs:
      return "opposite_signs";
    case MergeReason::shared_sensors:
      return "shared_sensors";
    case MergeReason::discarded:
      return "discarded";
    case MergeReason::residual:
      return "residual";
  }
  return "";
}

std::string merge_reasons_text(const MergeView& view) {
  std::vector<std::string> parts;
  for (MergeReason reason : view.candidate->reasons) {
    switch (reason) {
      case MergeReason::opposite_signs:
        parts.emplace_back("opposite signs");
        break;
      case MergeReason::shared_sensors:
        parts.push_back("shared sensors " + slot_names_text(view.shared));
        break;
      case MergeReason::discarded:
        parts.push_back(
            view.candidate->within_family
                ? std::string("nearest neighbor ignores one of them")
                : fmt::format("nearest neighbor ignores {}", fmt::join(view.discarded, " or ")));
        break;
      case MergeReason::residual:
        parts.emplace_back("the approximation's residual is not zero between them");
        break;
    }
  }
  return fmt::format("{}", fmt::join(parts, "; "));
}

}  // namespace rewardc::analyzer
