#include "analyzer/decompose/constant_payment.hpp"

#include <fmt/format.h>

namespace rewardc::analyzer {

ConstantPayment constant_payment(const Decomposition& d) {
  if (d.modules.size() == 1) {
    return {true,
            "exact: the one module is paid it on every transition it learns on, as the spec "
            "pays it"};
  }
  return {false, fmt::format("approximate: each of the {} modules is paid it on every "
                             "transition it learns on, up to its goal or the episode's end, so "
                             "each prefers the shorter way; their sum counts a step once per "
                             "module still learning, not once",
                             d.modules.size())};
}

}  // namespace rewardc::analyzer
