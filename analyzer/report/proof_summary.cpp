// The one sentence every report gives on what the decomposition's splits rest on, so the
// three formats cannot disagree about what was proved.
#include <fmt/format.h>

#include "analyzer/report/approximation_view.hpp"
#include "analyzer/report/report.hpp"

namespace rewardc::analyzer {

// What the splits rest on. Random tests never license a split, so every split made is
// proved; what the groups kept together rest on is said too. Fitted modules of an approximate
// decomposition rest on nothing but their fit, so they are counted apart and never as proved.
std::string proof_summary(const Decomposition& d) {
  std::int64_t construction = 0, enumeration = 0, classes = 0, kept = 0, fitted = 0;
  for (const Module& m : d.modules) {
    if (fitted_term(d, m) != nullptr) {
      ++fitted;
      continue;
    }
    switch (m.split) {
      case SplitMethod::syntactic:
        ++construction;
        break;
      case SplitMethod::exact:
        ++enumeration;
        break;
      case SplitMethod::classes:
        ++classes;
        break;
      case SplitMethod::randomized:
      case SplitMethod::approximate:
        break;
      case SplitMethod::unproved:
      case SplitMethod::too_large:
      case SplitMethod::not_finite:
      case SplitMethod::transition:
        ++kept;
        break;
    }
  }
  std::string parts;
  auto add = [&](std::int64_t n, const char* how) {
    if (n > 0) {
      parts += fmt::format("{}{} {} {}", parts.empty() ? "" : ", ", n,
                           n == 1 ? "module" : "modules", how);
    }
  };
  add(construction, "by construction");
  add(enumeration, "by enumeration");
  add(classes, "by value classes");
  std::string text;
  if (fitted > 0) {
    std::int64_t others = static_cast<std::int64_t>(d.modules.size()) - fitted;
    text = fmt::format(
        "approximate decomposition: not proved: {} {} fitted by least squares (approximate, "
        "differing from the reward {}); ",
        fitted, fitted == 1 ? "module is" : "modules are",
        residual_phrase(approximation_counts(d)));
    text += others == 0 ? "no module is exact"
                        : fmt::format("of the {} exact {}, every split is proved", others,
                                      others == 1 ? "module" : "modules");
  } else {
    text = "every split is proved";
  }
  if (!parts.empty()) {
    text += " (" + parts + ")";
  }
  if (kept > 0) {
    text += fmt::format("; {} {} kept together without a proof that it could split", kept,
                        kept == 1 ? "module is" : "modules are");
  }
  if (d.approximation.enabled && fitted == 0) {
    text += "; no approximate split was applied";
  }
  return text;
}

}  // namespace rewardc::analyzer
