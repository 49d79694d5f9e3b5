// Table sizes shared by the text and JSON reports: entries of the modular tables against one
// monolithic table, counted without overflow.
#pragma once

#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

struct TableSizes {
  StateCount modular_entries;  // sum over modules of states x actions
  StateCount monolithic_entries;
  double ratio_log2 = 0;  // log2(monolithic / modular)
};

TableSizes table_sizes(const Model& model, const Decomposition& decomposition);

// `51x smaller`, `2^99990.3x smaller`, `1.5x larger`.
std::string ratio_text(double ratio_log2);

}  // namespace rewardc::analyzer
