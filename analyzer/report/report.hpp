// The decomposition report in the three forms `rewardc analyze` writes: text for people,
// JSON for tools (its schema is in docs/report.md) and DOT for a picture.
#pragma once

#include <string>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/model.hpp"
#include "grammar/source_file.hpp"

namespace rewardc::analyzer {

std::string report_text(const Model& model, const Decomposition& decomposition,
                        const grammar::SourceFile& source);
std::string report_json(const Model& model, const Decomposition& decomposition,
                        const grammar::SourceFile& source);
std::string report_dot(const Model& model, const Decomposition& decomposition,
                       const grammar::SourceFile& source);

// What the reports say about one module or one family: the rows of the report.
struct ModuleView {
  const Module* module = nullptr;  // the module, or a family's first member
  const Family* family = nullptr;
  std::string name;
  std::vector<std::string> sensor_names;  // module->sensors[k], with the binder in a family
  std::vector<std::string> reward_names;  // module->reward_slots[k], likewise
  // Per sensor of a family: the member whose reward it is, where it is that member's reward
  // and the other members' dependency (`sensor lamp[N] : bool depends on lamp`); else null.
  std::vector<const Module*> reward_of;
  // Per sensor, why the members other than reward_of[k] see it (module->sensors[k].why when
  // every member sees it for the same reason).
  std::vector<Why> why;
  std::int32_t count = 1;  // modules it stands for
  // The reward range over the modules it stands for, and its sign: a family's members may
  // differ (`(i + 1) * visited[i]`), and then `lowest` and `highest` are the members whose
  // bounds are the lowest and highest, `narrowest` the one whose range is narrowest (the first
  // such; each the module when they agree).
  double reward_low = 0;
  double reward_high = 0;
  SignClass sign = SignClass::non_negative;
  bool ranges_differ = false;
  const Module* lowest = nullptr;
  const Module* highest = nullptr;
  const Module* narrowest = nullptr;
};

// `r = 0 .. 9, c = 0 .. 9`: a family's binders and the values its members take.
std::string family_axes_text(const Model& model, const Family& family);

// `i = 3`, `r = 1, c = 2`: the binder values of a family's member.
std::string member_binding_text(const Model& model, const Decomposition& decomposition,
                                const Module& member);

// One view per family and per module outside a family, in module order.
std::vector<ModuleView> module_views(const Model& model, const Decomposition& decomposition);

// The chain of sensor k of a view, link by link, each by its rule: `visited[i] depends on
// x`, `light depends on light_dist, which depends on z`, `visited[i] has no 'depends on', so
// by default depends on x`.
std::string chain_text(const Model& model, const Decomposition& decomposition,
                       const ModuleView& view, std::size_t k);

// The chain of sensor k of a view, as names (with the binder in a family).
std::vector<std::string> chain_names(const Model& model, const Decomposition& decomposition,
                                     const ModuleView& view, std::size_t k);

// `every split is proved (10 modules by construction, ...)`: what the splits rest on, for
// every format.
std::string proof_summary(const Decomposition& decomposition);

// When an episode ends, as the spec declares it (`terminates`), for the text and DOT reports.
std::string termination_text(const Model& model, const grammar::SourceFile& source);

// The slots that the module's pieces pin at a value other than their domain's lowest, sorted:
// what the report must name, since the lowest is the documented default.
std::vector<SlotId> moved_pins(const Model& model, const Decomposition& decomposition,
                               const Module& module);

// The text of a span in the source, on one line: comments dropped, each run of blanks and
// line breaks one space.
std::string span_text(const grammar::SourceFile& source, Span span);

// A binder's values on a term line: one value (lo == hi), or a consecutive run.
struct BinderRange {
  std::string name;
  std::int32_t lo = 0;
  std::int32_t hi = 0;
};

// One line of a module's terms, the same in every format: a term as written, or the members of
// a sum that differ only in one binder's value, consecutive values in one line. docs/report.md
// describes the quoting.
struct TermLine {
  Span span;         // the quoted source text
  std::string text;  // the sign it enters the reward with, then that text: `- 5 * b`
  // The factors distributed onto it from around its text (`2 * (a + b)` onto `a`): their
  // magnitude (their sign is in `text`), and how the text report says them (`times 2`).
  double factor = 1;
  std::string factor_text;
  std::vector<BinderRange> binders;  // its enclosing sums' binders, outermost first
  // The terms it stands for, in each module of a family: the values of its last varying
  // binder, more where a `let` makes the same term twice.
  std::int64_t count = 1;
  std::int64_t values = 1;  // values of that binder on the line
};

// The term lines that the text and DOT reports show per module, before `and N more`.
inline constexpr std::size_t shown_term_lines = 5;

// The term lines of a view. In a family the family's binder takes the members' values.
std::vector<TermLine> term_lines(const Model& model, const Decomposition& decomposition,
                                 const grammar::SourceFile& source, const ModuleView& view);

// A term line as the text and DOT reports write it: `- (x == k)  times 0.5  for k = 0 .. 1`.
std::string term_line_text(const TermLine& line);

}  // namespace rewardc::analyzer
