#include "codegen/header.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>

#include <fmt/format.h>

#include "analyzer/decompose/fingerprint.hpp"
#include "analyzer/dynamic/preactivation.hpp"
#include "codegen/expression_emitter.hpp"
#include "codegen/names.hpp"

namespace rewardc::codegen {

using analyzer::Decomposition;
using analyzer::Model;
using analyzer::Module;
using analyzer::SlotId;

namespace {

const char* arbiter_kind(analyzer::Arbiter arbiter) {
  switch (arbiter) {
    case analyzer::Arbiter::nearest_neighbor:
      return "nearest_neighbor";
    case analyzer::Arbiter::greatest_mass:
      return "greatest_mass";
    case analyzer::Arbiter::min_worst_loss:
      return "min_worst_loss";
  }
  return "greatest_mass";
}

std::string learner_kind(const std::string& learner) {
  if (learner == "q") {
    return "q_learning";
  }
  if (learner == "sarsa" || learner == "global_greedy" || learner == "mean") {
    return learner;
  }
  throw CodegenError(std::nullopt, fmt::format("unknown learner '{}': expected q, sarsa, "
                                               "global_greedy or mean",
                                               learner));
}

bool is_identifier(const std::string& text) {
  if (text.empty() || !(std::isalpha(static_cast<unsigned char>(text[0])) || text[0] == '_')) {
    return false;
  }
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

// `a::b` as given by --namespace: each part an identifier that C++ neither reserves nor uses.
std::string checked_namespace(const std::string& text) {
  std::size_t start = 0;
  while (true) {
    std::size_t end = text.find("::", start);
    std::string part = text.substr(start, end == std::string::npos ? end : end - start);
    if (!is_identifier(part) || cpp_name(part) != part) {
      throw CodegenError(std::nullopt,
                         fmt::format("--namespace {}: '{}' is not a C++ identifier that a "
                                     "namespace may use",
                                     text, part));
    }
    if (end == std::string::npos) {
      return text;
    }
    start = end + 2;
  }
}

// One scope of generated names: two spec names that mangle to the same C++ name are an error.
class Scope {
 public:
  explicit Scope(std::string what) : what_(std::move(what)) {}
  std::string add(const std::string& name, analyzer::Span span) {
    std::string mangled = cpp_name(name);
    auto [it, fresh] = seen_.emplace(mangled, name);
    if (!fresh && it->second != name) {
      throw CodegenError(span, fmt::format("{} '{}' and '{}' both become '{}' in C++; rename one",
                                           what_, it->second, name, mangled));
    }
    return mangled;
  }

 private:
  std::string what_;
  std::map<std::string, std::string> seen_;
};

std::string string_literal(const std::string& text) {
  return "\"" + text + "\"";  // spec names are identifiers and digits: nothing to escape
}

class HeaderWriter {
 public:
  HeaderWriter(const Model& model, const Decomposition& d, const HeaderOptions& options)
      : model_(model), d_(d), options_(options), emitter_(model, d.pin_values) {}

  std::string run() {
    ns_ = options_.name_space.empty() ? cpp_name(model_.task)
                                      : checked_namespace(options_.name_space);
    learner_ = learner_kind(options_.learner);
    if (d_.modules.empty()) {
      throw CodegenError(model_.task_span,
                         "the reward is constant: no module has anything to learn, so there "
                         "is no agent to generate");
    }
    name_things();
    residual_pairs_ = analyzer::residual_pair_regions(d_);
    preamble();
    out_ += fmt::format("namespace {} {{\n\n", ns_);
    constants();
    enumerations();
    detail();
    observation();
    modules();
    agent();
    preactivation();
    rewards();
    out_ += fmt::format("}}  // namespace {}\n", ns_);
    return std::move(out_);
  }

 private:
  void name_things() {
    Scope sensors("sensors");
    for (const analyzer::Sensor& s : model_.sensors) {
      sensor_names_.push_back(sensors.add(s.name, s.span));
    }
    Scope actions("actions");
    for (const analyzer::Action& a : model_.actions) {
      action_names_.push_back(actions.add(a.name, a.span));
    }
    Scope lets("lets");
    for (const analyzer::Let& l : model_.lets) {
      let_names_.push_back(lets.add(l.name, l.span));
    }
    enum_names_.assign(model_.enumerations.size(), "");
    for (std::size_t s = 0; s < model_.sensors.size(); ++s) {
      const analyzer::Domain& domain = model_.sensors[s].domain;
      if (domain.kind == analyzer::DomainKind::enumeration &&
          enum_names_[static_cast<std::size_t>(domain.enumeration)].empty()) {
        enum_names_[static_cast<std::size_t>(domain.enumeration)] = sensor_names_[s];
        enum_spans_.emplace(domain.enumeration, model_.sensors[s].span);
      }
    }
  }

  void preamble() {
    std::size_t families = d_.families.size();
    out_ += fmt::format(
        "// Generated by {} from {}: do not edit, regenerate.\n"
        "// Task {}: {} module{} ({} famil{}), {} observation slots, {} actions.\n"
        "// Compile with -ffp-contract=off (rewardc::runtime carries it) so that rewards and\n"
        "// updates round exactly as rewardc's own evaluator does.\n"
        "{}"
        "#pragma once\n\n"
        "#include <array>\n#include <cmath>\n#include <cstddef>\n#include <cstdint>\n"
        "#include <initializer_list>\n#include <limits>\n#include <stdexcept>\n#include <string>\n"
        "#include <string_view>\n#include <vector>\n\n"
        "#include <rewardc/agent_config.hpp>\n#include <rewardc/modular_agent.hpp>\n"
        "#include <rewardc/module_set.hpp>\n#include <rewardc/observation_layout.hpp>\n{}\n",
        options_.generator, options_.source_name.empty() ? "a spec" : options_.source_name,
        model_.task, d_.modules.size(), d_.modules.size() == 1 ? "" : "s", families,
        families == 1 ? "y" : "ies", model_.slots.size(), model_.actions.size(),
        approximation_comment(),
        residual_pairs_.empty() ? "" : "#include <rewardc/residual_region.hpp>\n");
  }

  // An approximate decomposition is never presented as the proved one.
  std::string approximation_comment() const {
    if (!d_.approximation.enabled) {
      return "";
    }
    std::int64_t applied = 0;
    double max_abs = 0;
    for (const analyzer::ApproximateSplit& split : d_.approximation.splits) {
      if (split.applied) {
        ++applied;
        max_abs = std::max(max_abs, split.residual.max_abs);
      }
    }
    return fmt::format(
        "// APPROXIMATE decomposition (rewardc --approximate), never proved: {} group{} of terms\n"
        "// that are not independent split into modules with fitted local rewards; their sum\n"
        "// differs from reward() by up to {:.6g} (the residual; rewardc analyze\n"
        "// --approximate reports it and where).\n",
        applied, applied == 1 ? "" : "s", max_abs);
  }

  void constants() {
    out_ += fmt::format(
        "// Observations are flat: one std::int32_t per slot (a sensor has one slot per\n"
        "// element), in declaration order.\n"
        "inline constexpr std::int32_t slot_count = {};\n"
        "inline constexpr std::int32_t sensor_count = {};  // declared sensors, as `rewardc check` "
        "counts\n"
        "inline constexpr std::int32_t action_count = {};\n"
        "inline constexpr std::int32_t module_count = {};\n"
        "// reward() {} the sum of every module_reward() + constant_offset (the constant terms,\n"
        "// which no module holds; the agent pays them where an episode terminates).\n"
        "inline constexpr double constant_offset = {};\n"
        "// Checkpoints of this spec carry this; rewardc run's dynamic agent writes the same.\n"
        "inline constexpr std::uint64_t fingerprint = {:#x}ULL;\n\n",
        model_.slots.size(), model_.sensors.size(), model_.actions.size(), d_.modules.size(),
        d_.approximation.enabled ? "approximately equals (see above)" : "==",
        double_literal(d_.constant_offset), analyzer::fingerprint(model_, d_));
    out_ += "enum class Action : std::int32_t {";
    for (std::size_t a = 0; a < action_names_.size(); ++a) {
      out_ += fmt::format("{} {}", a == 0 ? "" : ",", action_names_[a]);
    }
    out_ += " };\n";
    out_ += fmt::format("inline constexpr std::array<std::string_view, {}> action_names = {{",
                        model_.actions.size());
    for (std::size_t a = 0; a < model_.actions.size(); ++a) {
      out_ += fmt::format("{}{}", a == 0 ? "" : ", ", string_literal(model_.actions[a].name));
    }
    out_ += "};\n\n";
  }

  void enumerations() {
    if (model_.enumerations.empty()) {
      return;
    }
    out_ += "// Enumeration sensors' values, named after the first sensor of each enumeration.\n";
    out_ += "namespace enums {\n";
    for (std::size_t e = 0; e < model_.enumerations.size(); ++e) {
      Scope members("members");
      std::string text;
      for (const std::string& member : model_.enumerations[e].members) {
        text += (text.empty() ? "" : ", ") +
                members.add(member, enum_spans_.at(static_cast<std::int32_t>(e)));
      }
      out_ += fmt::format("enum class {} : std::int32_t {{ {} }};\n", enum_names_[e], text);
    }
    out_ += "}  // namespace enums\n\n";
  }

  void detail() {
    out_ +=
        "namespace detail {\n\n"
        "// min and max as the evaluator folds them: result = op0, then each operand in turn.\n"
        "inline double min2(double result, double v) { return v < result ? v : result; }\n"
        "inline double max2(double result, double v) { return v > result ? v : result; }\n"
        "// a - b where a is a constant zero, out of line so the compiler cannot fold it into -b.\n"
        "[[gnu::noinline]] inline double subtract(double a, double b) { return a - b; }\n\n"
        "// Appends a sensor's slots to a layout, its elements named as a spec writes them.\n"
        "inline void add_sensor(rewardc::ObservationLayout& out, std::string_view name,\n"
        "                       std::initializer_list<std::array<std::int32_t, 2>> dims,\n"
        "                       std::int64_t values, std::int32_t lowest) {\n"
        "  std::vector<std::array<std::int32_t, 2>> d(dims);\n"
        "  std::vector<std::int32_t> index;\n"
        "  std::int64_t count = 1;\n"
        "  for (const auto& dim : d) {\n"
        "    index.push_back(dim[0]);\n"
        "    count *= std::int64_t{dim[1]} - dim[0] + 1;\n"
        "  }\n"
        "  for (std::int64_t k = 0; k < count; ++k) {\n"
        "    std::string element(name);\n"
        "    for (std::int32_t i : index) {\n"
        // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, falsely) on "[" + ... + "]".
        "      element += '[';\n"
        "      element += std::to_string(i);\n"
        "      element += ']';\n"
        "    }\n"
        "    out.push_back({element, values, lowest});\n"
        "    for (std::size_t i = d.size(); i-- > 0;) {\n"
        "      if (index[i] < d[i][1]) {\n"
        "        ++index[i];\n"
        "        break;\n"
        "      }\n"
        "      index[i] = d[i][0];\n"
        "    }\n"
        "  }\n"
        "}\n\n";
    out_ += const_array_definitions(model_);
    for (std::size_t l = 0; l < model_.lets.size(); ++l) {
      out_ += fmt::format(
          "// let {}\n"
          "template <class Obs>\n"
          "inline double let_{}([[maybe_unused]] const Obs& obs, [[maybe_unused]] std::int32_t "
          "action) {{\n  return {};\n}}\n\n",
          model_.lets[l].name, let_names_[l], emitter_.let_value(static_cast<std::int32_t>(l)));
    }
    out_ += "}  // namespace detail\n\n";
  }

  void observation() {
    out_ += "inline rewardc::ObservationLayout layout() {\n  rewardc::ObservationLayout out;\n";
    out_ += "  out.reserve(slot_count);\n";
    for (const analyzer::Sensor& s : model_.sensors) {
      std::string dims;
      for (const analyzer::Dimension& d : s.dimensions) {
        dims += fmt::format("{}{{{}, {}}}", dims.empty() ? "" : ", ", d.low, d.high);
      }
      out_ += fmt::format("  detail::add_sensor(out, {}, {{{}}}, {}, {});\n",
                          string_literal(s.name), dims, s.domain.size(), s.domain.low);
    }
    out_ += "  return out;\n}\n\n";

    out_ +=
        "// Named access to a flat observation.\n"
        "class Observation {\n public:\n"
        "  explicit Observation(const std::int32_t* slots) : obs_(slots) {}\n"
        "  const std::int32_t* data() const { return obs_; }\n";
    for (std::size_t k = 0; k < model_.sensors.size(); ++k) {
      const analyzer::Sensor& s = model_.sensors[k];
      std::string params;
      std::string offset;
      for (std::size_t d = 0; d < s.dimensions.size(); ++d) {
        const analyzer::Dimension& dim = s.dimensions[d];
        params += fmt::format("{}std::int32_t i{}", d == 0 ? "" : ", ", d);
        std::string term = fmt::format("(i{} - {})", d, dim.low);
        offset = d == 0 ? term : fmt::format("({} * {} + {})", offset, dim.size(), term);
      }
      std::string at = s.dimensions.empty() ? fmt::format("obs_[{}]", s.first_slot)
                                            : fmt::format("obs_[static_cast<std::size_t>({} + {})]",
                                                          s.first_slot, offset);
      switch (s.domain.kind) {
        case analyzer::DomainKind::boolean:
          out_ += fmt::format("  bool {}({}) const {{ return {} != 0; }}\n", sensor_names_[k],
                              params, at);
          break;
        case analyzer::DomainKind::integer:
          out_ += fmt::format("  std::int32_t {}({}) const {{ return {}; }}\n", sensor_names_[k],
                              params, at);
          break;
        case analyzer::DomainKind::enumeration: {
          const std::string& type = enum_names_[static_cast<std::size_t>(s.domain.enumeration)];
          out_ += fmt::format(
              "  enums::{0} {1}({2}) const {{ return static_cast<enums::{0}>({3}); }}\n", type,
              sensor_names_[k], params, at);
          break;
        }
      }
    }
    out_ += "\n private:\n  const std::int32_t* obs_;\n};\n\n";
  }

  std::string index_code(const Module& m, const analyzer::Family* family) {
    if (m.sensors.empty()) {
      return "0";
    }
    std::string text;
    for (std::size_t k = 0; k < m.sensors.size(); ++k) {
      SlotId s = m.sensors[k].slot;
      const analyzer::Domain& domain = model_.slots[static_cast<std::size_t>(s)].domain;
      std::string offset = family == nullptr ? std::string() : offset_code(*family, k);
      std::string at = offset.empty()
                           ? fmt::format("obs[{}]", s)
                           : fmt::format("obs[static_cast<std::size_t>({} + {})]", s, offset);
      std::string digit = fmt::format("static_cast<std::uint64_t>({} - {})", at, domain.low);
      text = k == 0 ? digit : fmt::format("({} * {}ULL + {})", text, domain.size(), digit);
    }
    return text;
  }

  // How far member m's k-th sensor is from member 0's: `stride * m` when it moves linearly
  // with m (one axis, or a box of whole rows), else a term per axis from m's digits; empty
  // when it does not move.
  static std::string offset_code(const analyzer::Family& family, std::size_t k) {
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

  // Member m's digit of axis a, 0 .. size - 1: mixed radix, the last axis fastest.
  static std::string digit_code(const analyzer::Family& family, std::size_t a) {
    const std::int64_t weight = family.weight(a);
    std::string digit = weight == 1 ? "m" : fmt::format("(m / {})", weight);
    return a == 0 ? digit : fmt::format("({} % {})", digit, family.axes[a].size());
  }

  // Member m's reward range as the analysis found it, for the arbitration statistics. Members
  // that share one range, or whose ranges are exactly an affine function of m (`visited[i] *
  // i`), get an expression, so the header stays the size of the spec; only other families
  // get a table of N entries.
  std::string reward_range_code(std::size_t first, const analyzer::Family* family) {
    const std::size_t size = family == nullptr ? 1 : static_cast<std::size_t>(family->size);
    auto low = [&](std::size_t m) { return d_.modules[first + m].reward_low; };
    auto high = [&](std::size_t m) { return d_.modules[first + m].reward_high; };
    std::optional<std::string> low_code = affine_code(low, size);
    std::optional<std::string> high_code = affine_code(high, size);
    if (low_code && high_code) {
      return fmt::format(
          "  static constexpr rewardc::RewardRange reward_range([[maybe_unused]] std::int64_t m) "
          "{{\n    return {{{}, {}}};\n  }}\n",
          *low_code, *high_code);
    }
    if (family != nullptr) {
      if (std::optional<std::string> code = scaled_range_code(first, *family)) {
        return *code;
      }
    }
    std::string table;
    for (std::size_t m = 0; m < size; ++m) {
      table += fmt::format("{}{{{}, {}}}", m == 0 ? "" : ",\n      ", double_literal(low(m)),
                           double_literal(high(m)));
    }
    return fmt::format(
        "  static constexpr std::array<rewardc::RewardRange, {}> reward_ranges = {{{{\n      "
        "{}}}}};\n"
        "  static constexpr rewardc::RewardRange reward_range(std::int64_t m) {{\n"
        "    return reward_ranges[static_cast<std::size_t>(m)];\n  }}\n",
        size, table);
  }

  // Members whose one piece differs only in factors that depend on the binder (`visited[i] /
  // (i + 1)`): member m's range is one base range through member m's factors, sorted, when
  // that gives every member's bounds bit for bit (checked here with the members' own factor
  // values, which the emitted factors compute exactly). The base range is read back from a
  // member whose factors invert exactly; nothing when none does.
  std::optional<std::string> scaled_range_code(std::size_t first, const analyzer::Family& family) {
    const Module& lead = d_.modules[first];
    if (lead.pieces.size() != 1) {
      return std::nullopt;
    }
    const analyzer::Term& lead_term = d_.terms[static_cast<std::size_t>(lead.pieces[0].term)];
    if (std::none_of(lead_term.scale.begin(), lead_term.scale.end(),
                     [](const analyzer::ScaleStep& s) { return s.expr != analyzer::no_expr; })) {
      return std::nullopt;
    }
    const auto size = static_cast<std::size_t>(family.size);
    auto piece_of = [&](std::size_t m) -> const analyzer::Piece& {
      return d_.modules[first + m].pieces[0];
    };
    auto term_of = [&](std::size_t m) -> const analyzer::Term& {
      return d_.terms[static_cast<std::size_t>(piece_of(m).term)];
    };
    auto forward = [&](std::size_t m, double x) {
      for (const analyzer::ScaleStep& step : term_of(m).scale) {
        x = step.divide ? x / step.value : x * step.value;
      }
      const double multiplier = piece_of(m).multiplier;
      return multiplier != 1 ? multiplier * x : x;
    };
    auto backward = [&](std::size_t m, double x) {
      const double multiplier = piece_of(m).multiplier;
      x = multiplier != 1 ? x / multiplier : x;
      const std::vector<analyzer::ScaleStep>& scale = term_of(m).scale;
      for (auto step = scale.rbegin(); step != scale.rend(); ++step) {
        x = step->divide ? x * step->value : x / step->value;
      }
      return x;
    };
    auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    // The emitted code's computation: both bounds through the factors, sorted, -0 made 0.
    auto range = [&](std::size_t m, double a, double c) {
      const double p = forward(m, a);
      const double q = forward(m, c);
      return std::array<double, 2>{(q < p ? q : p) + 0.0, (q > p ? q : p) + 0.0};
    };
    for (std::size_t from : {std::size_t{0}, std::size_t{1}, size - 1}) {
      const double a = backward(from, d_.modules[first + from].reward_low);
      const double c = backward(from, d_.modules[first + from].reward_high);
      if (!std::isfinite(a) || !std::isfinite(c)) {
        continue;
      }
      bool exact = true;
      for (std::size_t m = 0; m < size && exact; ++m) {
        const std::array<double, 2> r = range(m, a, c);
        exact = same(r[0], d_.modules[first + m].reward_low) &&
                same(r[1], d_.modules[first + m].reward_high);
      }
      if (!exact) {
        continue;
      }
      return fmt::format(
          "  static rewardc::RewardRange reward_range(std::int64_t m) {{\n"
          "{}"
          "    const double a = {};\n    const double c = {};\n"
          "    return {{(c < a ? c : a) + 0.0, (c > a ? c : a) + 0.0}};\n  }}\n",
          member_binders(family),
          emitter_.scaled(lead_term, lead.pieces[0], &family, double_literal(a)),
          emitter_.scaled(lead_term, lead.pieces[0], &family, double_literal(c)));
    }
    return std::nullopt;
  }

  // The family binders' values for member m, as the reward and range functions read them. A
  // function may read only some (a range scaled by `DUST[c]` does not need `r`).
  static std::string member_binders(const analyzer::Family& family) {
    std::string text;
    for (std::size_t a = 0; a < family.axes.size(); ++a) {
      text +=
          fmt::format("    [[maybe_unused]] const auto {} = static_cast<std::int32_t>({} + {});\n",
                      ExpressionEmitter::binder_variable(family.axes[a].binder), family.axes[a].low,
                      digit_code(family, a));
    }
    return text;
  }

  // `v(0)`, or `v(0) + step * m` when that computes every member's value bit for bit (the
  // generator and the header both round without contraction: -ffp-contract=off).
  template <typename Value>
  static std::optional<std::string> affine_code(Value value, std::size_t size) {
    auto same = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
    const double start = value(0);
    bool constant = true;
    for (std::size_t m = 1; m < size && constant; ++m) {
      constant = same(value(m), start);
    }
    if (constant) {
      return double_literal(start);
    }
    const double step = value(1) - start;
    if (!std::isfinite(start) || !std::isfinite(step)) {
      return std::nullopt;
    }
    for (std::size_t m = 0; m < size; ++m) {
      const double product = step * static_cast<double>(m);
      if (!same(start + product, value(m))) {
        return std::nullopt;
      }
    }
    return fmt::format("{} + {} * static_cast<double>(m)", double_literal(start),
                       double_literal(step));
  }

  // One struct for a lone module or for a whole family; nothing when a family cannot be
  // written as one (the caller writes its members one by one).
  std::optional<std::string> module_struct(std::size_t first, const analyzer::Family* family,
                                           const std::string& type) {
    const Module& m = d_.modules[first];
    std::int64_t size = family == nullptr ? 1 : family->size;
    // The pieces add left to right, `((p0 + p1) + p2) ...`, as the agent sums them. Written
    // opening parentheses first, so that a module of 10^5 pieces is linear work, not a copy of
    // the growing text per piece (which took 12 s for one such module).
    std::string reward;
    try {
      if (m.pieces.size() > 1) {
        reward.assign(m.pieces.size() - 1, '(');
      }
      for (std::size_t p = 0; p < m.pieces.size(); ++p) {
        std::vector<const std::vector<SlotId>*> pins;
        for (std::int64_t k = 0; k < size; ++k) {
          pins.push_back(&d_.modules[first + static_cast<std::size_t>(k)].pieces[p].pinned);
        }
        const analyzer::Term& term = d_.terms[static_cast<std::size_t>(m.pieces[p].term)];
        std::string text = emitter_.piece(term, m.pieces[p], family, pins);
        if (p == 0) {
          reward += text;
        } else {
          reward += " + ";
          reward += text;
          reward += ')';
        }
      }
    } catch (const NonUniformFamily&) {
      return std::nullopt;
    } catch (const std::length_error& e) {
      // Not reached from the analysis: a term long enough to hit the unroll limit makes its
      // group too large to split, and only split terms are unrolled.
      std::optional<analyzer::Span> where;
      if (!m.terms.empty()) {
        where = d_.terms[static_cast<std::size_t>(m.terms[0])].span;
      }
      throw CodegenError(where, e.what());
    }
    if (m.pieces.empty()) {
      reward = "0.0";
    }
    std::string name = family ? family->name : m.name;
    std::string text =
        fmt::format("// {} {}\nstruct {} {{\n", family ? "family" : "module", name, type);
    text += fmt::format("  static constexpr std::uint64_t states = {}ULL;\n", m.states);
    text += fmt::format("  static constexpr std::int64_t family_size = {};\n", size);
    text += fmt::format("  static constexpr bool achievement = {};\n", m.achievement);
    if (m.achievement) {
      std::string offset = "0 * m";
      for (std::size_t k = 0; family && k < m.sensors.size(); ++k) {
        if (m.sensors[k].slot == m.achievement_slot) {
          offset = offset_code(*family, k);
          offset = offset.empty() ? "0 * m" : offset;
        }
      }
      text += fmt::format(
          "  static constexpr std::int32_t achievement_slot([[maybe_unused]] std::int64_t m) "
          "{{\n    return static_cast<std::int32_t>({} + {});\n  }}\n",
          m.achievement_slot, offset);
    }
    if (m.relabel_slot >= 0) {
      // Every member relabels the static slot at the same place of its state (the analysis
      // makes sure), so member m's is member 0's moved as that sensor moves.
      std::string offset = "0 * m";
      for (std::size_t k = 0; family && k < m.sensors.size(); ++k) {
        if (m.sensors[k].slot == m.relabel_slot) {
          offset = offset_code(*family, k);
          offset = offset.empty() ? "0 * m" : offset;
        }
      }
      text += fmt::format(
          "  static constexpr bool relabels = true;\n"
          "  static constexpr std::int32_t relabel_slot([[maybe_unused]] std::int64_t m) "
          "{{\n    return static_cast<std::int32_t>({} + {});\n  }}\n",
          m.relabel_slot, offset);
    }
    text += reward_range_code(first, family);
    text += fmt::format(
        "  static std::uint64_t index([[maybe_unused]] rewardc::Observation obs,\n"
        "                             [[maybe_unused]] std::int64_t m) {{\n"
        "    return {};\n  }}\n",
        index_code(m, family));
    std::string member = family != nullptr ? member_binders(*family) : std::string();
    text += fmt::format(
        "  static double reward([[maybe_unused]] rewardc::Observation obs,\n"
        "                       [[maybe_unused]] std::int32_t action,\n"
        "                       [[maybe_unused]] std::int64_t m) {{\n"
        "{}    return {};\n  }}\n}};\n\n",
        member, reward);
    return text;
  }

  void modules() {
    for (std::size_t k = 0; k < d_.modules.size();) {
      const Module& m = d_.modules[k];
      const analyzer::Family* family =
          m.family >= 0 ? &d_.families[static_cast<std::size_t>(m.family)] : nullptr;
      std::string type = fmt::format("Module{}", groups_.size());
      std::optional<std::string> text = module_struct(k, family, type);
      if (text) {
        out_ += *text;
        groups_.push_back({type, k, family ? static_cast<std::size_t>(family->size) : 1});
        k += family ? static_cast<std::size_t>(family->size) : 1;
        continue;
      }
      // Members whose pieces differ in shape: each member is a type of its own.
      for (std::int32_t i = 0; i < family->size; ++i, ++k) {
        std::string member_type = fmt::format("Module{}", groups_.size());
        out_ += *module_struct(k, nullptr, member_type);
        groups_.push_back({member_type, k, 1});
      }
    }
  }

  void agent() {
    out_ += fmt::format(
        "struct Task {{\n"
        "  static constexpr std::int32_t action_count = {0}::action_count;\n"
        "  static rewardc::ObservationLayout layout() {{ return {0}::layout(); }}\n"
        "  // The agent pays the constant terms where episodes end (rewardc/modular_agent.hpp).\n"
        "  static constexpr double constant_offset = {0}::constant_offset;\n"
        "}};\n\n",
        ns_);
    out_ += "using Modules = rewardc::StaticModules<Task";
    for (const Group& g : groups_) {
      out_ += ", " + g.type;
    }
    out_ += ">;\nusing Agent = rewardc::ModularAgent<Modules>;\n\n";
    out_ += fmt::format(
        "// The arbiter the analysis recommends (or --arbiter chose), the --learner{}.\n"
        "inline rewardc::AgentConfig default_config() {{\n"
        "  rewardc::AgentConfig config;\n"
        "  config.arbiter = rewardc::ArbiterKind::{};\n"
        "  config.learner.kind = rewardc::LearnerKind::{};\n{}"
        "  return config;\n}}\n\n"
        "inline Agent make_agent(const rewardc::ObservationLayout& environment_layout,\n"
        "                        const rewardc::AgentConfig& config = default_config()) {{\n"
        "  return Agent(Modules{{}}, environment_layout, config);\n}}\n\n",
        options_.relabel ? " and --relabel" : "", arbiter_kind(d_.arbiter), learner_,
        options_.relabel ? "  config.relabel = true;\n" : "");
  }

  // An approximate decomposition's residual pairs (docs/merging.md, "Pre-activation"), as data
  // and a function that pre-activates an agent with them: the same runtime function, over the
  // same regions, as `rewardc run --preactivate`, so both start alike bit for bit. Nothing
  // without residual pairs, so that other headers are as before.
  void preactivation() {
    if (residual_pairs_.empty()) {
      return;
    }
    auto list = [](const auto& values, const char* suffix) {
      std::string text;
      for (std::size_t i = 0; i < values.size(); ++i) {
        text += fmt::format("{}{}{}", i == 0 ? "" : ", ", values[i], suffix);
      }
      return text;
    };
    out_ +=
        "// The approximate decomposition's residual pairs: per pair its two modules, their\n"
        "// sensors' slots, and the region where the residual is not zero (mixed-radix indices\n"
        "// over the pair's slots, the last fastest). An agent pre-activated with them starts "
        "with\n"
        "// those merged modules active there, as `rewardc run --preactivate` does.\n"
        "namespace residual {\n";
    for (std::size_t i = 0; i < residual_pairs_.size(); ++i) {
      const analyzer::ResidualPairRegion& r = residual_pairs_[i];
      out_ += fmt::format(
          "// Split {}, pair {}: modules {} and {}.\n"
          "inline constexpr std::array<std::int32_t, {}> first_sensors_{}{{{}}};\n"
          "inline constexpr std::array<std::int32_t, {}> second_sensors_{}{{{}}};\n"
          "inline constexpr std::array<std::int32_t, {}> slots_{}{{{}}};\n"
          "inline constexpr std::array<std::uint64_t, {}> region_{}{{{}}};\n",
          r.split, r.pair, r.modules[0], r.modules[1], r.first_sensors.size(), i,
          list(r.first_sensors, ""), r.second_sensors.size(), i, list(r.second_sensors, ""),
          r.slots.size(), i, list(r.slots, ""), r.region.size(), i, list(r.region, "ULL"));
    }
    out_ += fmt::format(
        "}}  // namespace residual\n\n"
        "inline constexpr std::array<rewardc::ResidualRegion, {}> residual_regions{{{{\n",
        residual_pairs_.size());
    for (std::size_t i = 0; i < residual_pairs_.size(); ++i) {
      const analyzer::ResidualPairRegion& r = residual_pairs_[i];
      out_ += fmt::format(
          "    {{{}, {}, residual::first_sensors_{}, residual::second_sensors_{}, "
          "residual::slots_{},\n     residual::region_{}, {}}},\n",
          r.modules[0], r.modules[1], i, i, i, i, double_literal(r.max_abs));
    }
    out_ +=
        "}};\n\n"
        "// Pre-activates the residual pairs' merged modules in `agent` (made with merging on),\n"
        "// between episodes: each pair whose states fit what the bound on merged states leaves,\n"
        "// in order; the outcomes say which were skipped.\n"
        "inline std::vector<rewardc::PreactivationOutcome> preactivate(Agent& agent) {\n"
        "  return rewardc::preactivate_residuals(agent, "
        "std::span<const rewardc::ResidualRegion>(residual_regions));\n"
        "}\n\n";
  }

  void rewards() {
    out_ += fmt::format(
        "// R(obs, action) of the spec: obs is the state reached, action the action taken.\n"
        "inline double reward([[maybe_unused]] const std::int32_t* obs,\n"
        "                     [[maybe_unused]] int action) {{\n  return {};\n}}\n\n",
        emitter_.reward());
    out_ +=
        "// Module k's reward, k in 0 .. module_count - 1, family members one by one.\n"
        "inline double module_reward(int k, const std::int32_t* obs, int action) {\n"
        "  const rewardc::Observation o(obs, static_cast<std::size_t>(slot_count));\n";
    for (const Group& g : groups_) {
      out_ += fmt::format(
          "  if (k >= {0} && k < {1}) {{\n    return {2}::reward(o, action, k - {0});\n  }}\n",
          g.first, g.first + g.size, g.type);
    }
    out_ += "  throw std::out_of_range(\"module_reward: no module \" + std::to_string(k));\n}\n\n";
    out_ +=
        "// Module k's reward range as the analysis found it (`rewardc analyze`, \"reward lo .. "
        "hi\"):\n"
        "// what the arbitration statistics judge its values against.\n"
        "inline rewardc::RewardRange module_reward_range(int k) {\n";
    for (const Group& g : groups_) {
      out_ += fmt::format(
          "  if (k >= {0} && k < {1}) {{\n    return {2}::reward_range(k - {0});\n  }}\n", g.first,
          g.first + g.size, g.type);
    }
    out_ +=
        "  throw std::out_of_range(\"module_reward_range: no module \" + std::to_string(k));\n}"
        "\n\n";
  }

  struct Group {
    std::string type;
    std::size_t first = 0;
    std::size_t size = 1;
  };

  const Model& model_;
  const Decomposition& d_;
  const HeaderOptions& options_;
  ExpressionEmitter emitter_;
  std::string out_;
  std::string ns_;
  std::string learner_;
  std::vector<std::string> sensor_names_;
  std::vector<std::string> action_names_;
  std::vector<std::string> let_names_;
  std::vector<std::string> enum_names_;
  std::map<std::int32_t, analyzer::Span> enum_spans_;
  std::vector<Group> groups_;
  std::vector<analyzer::ResidualPairRegion> residual_pairs_;
};

}  // namespace

std::string generate_header(const Model& model, const Decomposition& decomposition,
                            const HeaderOptions& options) {
  return HeaderWriter(model, decomposition, options).run();
}

}  // namespace rewardc::codegen
