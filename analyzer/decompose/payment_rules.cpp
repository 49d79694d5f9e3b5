#include "analyzer/decompose/payment_rules.hpp"

#include <fmt/format.h>

namespace rewardc::analyzer {

PaymentRule constant_payment(const Decomposition& d) {
  if (d.constant_payer >= 0 && d.modules.size() > 1) {
    return {true, fmt::format("exact: module '{}' alone is paid it, on every transition up to "
                              "the episode's end, which it sees (every slot the end reads is "
                              "in its state); the others learn their own rewards, so the "
                              "modules' rewards sum to the spec's on every transition",
                              d.modules[static_cast<std::size_t>(d.constant_payer)].name)};
  }
  if (d.modules.size() == 1 && d.modules[0].achievement) {
    return {false,
            "approximate: the one module is paid it on every transition it learns on, up to "
            "its goal; the spec's costs after the goal, until the episode ends, are not counted"};
  }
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

PaymentRule achievement_payment(const Model& model, bool pays_once) {
  if (pays_once) {
    // c on the achieving transition and nothing after it is what the spec pays, whenever the
    // episode ends: the module stops at its goal, and so do its rewards.
    return {true,
            "exact: an achievement paid once (became) is paid c on the transition that achieves "
            "its goal, as the spec pays it, and nothing after"};
  }
  switch (model.termination_kind) {
    case Model::Termination::never:
      return {true,
              "exact: an achievement module is paid c / (1 - gamma) where it achieves its goal, "
              "what the latched "
              "reward pays from then on in an episode that never ends ('terminates never')"};
    case Model::Termination::when:
      return {false,
              "approximate: an achievement module is paid c / (1 - gamma) where it achieves its "
              "goal, as if the "
              "episode went on for ever; the spec's episode ends when its 'terminates when' "
              "holds, and pays gamma^k c / (1 - gamma) less for an end k steps on"};
    case Model::Termination::undeclared:
      break;
  }
  return {false,
          "approximate: an achievement module is paid c / (1 - gamma) where it achieves its goal, "
          "as if the episode "
          "went on for ever; the spec does not say when episodes end"};
}

PaymentRule achievement_payment(const Model& model, const Decomposition& d) {
  bool once = false;
  bool latched = false;
  for (const Module& m : d.modules) {
    once = once || (m.achievement && m.achievement_pays_once);
    latched = latched || (m.achievement && !m.achievement_pays_once);
  }
  if (once && latched) {
    const PaymentRule a = achievement_payment(model, true);
    const PaymentRule b = achievement_payment(model, false);
    return {a.exact && b.exact, fmt::format("{}; {}", a.rule, b.rule)};
  }
  return achievement_payment(model, once);
}

}  // namespace rewardc::analyzer
