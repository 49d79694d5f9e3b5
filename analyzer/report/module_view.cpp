#include <algorithm>
#include <cmath>
#include <map>

#include <fmt/format.h>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/report/report.hpp"

namespace rewardc::analyzer {

std::vector<ModuleView> module_views(const Model& model, const Decomposition& d) {
  std::vector<ModuleView> views;
  for (const Module& m : d.modules) {
    if (m.family >= 0 && m.member > 0) {
      continue;
    }
    ModuleView& v = views.emplace_back();
    v.module = &m;
    v.reward_low = m.reward_low;
    v.reward_high = m.reward_high;
    v.sign = m.sign;
    v.lowest = &m;
    v.highest = &m;
    v.narrowest = &m;
    if (m.family >= 0) {
      const Family& f = d.families[static_cast<std::size_t>(m.family)];
      auto member = [&](std::int64_t k) -> const Module& {
        return d.modules[static_cast<std::size_t>(f.first_module + k)];
      };
      v.family = &f;
      v.name = f.name;
      v.count = f.size;
      for (std::size_t k = 0; k < m.sensors.size(); ++k) {
        v.sensor_names.push_back(
            family_slot_name(model, f, [&](std::int64_t x) { return member(x).sensors[k].slot; }));
      }
      for (std::size_t k = 0; k < m.reward_slots.size(); ++k) {
        v.reward_names.push_back(
            family_slot_name(model, f, [&](std::int64_t x) { return member(x).reward_slots[k]; }));
      }
      for (std::size_t k = 0; k < m.sensors.size(); ++k) {
        const Module* reward_of = nullptr;
        Why why = m.sensors[k].why;
        for (std::int64_t x = 0; x < f.size; ++x) {
          const Why here = member(x).sensors[k].why;
          if (here == Why::reward && m.sensors[k].why != Why::reward) {
            reward_of = &member(x);
          } else if (here != Why::reward && m.sensors[k].why == Why::reward) {
            reward_of = &m;
            why = here;
          }
        }
        v.reward_of.push_back(reward_of);
        v.why.push_back(why);
      }
      bool exact = range_exact(m);
      bool negative = proved_negative(m);
      bool positive = proved_positive(m);
      for (std::int32_t k = 1; k < f.size; ++k) {
        const Module& member = d.modules[static_cast<std::size_t>(f.first_module + k)];
        exact = exact && range_exact(member);
        negative = negative || proved_negative(member);
        positive = positive || proved_positive(member);
        v.ranges_differ = v.ranges_differ || member.reward_low != m.reward_low ||
                          member.reward_high != m.reward_high;
        if (member.reward_high - member.reward_low <
            v.narrowest->reward_high - v.narrowest->reward_low) {
          v.narrowest = &member;
        }
        if (member.reward_low < v.reward_low) {
          v.reward_low = member.reward_low;
          v.lowest = &member;
        }
        if (member.reward_high > v.reward_high) {
          v.reward_high = member.reward_high;
          v.highest = &member;
        }
      }
      v.sign = sign_of(v.reward_low, v.reward_high, exact, negative, positive);
    } else {
      v.name = m.name;
      for (const SensorUse& use : m.sensors) {
        v.sensor_names.push_back(model.slots[static_cast<std::size_t>(use.slot)].name);
        v.reward_of.push_back(nullptr);
        v.why.push_back(use.why);
      }
      v.reward_names = model.slot_names(m.reward_slots);
    }
  }
  return views;
}

std::string member_binding_text(const Model& model, const Decomposition& d, const Module& member) {
  const Family& f = d.families[static_cast<std::size_t>(member.family)];
  std::vector<std::string> values;
  for (std::size_t a = 0; a < f.axes.size(); ++a) {
    values.push_back(fmt::format("{} = {}",
                                 model.binders[static_cast<std::size_t>(f.axes[a].binder)].name,
                                 f.value(member.member, a)));
  }
  return fmt::format("{}", fmt::join(values, ", "));
}

std::string family_axes_text(const Model& model, const Family& family) {
  std::vector<std::string> axes;
  for (const FamilyAxis& axis : family.axes) {
    axes.push_back(fmt::format("{} = {} .. {}",
                               model.binders[static_cast<std::size_t>(axis.binder)].name, axis.low,
                               axis.high));
  }
  return fmt::format("{}", fmt::join(axes, ", "));
}

std::vector<std::string> chain_names(const Model& model, const Decomposition&,
                                     const ModuleView& view, std::size_t k) {
  std::vector<std::string> names;
  const Module& m = *view.module;
  for (SlotId s : m.sensors[k].chain) {
    auto it = std::find_if(m.sensors.begin(), m.sensors.end(),
                           [&](const SensorUse& use) { return use.slot == s; });
    if (it != m.sensors.end()) {
      names.push_back(view.sensor_names[static_cast<std::size_t>(it - m.sensors.begin())]);
    } else {
      names.push_back(model.slots[static_cast<std::size_t>(s)].name);
    }
  }
  return names;
}

std::string chain_text(const Model& model, const Decomposition& d, const ModuleView& view,
                       std::size_t k) {
  const std::vector<SlotId>& chain = view.module->sensors[k].chain;
  std::vector<std::string> names = chain_names(model, d, view, k);
  std::string text;
  for (std::size_t link = 0; link + 1 < chain.size(); ++link) {
    // A link follows the clause of the slot it starts from, or the default when it has none.
    const Slot& from = model.slots[static_cast<std::size_t>(chain[link])];
    bool clause = model.sensors[static_cast<std::size_t>(from.sensor)].has_depends;
    text += link == 0 ? names[link] : ", which";
    text += clause
                ? fmt::format(" depends on {}", names[link + 1])
                : fmt::format(" has no 'depends on', so by default depends on {}", names[link + 1]);
  }
  return text;
}

std::string span_text(const grammar::SourceFile& source, Span span) {
  const std::string& text = source.text();
  std::uint32_t end = std::min<std::uint32_t>(span.end, static_cast<std::uint32_t>(text.size()));
  std::uint32_t begin = std::min(span.begin, end);
  std::string result;
  bool space = false;
  // Collapses line breaks, runs of blanks and comments, so a multi-line term reads as one line.
  // The language has no `//` operator and no strings, so these are always comments.
  for (std::uint32_t i = begin; i < end; ++i) {
    char c = text[i];
    if (c == '/' && i + 1 < end && (text[i + 1] == '/' || text[i + 1] == '*')) {
      std::size_t close = text[i + 1] == '/' ? text.find('\n', i) : text.find("*/", i + 2);
      i = close == std::string::npos || close >= end
              ? end
              : static_cast<std::uint32_t>(text[i + 1] == '/' ? close : close + 1);
      space = !result.empty();
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
      space = !result.empty();
      continue;
    }
    if (space) {
      result += ' ';
      space = false;
    }
    result += c;
  }
  return result;
}

namespace {

// The part of a term that no other line of its module may share: where it is written, what
// was distributed onto it and the values of every binder but the one that runs along the line.
std::string line_key(const TermLine& line, const std::vector<ScaleStep>& outside,
                     std::size_t varying) {
  // The same text may stand inside and outside a sum (a `let` used in both).
  std::string key = fmt::format("{}:{}:{}:{}:{}", line.span.begin, line.span.end, line.text,
                                line.binders.size(), varying);
  for (const ScaleStep& step : outside) {
    key += fmt::format(";{}{}", step.divide ? '/' : '*', step.value);
  }
  for (std::size_t k = 0; k < line.binders.size(); ++k) {
    if (k != varying) {
      key +=
          fmt::format(";{}={}..{}", line.binders[k].name, line.binders[k].lo, line.binders[k].hi);
    }
  }
  return key;
}

}  // namespace

std::vector<TermLine> term_lines(const Model& model, const Decomposition& d,
                                 const grammar::SourceFile& source, const ModuleView& view) {
  std::vector<TermLine> lines;
  // The last line of each key, which the next member of its sum may extend.
  std::map<std::string, std::size_t> last_line;
  // The family's binders, whose values its members take.
  auto family_axis = [&](std::int32_t binder) -> const FamilyAxis* {
    if (view.family == nullptr) {
      return nullptr;
    }
    for (const FamilyAxis& axis : view.family->axes) {
      if (axis.binder == binder) {
        return &axis;
      }
    }
    return nullptr;
  };
  for (std::int32_t index : view.module->terms) {
    const Term& term = d.terms[static_cast<std::size_t>(index)];
    TermLine line;
    line.span = term.span;
    std::vector<ScaleStep> outside(term.scale.begin() + static_cast<std::ptrdiff_t>(std::min(
                                                            term.written_steps, term.scale.size())),
                                   term.scale.end());
    bool negative = false;
    std::vector<std::string> factors;
    for (const ScaleStep& step : outside) {
      if (step.expr != no_expr) {
        // A factor of the binder, which a family's members take different values of: quoted
        // as written (`times (i + 1)`), its sign inside the quote, and left out of `factor`.
        factors.push_back(fmt::format("{} {}", step.divide ? "divided by" : "times",
                                      span_text(source, model.node(step.expr).span)));
        continue;
      }
      negative = negative != (step.value < 0);
      double magnitude = std::fabs(step.value);
      if (magnitude != 1) {
        line.factor = step.divide ? line.factor / magnitude : line.factor * magnitude;
        factors.push_back(fmt::format("{} {}", step.divide ? "divided by" : "times", magnitude));
      }
    }
    line.factor_text = fmt::format("{}", fmt::join(factors, ", "));
    line.text = (negative ? "- " : "") + span_text(source, term.span);
    // The binder that runs along a line: the innermost, but not a family's, whose values the
    // family's members take.
    std::size_t varying = term.bindings.size();
    for (std::size_t k = 0; k < term.bindings.size(); ++k) {
      const Binding& b = term.bindings[k];
      std::int32_t hi = b.value;
      if (const FamilyAxis* axis = family_axis(b.binder)) {
        hi = axis->high;
      } else {
        varying = k;
      }
      line.binders.push_back({model.binders[static_cast<std::size_t>(b.binder)].name, b.value, hi});
    }
    std::string key = line_key(line, outside, varying);
    auto found = last_line.find(key);
    if (found != last_line.end()) {
      TermLine& last = lines[found->second];
      if (varying == term.bindings.size()) {
        ++last.count;
        continue;
      }
      std::int32_t value = term.bindings[varying].value;
      BinderRange& run = last.binders[varying];
      if (value >= run.lo && value <= run.hi) {
        ++last.count;
        continue;
      }
      if (value == run.hi + 1) {
        ++run.hi;
        ++last.count;
        ++last.values;
        continue;
      }
    }
    last_line[key] = lines.size();
    lines.push_back(std::move(line));
  }
  return lines;
}

std::string term_line_text(const TermLine& line) {
  std::string text = line.text;
  if (!line.factor_text.empty()) {
    text += "  " + line.factor_text;
  }
  if (!line.binders.empty()) {
    std::vector<std::string> values;
    for (const BinderRange& b : line.binders) {
      values.push_back(b.lo == b.hi ? fmt::format("{} = {}", b.name, b.lo)
                                    : fmt::format("{} = {} .. {}", b.name, b.lo, b.hi));
    }
    text += fmt::format("  for {}", fmt::join(values, ", "));
  }
  if (line.count != line.values) {
    text += fmt::format("  ({} terms)", line.count);
  }
  return text;
}

std::vector<SlotId> moved_pins(const Model& model, const Decomposition& d, const Module& m) {
  std::vector<SlotId> slots;
  for (const Piece& p : m.pieces) {
    for (SlotId s : p.pinned) {
      auto i = static_cast<std::size_t>(s);
      if (d.pin_values[i] != model.slots[i].domain.low) {
        slots.push_back(s);
      }
    }
  }
  std::sort(slots.begin(), slots.end());
  slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
  return slots;
}

}  // namespace rewardc::analyzer
