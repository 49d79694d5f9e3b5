#include "codegen/family_members.hpp"

#include <cstdint>

#include <fmt/format.h>

#include "codegen/expression_emitter.hpp"

namespace rewardc::codegen {

std::string digit_code(const analyzer::Family& family, std::size_t a) {
  const std::int64_t weight = family.weight(a);
  std::string digit = weight == 1 ? "m" : fmt::format("(m / {})", weight);
  return a == 0 ? digit : fmt::format("({} % {})", digit, family.axes[a].size());
}

std::string offset_code(const analyzer::Family& family, std::size_t k) {
  if (family.linear(k)) {
    const std::int64_t stride = family.linear_stride(k);
    return stride == 0 ? std::string() : fmt::format("{} * m", stride);
  }
  std::string text;
  for (std::size_t a = 0; a < family.axes.size(); ++a) {
    if (family.stride[k][a] != 0) {
      text += fmt::format("{}{} * {}", text.empty() ? "" : " + ", family.stride[k][a],
                          digit_code(family, a));
    }
  }
  return text.empty() ? text : "(" + text + ")";
}

std::string member_binders(const analyzer::Family& family) {
  std::string text;
  for (std::size_t a = 0; a < family.axes.size(); ++a) {
    text +=
        fmt::format("    [[maybe_unused]] const auto {} = static_cast<std::int32_t>({} + {});\n",
                    ExpressionEmitter::binder_variable(family.axes[a].binder), family.axes[a].low,
                    digit_code(family, a));
  }
  return text;
}

std::string member_slot_function(const analyzer::Module& m, const analyzer::Family* family,
                                 analyzer::SlotId slot, const char* function) {
  std::string offset = "0 * m";
  for (std::size_t k = 0; family && k < m.sensors.size(); ++k) {
    if (m.sensors[k].slot == slot) {
      offset = offset_code(*family, k);
      offset = offset.empty() ? "0 * m" : offset;
    }
  }
  return fmt::format(
      "  static constexpr std::int32_t {}([[maybe_unused]] std::int64_t m) "
      "{{\n    return static_cast<std::int32_t>({} + {});\n  }}\n",
      function, slot, offset);
}

}  // namespace rewardc::codegen
