// The random spec generator: its specs are valid and decompose, it is deterministic, and across
// 300 seeds (150 in the sanitizer pass, tests/support/sample.hpp) it uses every construct of
// the language (counted in the IR and in the text), each in at least 3 specs.
#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <catch2/catch.hpp>

#include "tests/support/analysis.hpp"
#include "tests/support/front_end.hpp"
#include "tests/support/sample.hpp"
#include "tests/support/spec_generator.hpp"

using namespace rewardc::analyzer;
using rewardc::testing::generate_spec;
using rewardc::testing::run_analysis;
using rewardc::testing::run_front_end;

namespace {

constexpr int seed_count = rewardc::testing::sample_count(300);

// Counts, per construct, the specs that use it.
class Coverage {
 public:
  void add(const std::string& construct, bool present) { counts_[construct] += present ? 1 : 0; }
  int count(const std::string& construct) const {
    auto it = counts_.find(construct);
    return it == counts_.end() ? -1 : it->second;
  }
  std::string summary() const {
    std::string text;
    for (const auto& [name, n] : counts_) {
      text += name + ": " + std::to_string(n) + "\n";
    }
    return text;
  }

 private:
  std::map<std::string, int> counts_;
};

bool is_comparison(Op op) {
  return op == Op::equal || op == Op::not_equal || op == Op::less || op == Op::less_equal ||
         op == Op::greater || op == Op::greater_equal;
}

bool is_arithmetic(Op op) {
  return op == Op::negate || op == Op::add || op == Op::subtract || op == Op::multiply ||
         op == Op::divide || op == Op::min || op == Op::max || op == Op::abs || op == Op::sum;
}

// Whether the subtree at `e` contains a node with `op`, or the node `target`.
bool contains(const Model& m, ExprId e, Op op, ExprId target = no_expr) {
  if (e == target) {
    return true;
  }
  const Node& n = m.node(e);
  if (target == no_expr && n.op == op) {
    return true;
  }
  return std::any_of(n.operands.begin(), n.operands.end(),
                     [&](ExprId o) { return contains(m, o, op, target); });
}

// Whether `e` is reachable from the reward (lets that are declared but unused are not).
void mark_reachable(const Model& m, ExprId e, std::vector<bool>& seen) {
  if (seen[static_cast<std::size_t>(e)]) {
    return;
  }
  seen[static_cast<std::size_t>(e)] = true;
  for (ExprId o : m.node(e).operands) {
    mark_reachable(m, o, seen);
  }
}

void count_model(const Model& m, const Decomposition& d, const std::string& text, Coverage& c) {
  std::vector<bool> live(m.nodes.size(), false);
  mark_reachable(m, m.reward, live);
  std::set<Op> ops;
  std::vector<int> parents(m.nodes.size(), 0);
  bool compare_numbers = false, compare_enums = false, compare_actions = false;
  bool bool_as_number = false, divide_constant = false, divide_guarded = false;
  bool max_many = false, min_many = false, sum_in_nonadditive = false, nested_sum = false;
  bool binder_index = false, elif_chain = false;
  for (std::size_t k = 0; k < m.nodes.size(); ++k) {
    if (!live[k]) {
      continue;
    }
    const Node& n = m.nodes[k];
    ops.insert(n.op);
    for (ExprId o : n.operands) {
      ++parents[static_cast<std::size_t>(o)];
    }
    if (is_comparison(n.op)) {
      TypeKind t = m.node(n.operands[0]).type.kind;
      compare_numbers |= t == TypeKind::number;
      compare_enums |= t == TypeKind::enumeration;
      compare_actions |= t == TypeKind::action;
    }
    if (is_arithmetic(n.op)) {
      for (ExprId o : n.operands) {
        bool_as_number |= m.node(o).type.kind == TypeKind::boolean;
      }
    }
    if (n.op == Op::divide) {
      bool constant = m.node(n.operands[1]).op == Op::constant;
      divide_constant |= constant;
      divide_guarded |= !constant;
    }
    max_many |= n.op == Op::max && n.operands.size() > 2;
    min_many |= n.op == Op::min && n.operands.size() > 2;
    if (n.op == Op::max || n.op == Op::min) {
      for (ExprId o : n.operands) {
        sum_in_nonadditive |= m.node(o).op == Op::sum;
      }
    }
    if (n.op == Op::sum) {
      nested_sum |= contains(m, n.operands[0], Op::sum);
    }
    if (n.op == Op::indexed_slot) {
      for (ExprId o : n.operands) {
        binder_index |= m.node(o).op != Op::binder && contains(m, o, Op::binder);
      }
    }
    if (n.op == Op::select) {
      elif_chain |= m.node(n.operands[2]).op == Op::select;
    }
  }
  static const std::vector<std::pair<Op, const char*>> op_names = {
      {Op::constant, "op constant"},
      {Op::slot, "op slot"},
      {Op::indexed_slot, "op indexed_slot"},
      {Op::binder, "op binder"},
      {Op::action, "op action"},
      {Op::negate, "op negate"},
      {Op::logical_not, "op not"},
      {Op::add, "op add"},
      {Op::subtract, "op subtract"},
      {Op::multiply, "op multiply"},
      {Op::divide, "op divide"},
      {Op::equal, "op =="},
      {Op::not_equal, "op !="},
      {Op::less, "op <"},
      {Op::less_equal, "op <="},
      {Op::greater, "op >"},
      {Op::greater_equal, "op >="},
      {Op::logical_and, "op and"},
      {Op::logical_or, "op or"},
      {Op::select, "op select"},
      {Op::min, "op min"},
      {Op::max, "op max"},
      {Op::abs, "op abs"},
      {Op::sum, "op sum"},
      {Op::all, "op all"},
      {Op::any, "op any"},
      {Op::element, "op element (a const array indexed by a binder)"},
  };
  for (const auto& [op, name] : op_names) {
    c.add(name, ops.count(op) > 0);
  }
  c.add("compare numbers", compare_numbers);
  c.add("compare enumeration values", compare_enums);
  c.add("compare action", compare_actions);
  c.add("bool as number", bool_as_number);
  c.add("divide by constant", divide_constant);
  c.add("divide by sensor expression", divide_guarded);
  c.add("max of more than 2", max_many);
  c.add("min of more than 2", min_many);
  c.add("sum inside min/max", sum_in_nonadditive);
  c.add("nested sum", nested_sum);
  c.add("index computed from a binder", binder_index);
  c.add("elif", elif_chain);

  // Lets: used several times (a let's value has several parents), nested (one let's value
  // inside another's).
  bool let_reused = false, let_nested = false;
  for (const Let& l : m.lets) {
    if (!live[static_cast<std::size_t>(l.value)]) {
      continue;
    }
    let_reused |= parents[static_cast<std::size_t>(l.value)] + (l.value == m.reward) > 1;
    for (const Let& inner : m.lets) {
      let_nested |= &inner != &l && contains(m, l.value, Op::constant, inner.value);
    }
  }
  c.add("let used several times", let_reused);
  c.add("nested let", let_nested);

  // Declarations.
  bool scalar = false, one_d = false, two_d = false, offset_dim = false, named_index = false;
  bool boolean = false, integer = false, negative = false, enumeration = false;
  bool latched = false, depends = false;
  for (const Sensor& s : m.sensors) {
    scalar |= s.dimensions.empty();
    one_d |= s.dimensions.size() == 1;
    two_d |= s.dimensions.size() == 2;
    for (const Dimension& dim : s.dimensions) {
      offset_dim |= dim.low < 0;
      named_index |= !dim.index_name.empty();
    }
    boolean |= s.domain.kind == DomainKind::boolean;
    integer |= s.domain.kind == DomainKind::integer;
    negative |= s.domain.kind == DomainKind::integer && s.domain.low < 0;
    enumeration |= s.domain.kind == DomainKind::enumeration;
    latched |= s.latched;
    depends |= s.has_depends;
  }
  bool shared_member = false;
  for (std::size_t a = 0; a < m.enumerations.size(); ++a) {
    for (std::size_t b = a + 1; b < m.enumerations.size(); ++b) {
      for (const std::string& x : m.enumerations[a].members) {
        const auto& other = m.enumerations[b].members;
        shared_member |= std::find(other.begin(), other.end(), x) != other.end();
      }
    }
  }
  c.add("scalar sensor", scalar);
  c.add("1-D array", one_d);
  c.add("2-D array", two_d);
  c.add("dimension with negative low", offset_dim);
  c.add("named index", named_index);
  c.add("bool domain", boolean);
  c.add("integer domain", integer);
  c.add("negative integer domain", negative);
  c.add("enumeration domain", enumeration);
  c.add("two enumerations sharing a member", shared_member);
  c.add("latched", latched);
  c.add("depends on", depends);
  c.add("actions: several", m.actions.size() > 1);

  // From the text: what the IR no longer shows.
  auto has = [&](const char* pattern) { return std::regex_search(text, std::regex(pattern)); };
  c.add("const from earlier consts", has(R"(const C\d = [^;]*C\d)"));
  c.add("several action declarations", has(R"(\naction [^;]*;[\s\S]*\naction )"));
  c.add("sum with one binder", has(R"(sum\(\w+ : [^,)]*\))"));
  c.add("sum with several binders", has(R"(sum\(\w+ : [^,)]*, \w+ :)"));
  c.add("index i+1", has(R"(\[\w+\+1\])"));
  c.add("index i - 1", has(R"(\[\w+ - 1\])"));
  c.add("index C-1-i", has(R"(\[C\d-1-\w+\])"));
  c.add("guarded division", has(R"((!= 0 then|== 0 then|!= 0 and|== 0 or))"));
  c.add("sum body extends over *", has(R"(sum\([^)]*\) \w+(\[[^\]]*\])* \* )"));
  bool whole_array = false, element = false;
  std::regex clause(R"(depends on ([^;]*);)");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), clause);
       it != std::sregex_iterator(); ++it) {
    std::stringstream names((*it)[1].str());
    std::string name;
    while (std::getline(names, name, ',')) {
      name.erase(0, name.find_first_not_of(' '));
      if (name.find('[') != std::string::npos) {
        element = true;
      } else if (auto s = m.find_sensor(name)) {
        whole_array |= !m.sensors[static_cast<std::size_t>(*s)].dimensions.empty();
      }
    }
  }
  c.add("depends on a whole array", whole_array);
  c.add("depends on a named element", element);

  // The decomposition: folded constants, semantic splits, non-separable groups, families.
  bool split = false, kept_together = false, family = false, achievement = false;
  for (const Module& mod : d.modules) {
    split |= mod.split != SplitMethod::syntactic && mod.split_parts > 1;
    kept_together |= mod.reward_slots.size() > 1 && mod.split_parts == 1;
    family |= mod.family >= 0;
    achievement |= mod.achievement;
  }
  c.add("constant term folded", !d.constant_terms.empty());
  c.add("coupled terms split semantically", split);
  c.add("non-separable module", kept_together);
  c.add("family", family);
  // Families beyond one binder: members that differ in a factor of their binder, and families over
  // several binders.
  bool weighted_family = false, multi_axis_family = false;
  for (const Family& f : d.families) {
    multi_axis_family |= f.axes.size() >= 2;
    const Module& first = d.modules[static_cast<std::size_t>(f.first_module)];
    for (std::int32_t t : first.terms) {
      for (const ScaleStep& step : d.terms[static_cast<std::size_t>(t)].scale) {
        weighted_family |= step.expr != no_expr;
      }
    }
  }
  c.add("family weighted by its binder", weighted_family);
  c.add("family over several binders", multi_axis_family);
  c.add("let with parameters", has(R"(let \w+\()"));
  std::regex enum_pair(R"(if (\w+) (==|!=) (\w+) then)");
  bool different_enumerations = false;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), enum_pair);
       it != std::sregex_iterator(); ++it) {
    auto a = m.find_sensor((*it)[1].str());
    auto b = m.find_sensor((*it)[3].str());
    if (a && b) {
      const Domain& da = m.sensors[static_cast<std::size_t>(*a)].domain;
      const Domain& db = m.sensors[static_cast<std::size_t>(*b)].domain;
      different_enumerations |= da.kind == DomainKind::enumeration &&
                                db.kind == DomainKind::enumeration &&
                                da.enumeration != db.enumeration;
    }
  }
  c.add("two enumerations compared by member", different_enumerations);
  c.add("achievement", achievement);
  c.add("verification by sampling", d.verification == VerificationMethod::sampling);
}

// log2 of the total state space: the product of every slot's domain size.
double log2_states(const Model& m) {
  double total = 0;
  for (const Slot& s : m.slots) {
    total += std::log2(double(s.domain.size()));
  }
  return total;
}

}  // namespace

TEST_CASE("spec generator: the same seed gives the same spec, others differ", "[generator]") {
  CHECK(generate_spec(7, "t") == generate_spec(7, "t"));
  CHECK(generate_spec(7, "t") != generate_spec(8, "t"));
  CHECK(generate_spec(7, "other").find("task other;") != std::string::npos);
}

TEST_CASE("spec generator: random specs resolve, decompose, and cover the language",
          "[generator]") {
  Coverage coverage;
  int small = 0, large = 0;
  std::uint64_t largest_module = 0;
  for (int seed = 0; seed < seed_count; ++seed) {
    std::string text = generate_spec(static_cast<std::uint64_t>(seed), "t" + std::to_string(seed));
    INFO("seed " << seed << "\n" << text);
    auto front = run_front_end(text);
    INFO(front.diagnostics);
    REQUIRE(front.error_count == 0);
    REQUIRE(front.model);
    auto analysis = run_analysis(text);
    INFO(analysis.diagnostics);
    REQUIRE(analysis.decomposition);
    const Decomposition& d = *analysis.decomposition;
    // `rewardc compile` refuses a reward without modules (a constant one).
    CHECK_FALSE(d.modules.empty());
    for (const Module& mod : d.modules) {
      largest_module = std::max(largest_module, mod.states);
    }
    double states = log2_states(analysis.model);
    CHECK(states <= 20);
    (states <= 16 ? small : large) += 1;
    count_model(analysis.model, d, text, coverage);
  }
  INFO(coverage.summary());
  // Both paths of the differential tests: enumerated (<= 2^16 states) and sampled.
  INFO("small " << small << ", large " << large << ", largest module " << largest_module);
  CHECK(small >= seed_count / 2);
  CHECK(large >= 20);
  // Far below the default --max-states of 2^24.
  CHECK(largest_module <= (std::uint64_t{1} << 20));
  const char* constructs[] = {"op constant",
                              "op slot",
                              "op indexed_slot",
                              "op binder",
                              "op action",
                              "op negate",
                              "op not",
                              "op add",
                              "op subtract",
                              "op multiply",
                              "op divide",
                              "op ==",
                              "op !=",
                              "op <",
                              "op <=",
                              "op >",
                              "op >=",
                              "op and",
                              "op or",
                              "op select",
                              "op min",
                              "op max",
                              "op abs",
                              "op sum",
                              "compare numbers",
                              "compare enumeration values",
                              "compare action",
                              "bool as number",
                              "divide by constant",
                              "divide by sensor expression",
                              "max of more than 2",
                              "min of more than 2",
                              "sum inside min/max",
                              "nested sum",
                              "index computed from a binder",
                              "elif",
                              "let used several times",
                              "nested let",
                              "scalar sensor",
                              "1-D array",
                              "2-D array",
                              "dimension with negative low",
                              "named index",
                              "bool domain",
                              "integer domain",
                              "negative integer domain",
                              "enumeration domain",
                              "two enumerations sharing a member",
                              "latched",
                              "depends on",
                              "actions: several",
                              "const from earlier consts",
                              "several action declarations",
                              "sum with one binder",
                              "sum with several binders",
                              "index i+1",
                              "index i - 1",
                              "index C-1-i",
                              "sum body extends over *",
                              "guarded division",
                              "depends on a whole array",
                              "depends on a named element",
                              "constant term folded",
                              "coupled terms split semantically",
                              "non-separable module",
                              "family",
                              "family weighted by its binder",
                              "family over several binders",
                              "op all",
                              "op any",
                              "op element (a const array indexed by a binder)",
                              "let with parameters",
                              "two enumerations compared by member",
                              "achievement",
                              "verification by sampling"};
  for (const char* name : constructs) {
    INFO(name);
    // A handful of specs at least, so that a construct is not covered by luck alone.
    CHECK(coverage.count(name) >= 3);
  }
}
