// The one sentence every report gives on what the decomposition's splits rest on, so the
// three formats cannot disagree about what was proved.
#include <fmt/format.h>

#include "analyzer/report/report.hpp"

namespace rewardc::analyzer {

// What the splits rest on. Random tests never license a split, so every split made is
// proved; what the groups kept together rest on is said too.
std::string proof_summary(const Decomposition& d) {
  std::int64_t construction = 0, enumeration = 0, classes = 0, kept = 0;
  for (const Module& m : d.modules) {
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
  std::string text = "every split is proved";
  if (!parts.empty()) {
    text += " (" + parts + ")";
  }
  if (kept > 0) {
    text += fmt::format("; {} {} kept together without a proof that it could split", kept,
                        kept == 1 ? "module is" : "modules are");
  }
  return text;
}

}  // namespace rewardc::analyzer
