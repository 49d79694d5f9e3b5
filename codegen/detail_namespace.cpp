// The header's `namespace detail`: the helpers the reward code calls (min and max folds, an
// unfoldable subtraction), the const arrays it indexes and a function per let.
#include <cstdint>

#include <fmt/format.h>

#include "codegen/header_writer.hpp"

namespace rewardc::codegen {

void write_detail_namespace(HeaderContext& h, std::string& out) {
  out +=
      "namespace detail {\n\n"
      "// min and max as the evaluator folds them: result = op0, then each operand in turn.\n"
      "inline double min2(double result, double v) { return v < result ? v : result; }\n"
      "inline double max2(double result, double v) { return v > result ? v : result; }\n"
      "// a - b where a is a constant zero, out of line so the compiler cannot fold it into -b.\n"
      "[[gnu::noinline]] inline double subtract(double a, double b) { return a - b; }\n\n";
  out += const_array_definitions(h.model);
  for (std::size_t l = 0; l < h.model.lets.size(); ++l) {
    const auto let = static_cast<std::int32_t>(l);
    // A let that reads prev or became takes the observation before the transition too.
    const bool reads_previous = h.emitter.let_reads_previous(let);
    out += fmt::format(
        "// let {}{}\n"
        "template <class Obs>\n"
        "inline double let_{}([[maybe_unused]] const Obs& obs, [[maybe_unused]] std::int32_t "
        "action{}) {{\n  return {};\n}}\n\n",
        h.model.lets[l].name, reads_previous ? " (reads the previous observation)" : "",
        h.names.lets[l], reads_previous ? ", const Obs& previous" : "", h.emitter.let_value(let));
  }
  // The lets' text does not reach a module's reward: its calls are written where it is used.
  (void)h.emitter.take_reads_previous();
  out += "}  // namespace detail\n\n";
}

}  // namespace rewardc::codegen
