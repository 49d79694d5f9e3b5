// The random spec generator: declarations sized to a state budget, then a reward built from
// term templates (one per construct the tests must see) and a typed random expression grammar.
// Over 600 lines as one class on purpose: every part draws from the one seeded stream and the
// one table of what is declared, and splitting it would change the specs a seed gives.
#include "tests/support/spec_generator.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <rewardc/rng.hpp>

namespace rewardc::testing {

namespace {

// SplitMix64, so that a seed means the same spec everywhere (std distributions differ between
// standard libraries).
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : mix_(seed) {}
  std::uint64_t next() { return mix_.next(); }
  // Uniform in [0, n).
  int below(int n) { return static_cast<int>(next() % static_cast<std::uint64_t>(n)); }
  // Uniform in [low, high].
  int between(int low, int high) { return low + below(high - low + 1); }
  bool chance(int percent) { return below(100) < percent; }
  template <typename T>
  const T& pick(const std::vector<T>& items) {
    return items[static_cast<std::size_t>(below(static_cast<int>(items.size())))];
  }

 private:
  rewardc::SplitMix64 mix_;
};

enum class Kind { boolean, integer, enumeration };

struct Dim {
  int low = 0;
  int high = 0;
  std::string index_name;  // `[i : 3]`
  std::string size_const;  // declared as `[C]`: the dimension is 0 .. C-1
  std::string text;        // as declared
};

struct SensorInfo {
  std::string name;
  std::vector<Dim> dims;
  Kind kind = Kind::boolean;
  int low = 0;
  int high = 1;
  int enumeration = -1;
  std::string domain_text;
  bool latched = false;
  bool big = false;  // the large-spec array, read only by its own simple term
  std::vector<std::string> depends;
  int slots() const {
    int n = 1;
    for (const Dim& d : dims) {
      n *= d.high - d.low + 1;
    }
    return n;
  }
  double log2_states() const { return slots() * std::log2(double(high - low + 1)); }
};

struct ConstInfo {
  std::string name;
  double value = 0;
  bool integer() const { return value == std::floor(value); }
};

struct BinderInfo {
  std::string name;
  int low = 0;
  int high = 0;
};

struct LetInfo {
  std::string name;
  bool boolean = false;
  int uses = 0;
  bool unused = false;  // declared and never used, on purpose
};

using Scope = std::vector<BinderInfo>;

// Enumerations to draw from. The first two share `none`; the last shares `stay` with an
// action name, which the language allows.
const std::vector<std::vector<std::string>> enumeration_pool = {
    {"none", "low", "high"}, {"none", "red", "green", "amber"},
    {"off", "lit"},          {"north", "east", "south", "west"},
    {"stay", "moving"},
};

const std::vector<std::string> action_pool = {"go", "stay", "left", "right", "jump", "wait"};

std::string number_text(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e9) {
    return std::to_string(static_cast<long long>(v));
  }
  std::string s = std::to_string(v);
  while (!s.empty() && s.back() == '0') {
    s.pop_back();
  }
  return s;
}

class SpecGenerator {
 public:
  SpecGenerator(std::uint64_t seed, std::string task)
      : rng_(seed),
        alias_rng_(seed ^ 0x5bd1e9955bd1e995),
        language_rng_(seed ^ 0x9e3779b97f4a7c15),
        task_(std::move(task)) {}

  std::string run() {
    large_ = rng_.chance(14);
    make_consts();
    make_enumerations();
    make_sensors();
    make_depends();
    make_actions();
    make_lets();
    std::string reward = make_reward();
    return emit(reward);
  }

 private:
  // ---- declarations ----

  void make_consts() {
    // An array size, a derived size, a weight that may not be an integer, and sometimes a
    // negative bound: arithmetic on earlier consts.
    consts_.push_back({"C0", double(rng_.between(2, 4))});
    const_text_.push_back(number_text(consts_[0].value));
    double c0 = consts_[0].value;
    std::vector<std::pair<std::string, double>> derived = {{"C0 + 1", c0 + 1},
                                                           {"C0 * 2 - 1", c0 * 2 - 1},
                                                           {"(C0 + 2) / 2", (c0 + 2) / 2},
                                                           {"C0 - 1", c0 - 1},
                                                           {"6 - C0", 6 - c0}};
    std::vector<std::pair<std::string, double>> sizes;
    for (auto& d : derived) {
      if (d.second == std::floor(d.second) && d.second >= 2 && d.second <= 5) {
        sizes.push_back(d);
      }
    }
    auto c1 = rng_.pick(sizes);
    consts_.push_back({"C1", c1.second});
    const_text_.push_back(c1.first);
    std::vector<std::pair<std::string, double>> weights = {
        {"0.5", 0.5},           {"C0 / 4", c0 / 4}, {"-C1 + 1", -c1.second + 1},
        {"2.5 * C0", 2.5 * c0}, {"1e-1", 0.1},      {"(C0 - C1) * 3", (c0 - c1.second) * 3}};
    auto w = rng_.pick(weights);
    consts_.push_back({"C2", w.second});
    const_text_.push_back(w.first);
    if (rng_.chance(50)) {
      consts_.push_back({"C3", -(c0 - 1)});
      const_text_.push_back("-(C0 - 1)");
    }
  }

  void make_enumerations() {
    int count = rng_.between(0, 2);
    if (count == 2 && rng_.chance(60)) {
      enums_ = {0, 1};  // two enumerations sharing `none`
      return;
    }
    std::vector<int> all = {0, 1, 2, 3, 4};
    for (int k = 0; k < count; ++k) {
      int e = rng_.pick(all);
      if (std::find(enums_.begin(), enums_.end(), e) == enums_.end()) {
        enums_.push_back(e);
      }
    }
  }

  const ConstInfo* size_const(int min_value, int max_value) {
    std::vector<const ConstInfo*> c;
    for (const ConstInfo& k : consts_) {
      if (k.integer() && k.value >= min_value && k.value <= max_value) {
        c.push_back(&k);
      }
    }
    return c.empty() ? nullptr : rng_.pick(c);
  }

  Dim make_dim(const std::string& index_name) {
    Dim d;
    d.index_name = index_name;
    std::string prefix = index_name.empty() ? "" : index_name + " : ";
    int form = rng_.below(4);
    if (form == 0) {
      int n = rng_.between(2, 3);
      d.low = 0;
      d.high = n - 1;
      d.text = prefix + std::to_string(n);
    } else if (form == 1) {
      const ConstInfo* c = size_const(2, 4);
      if (c == nullptr) {
        return make_dim(index_name);
      }
      d.low = 0;
      d.high = int(c->value) - 1;
      d.size_const = c->name;
      d.text = prefix + c->name;
    } else if (form == 2) {
      d.low = -1;
      d.high = 1;
      d.text = prefix + "-1 .. 1";
    } else {
      d.low = 1;
      d.high = rng_.between(2, 3);
      d.text = prefix + "1 .. " + std::to_string(d.high);
    }
    return d;
  }

  void set_domain(SensorInfo& s, int kind_draw) {
    if (kind_draw < 45) {
      s.kind = Kind::boolean;
      s.low = 0;
      s.high = 1;
      s.domain_text = "bool";
    } else if (kind_draw < 80 || enums_.empty()) {
      s.kind = Kind::integer;
      struct Range {
        int low, high;
        std::string text;
      };
      std::vector<Range> ranges = {{0, 3, "0 .. 3"},     {-2, 2, "-2 .. 2"}, {1, 3, "1 .. 3"},
                                   {-3, -1, "-3 .. -1"}, {0, 2, "0 .. 2"},   {-1, 1, "-1 .. 1"}};
      for (const ConstInfo& c : consts_) {
        if (c.integer() && c.value >= 2 && c.value <= 5) {
          ranges.push_back({0, int(c.value) - 1, "0 .. " + c.name + "-1"});
        }
        if (c.integer() && c.value < 0 && c.value >= -3) {
          ranges.push_back({int(c.value), 1, c.name + " .. 1"});
        }
      }
      Range r = rng_.pick(ranges);
      s.low = r.low;
      s.high = r.high;
      s.domain_text = r.text;
    } else {
      s.kind = Kind::enumeration;
      s.enumeration = rng_.pick(enums_);
      const auto& members = enumeration_pool[static_cast<std::size_t>(s.enumeration)];
      s.low = 0;
      s.high = int(members.size()) - 1;
      s.domain_text = "{";
      for (std::size_t m = 0; m < members.size(); ++m) {
        s.domain_text += (m > 0 ? ", " : "") + members[m];
      }
      s.domain_text += "}";
    }
  }

  bool fits(const SensorInfo& s, double budget) const {
    return log2_total_ + s.log2_states() <= budget;
  }

  void add_sensor(SensorInfo s) {
    log2_total_ += s.log2_states();
    sensors_.push_back(std::move(s));
  }

  void make_sensors() {
    const double budget = 16;
    int scalars = rng_.between(2, 5);
    int arrays = rng_.between(1, 3);
    int next = 0;
    // One enumeration sensor per enumeration first, so that each declared one is used.
    for (int e : enums_) {
      SensorInfo s;
      s.name = "s" + std::to_string(next++);
      s.kind = Kind::enumeration;
      set_domain(s, 99);
      s.enumeration = e;
      const auto& members = enumeration_pool[static_cast<std::size_t>(e)];
      s.high = int(members.size()) - 1;
      s.domain_text = "{";
      for (std::size_t m = 0; m < members.size(); ++m) {
        s.domain_text += (m > 0 ? ", " : "") + members[m];
      }
      s.domain_text += "}";
      add_sensor(s);
    }
    for (int k = 0; k < scalars; ++k) {
      SensorInfo s;
      s.name = "s" + std::to_string(next++);
      set_domain(s, rng_.below(100));
      s.latched = s.kind == Kind::boolean && rng_.chance(30);
      if (fits(s, budget)) {
        add_sensor(s);
      }
    }
    for (int k = 0; k < arrays; ++k) {
      SensorInfo s;
      bool two_d = rng_.chance(40);
      s.name = (two_d ? "g" : "a") + std::to_string(next++);
      bool named = rng_.chance(40);
      s.dims.push_back(make_dim(named ? (two_d ? "r" : "i") : ""));
      if (two_d) {
        s.dims.push_back(make_dim(named ? "c" : ""));
      }
      // Arrays of bools mostly, so that 2-D arrays stay small.
      set_domain(s, rng_.below(two_d ? 70 : 100));
      s.latched = s.kind == Kind::boolean && rng_.chance(30);
      if (!fits(s, budget)) {
        continue;
      }
      add_sensor(s);
      // A twin with the same shape, so that `depends on twin[i]` has something to name.
      if (named && rng_.chance(60)) {
        SensorInfo t;
        t.name = (two_d ? "g" : "a") + std::to_string(next++);
        t.dims = sensors_.back().dims;
        set_domain(t, rng_.below(60));
        t.latched = t.kind == Kind::boolean && rng_.chance(50);
        if (fits(t, budget)) {
          add_sensor(t);
        }
      }
    }
    if (large_) {
      // A latched bool array that takes the total past 2^16 (sampled tests) but keeps it
      // within 2^20; it is read by one separable sum, so each of its modules stays small.
      int want = 17 - int(std::floor(log2_total_)) + rng_.between(0, 2);
      int size = std::clamp(want, 4, std::max(4, 20 - int(std::ceil(log2_total_))));
      SensorInfo s;
      s.name = "big" + std::to_string(next++);
      Dim d;
      d.low = 0;
      d.high = size - 1;
      d.text = std::to_string(size);
      s.dims.push_back(d);
      s.kind = Kind::boolean;
      s.domain_text = "bool";
      s.latched = true;
      s.big = true;
      add_sensor(s);
    }
  }

  void make_depends() {
    depends_ = rng_.chance(50);
    if (!depends_) {
      return;
    }
    for (SensorInfo& s : sensors_) {
      if (!rng_.chance(s.big ? 70 : 45)) {
        continue;
      }
      int n = rng_.between(1, 2);
      std::set<std::string> seen;
      for (int k = 0; k < n; ++k) {
        const SensorInfo& t = rng_.pick(sensors_);
        if (t.big && !s.big) {
          continue;  // keeps the large array out of the small modules
        }
        if (seen.insert(t.name).second) {
          s.depends.push_back(t.name);  // a scalar, or a whole array
        }
      }
      // A named element of a twin: `depends on a3[i]`, `g2[r][c]`, or with consts.
      if (!s.dims.empty() && !s.dims[0].index_name.empty()) {
        for (const SensorInfo& t : sensors_) {
          if (&t == &s || t.dims.size() != s.dims.size()) {
            continue;
          }
          bool same = true;
          for (std::size_t d = 0; d < t.dims.size(); ++d) {
            same = same && t.dims[d].low == s.dims[d].low && t.dims[d].high == s.dims[d].high;
          }
          if (!same || seen.count(t.name) > 0) {
            continue;
          }
          std::string ref = t.name;
          for (std::size_t d = 0; d < t.dims.size(); ++d) {
            const Dim& dim = s.dims[d];
            if (!dim.size_const.empty() && rng_.chance(40)) {
              ref += "[" + dim.size_const + "-1-" + dim.index_name + "]";
            } else {
              ref += "[" + dim.index_name + "]";
            }
          }
          s.depends.push_back(ref);
          seen.insert(t.name);
          break;
        }
      }
    }
  }

  void make_actions() {
    std::vector<std::string> pool = action_pool;
    int n = rng_.between(1, 5);
    for (int k = 0; k < n; ++k) {
      int at = rng_.below(int(pool.size()));
      actions_.push_back(pool[static_cast<std::size_t>(at)]);
      pool.erase(pool.begin() + at);
    }
    // Split over one, two or three declarations.
    int decls = std::min(n, rng_.between(1, 3));
    action_split_.clear();
    for (int d = 1; d < decls; ++d) {
      action_split_.push_back(rng_.between(1, n - 1));
    }
    std::sort(action_split_.begin(), action_split_.end());
    action_split_.erase(std::unique(action_split_.begin(), action_split_.end()),
                        action_split_.end());
  }

  void make_lets() {
    int n = rng_.between(0, 3);
    Scope none;
    for (int k = 0; k < n; ++k) {
      LetInfo let;
      let.name = "l" + std::to_string(k);
      let.boolean = rng_.chance(30);
      std::string value;
      if (!lets_.empty() && rng_.chance(60)) {
        // Nested: built on an earlier let, used twice.
        LetInfo& prev = lets_.back();
        prev.uses += 2;
        if (prev.boolean) {
          value = let.boolean
                      ? "(" + prev.name + " or (not " + prev.name + " and " + cond(1, none) + "))"
                      : "(if " + prev.name + " then " + num(1, none) + " elif not " + prev.name +
                            " then " + num_leaf(none) + " else 0)";
        } else {
          value = let.boolean
                      ? "(" + prev.name + " > " + num_leaf(none) + " or " + prev.name + " < " +
                            num_leaf(none) + ")"
                      : "(" + prev.name + " * 2 + max(" + prev.name + ", " + num(1, none) + "))";
        }
      } else {
        value = let.boolean ? cond(2, none) : num(2, none);
      }
      let_text_.push_back(value);
      lets_.push_back(let);
    }
    make_aliases();
  }

  // Aliases, chains of aliases and lets nothing uses (an alias once broke the generated
  // header). Drawn from their own stream, so that every other choice a seed makes is what it
  // was before they were added.
  void make_aliases() {
    if (lets_.empty() || !alias_rng_.chance(50)) {
      return;
    }
    int chain = alias_rng_.between(1, 3);
    std::size_t named = static_cast<std::size_t>(alias_rng_.below(static_cast<int>(lets_.size())));
    for (int k = 0; k < chain; ++k) {  // each names the one before
      LetInfo alias;
      alias.name = "l" + std::to_string(lets_.size());
      alias.boolean = lets_[named].boolean;
      ++lets_[named].uses;
      let_text_.push_back(lets_[named].name);
      lets_.push_back(alias);
      named = lets_.size() - 1;
    }
    if (alias_rng_.chance(50)) {
      LetInfo unused;
      unused.name = "l" + std::to_string(lets_.size());
      unused.boolean = lets_[named].boolean;
      unused.unused = true;
      let_text_.push_back(lets_[named].name + (unused.boolean ? " and true" : " + 1"));
      lets_.push_back(unused);
      ++lets_[named].uses;
    }
  }

  // ---- references ----

  // Sensors usable by the random grammar (the large array has its own term).
  std::vector<const SensorInfo*> pool(Kind kind, bool arrays_only = false) const {
    std::vector<const SensorInfo*> out;
    for (const SensorInfo& s : sensors_) {
      if (s.kind == kind && !s.big && (!arrays_only || !s.dims.empty())) {
        out.push_back(&s);
      }
    }
    return out;
  }

  // An index into `dim`: a binder form when one fits (`i`, `i+1`, `i-1`, `C-1-i`, `2*i`),
  // else a constant (a literal, a negative literal, or `C-1`).
  std::string index_for(const Dim& dim, const Scope& scope) {
    std::vector<std::string> forms;
    for (const BinderInfo& b : scope) {
      auto inside = [&](int lo, int hi) { return lo >= dim.low && hi <= dim.high; };
      if (inside(b.low, b.high)) {
        forms.push_back(b.name);
        forms.push_back(b.name);
      }
      if (inside(b.low + 1, b.high + 1)) {
        forms.push_back(b.name + "+1");
      }
      if (inside(b.low - 1, b.high - 1)) {
        forms.push_back(b.name + " - 1");
      }
      if (!dim.size_const.empty() && b.low >= 0 && b.high <= dim.high) {
        forms.push_back(dim.size_const + "-1-" + b.name);
      }
      if (inside(2 * b.low, 2 * b.high)) {
        forms.push_back("2*" + b.name);
      }
    }
    if (!forms.empty() && rng_.chance(80)) {
      return rng_.pick(forms);
    }
    int v = rng_.between(dim.low, dim.high);
    if (!dim.size_const.empty() && v == dim.high && rng_.chance(60)) {
      return dim.size_const + " - 1";
    }
    return std::to_string(v);
  }

  std::string element(const SensorInfo& s, const Scope& scope) {
    read_.insert(s.name);
    std::string text = s.name;
    for (const Dim& d : s.dims) {
      text += "[" + index_for(d, scope) + "]";
    }
    return text;
  }

  const std::vector<std::string>& members(const SensorInfo& s) const {
    return enumeration_pool[static_cast<std::size_t>(s.enumeration)];
  }

  // ---- the expression grammar: every compound result is parenthesized ----

  std::string literal() {
    static const std::vector<std::string> decimals = {"0.5", "0.25", "1.5", "2.5", "1e-1", "3e0"};
    return rng_.chance(70) ? std::to_string(rng_.between(0, 5)) : rng_.pick(decimals);
  }

  std::string let_ref(bool boolean) {
    std::vector<LetInfo*> c;
    for (LetInfo& l : lets_) {
      if (l.boolean == boolean) {
        c.push_back(&l);
      }
    }
    if (c.empty()) {
      return "";
    }
    LetInfo* l = c[static_cast<std::size_t>(rng_.below(int(c.size())))];
    ++l->uses;
    return l->name;
  }

  std::string num_leaf(const Scope& scope) {
    for (int attempt = 0; attempt < 8; ++attempt) {
      int draw = rng_.below(100);
      if (draw < 15) {
        return literal();
      }
      if (draw < 25) {
        return rng_.pick(consts_).name;
      }
      if (draw < 50) {
        auto p = pool(Kind::integer);
        if (!p.empty()) {
          return element(*rng_.pick(p), scope);
        }
      } else if (draw < 70) {
        auto p = pool(Kind::boolean);
        if (!p.empty()) {
          return element(*rng_.pick(p), scope);  // a bool as a number
        }
      } else if (draw < 85) {
        if (!scope.empty()) {
          return rng_.pick(scope).name;
        }
      } else {
        std::string l = let_ref(false);
        if (!l.empty()) {
          return l;
        }
      }
    }
    return literal();
  }

  std::string enum_compare(const Scope& scope) {
    auto p = pool(Kind::enumeration);
    if (p.empty()) {
      return "";
    }
    const SensorInfo& s = *rng_.pick(p);
    static const std::vector<std::string> ops = {"==", "!=", "<", "<=", ">", ">="};
    const std::string& op =
        rng_.chance(60) ? ops[static_cast<std::size_t>(rng_.below(2))] : rng_.pick(ops);
    std::string left = element(s, scope);
    // Another value of the same enumeration, or a member (on either side).
    std::vector<const SensorInfo*> same;
    for (const SensorInfo* t : p) {
      if (t->enumeration == s.enumeration) {
        same.push_back(t);
      }
    }
    if (rng_.chance(20)) {
      return "(" + left + " " + op + " " + element(*rng_.pick(same), scope) + ")";
    }
    const std::string& m = rng_.pick(members(s));
    if (rng_.chance(25)) {
      return "(" + m + " " + op + " " + left + ")";
    }
    return "(" + left + " " + op + " " + m + ")";
  }

  std::string action_compare() {
    const std::string& a = rng_.pick(actions_);
    const char* op = rng_.chance(70) ? "==" : "!=";
    return rng_.chance(80) ? std::string("(action ") + op + " " + a + ")"
                           : "(" + a + " " + op + " action)";
  }

  std::string cond_leaf(const Scope& scope) {
    for (int attempt = 0; attempt < 8; ++attempt) {
      int draw = rng_.below(100);
      if (draw < 35) {
        auto p = pool(Kind::boolean);
        if (!p.empty()) {
          return element(*rng_.pick(p), scope);
        }
      } else if (draw < 40) {
        return rng_.chance(50) ? "true" : "false";
      } else if (draw < 60) {
        std::string e = enum_compare(scope);
        if (!e.empty()) {
          return e;
        }
      } else if (draw < 72) {
        return action_compare();
      } else if (draw < 82) {
        std::string l = let_ref(true);
        if (!l.empty()) {
          return l;
        }
      } else {
        static const std::vector<std::string> ops = {"==", "!=", "<", "<=", ">", ">="};
        return "(" + num_leaf(scope) + " " + rng_.pick(ops) + " " + num_leaf(scope) + ")";
      }
    }
    return "true";
  }

  std::string cond(int depth, const Scope& scope) {
    if (depth <= 0 || rng_.chance(30)) {
      return cond_leaf(scope);
    }
    static const std::vector<std::string> ops = {"==", "!=", "<", "<=", ">", ">="};
    switch (rng_.below(6)) {
      case 0:
        return "(" + cond(depth - 1, scope) + " and " + cond(depth - 1, scope) + ")";
      case 1:
        return "(" + cond(depth - 1, scope) + " or " + cond(depth - 1, scope) + ")";
      case 2:
        return "(not " + cond(depth - 1, scope) + ")";
      case 3:
        return "(" + num(depth - 1, scope) + " " + rng_.pick(ops) + " " + num(depth - 1, scope) +
               ")";
      case 4: {
        // A division guarded by the left operand of `and` / `or`.
        std::string d = divisor();
        if (d.empty()) {
          return cond_leaf(scope);
        }
        if (rng_.chance(50)) {
          return "(" + d + " != 0 and " + num(depth - 1, scope) + " / " + d + " > 1)";
        }
        return "(" + d + " == 0 or " + num(depth - 1, scope) + " / " + d + " <= 1)";
      }
      default:
        return cond_leaf(scope);
    }
  }

  // A divisor over a few sensors that can be zero, so it needs a guard.
  std::string divisor() {
    auto ints = pool(Kind::integer);
    auto bools = pool(Kind::boolean);
    Scope none;
    std::string a = !ints.empty() ? element(*rng_.pick(ints), none)
                                  : (!bools.empty() ? element(*rng_.pick(bools), none) : "");
    if (a.empty()) {
      return "";
    }
    switch (rng_.below(4)) {
      case 0:
        return a;
      case 1:
        return "(" + a + " - 1)";
      case 2:
        if (!bools.empty()) {
          return "(" + a + " - " + element(*rng_.pick(bools), none) + ")";
        }
        return "(" + a + " + 1)";
      default:
        return "(" + a + " * 2 - C0)";
    }
  }

  std::string guarded_division(int depth, const Scope& scope) {
    // A sensor whose range excludes zero needs no guard.
    for (const SensorInfo* s : pool(Kind::integer)) {
      if ((s->low > 0 || s->high < 0) && rng_.chance(30)) {
        return "(" + num(depth - 1, scope) + " / " + element(*s, scope) + ")";
      }
    }
    std::string d = divisor();
    if (d.empty()) {
      return "(" + num(depth - 1, scope) + " / 2)";
    }
    std::string x = num(depth - 1, scope);
    std::string y = num_leaf(scope);
    switch (rng_.below(3)) {
      case 0:
        return "(if " + d + " != 0 then " + x + " / " + d + " else " + y + ")";
      case 1:
        return "(if " + d + " == 0 then " + y + " else " + x + " / " + d + ")";
      default:
        return "(if " + d + " == 0 then " + y + " elif " + d + " > 0 then " + x + " / " + d +
               " else -" + x + " / " + d + ")";
    }
  }

  std::string constant_divisor() {
    static const std::vector<std::string> d = {"2", "4", "0.5", "C0", "(C0 + 1)", "C1"};
    return rng_.pick(d);
  }

  std::string num(int depth, const Scope& scope) {
    if (depth <= 0 || rng_.chance(25)) {
      return num_leaf(scope);
    }
    static const std::vector<std::string> arith = {"+", "-", "*"};
    switch (rng_.below(12)) {
      case 0:
      case 1:
        return "(" + num(depth - 1, scope) + " " + rng_.pick(arith) + " " + num(depth - 1, scope) +
               ")";
      case 2:
        return "(" + num(depth - 1, scope) + " / " + constant_divisor() + ")";
      case 3:
        return "(-" + num(depth - 1, scope) + ")";
      case 4: {
        std::string text = "(if " + cond(depth - 1, scope) + " then " + num(depth - 1, scope);
        for (int e = rng_.below(3); e > 0; --e) {
          text += " elif " + cond(depth - 1, scope) + " then " + num(depth - 1, scope);
        }
        return text + " else " + num(depth - 1, scope) + ")";
      }
      case 5: {
        std::string text = rng_.chance(50) ? "min(" : "max(";
        for (int a = rng_.between(2, 4); a > 0; --a) {
          text += num(depth - 1, scope) + (a > 1 ? ", " : ")");
        }
        return text;
      }
      case 6:
        return "abs(" + num(depth - 1, scope) + ")";
      case 7:
        return guarded_division(depth, scope);
      case 8:
        if (depth >= 2 && sum_budget_ > 0) {
          return "(" + sum_expr(depth - 1, scope) + ")";
        }
        return num_leaf(scope);
      case 9:
        return "(" + cond(depth - 1, scope) + ")";  // a bool as a number
      default:
        return num_leaf(scope);
    }
  }

  std::string fresh_binder(const Scope& scope) {
    static const std::vector<std::string> names = {"i", "j", "k", "m", "n", "p"};
    for (const std::string& n : names) {
      if (std::none_of(scope.begin(), scope.end(),
                       [&](const BinderInfo& b) { return b.name == n; })) {
        return n;
      }
    }
    return "q" + std::to_string(scope.size());
  }

  // A binder over `dim`, possibly shifted so that `i+1`, `i-1` or `C-1-i` index it.
  BinderInfo binder_for(const Dim& dim, const Scope& scope, std::string& range_text) {
    BinderInfo b;
    b.name = fresh_binder(scope);
    int form = rng_.below(4);
    if (form == 1 && dim.high > dim.low) {
      b.low = dim.low;
      b.high = dim.high - 1;  // for `i+1`
    } else if (form == 2 && dim.high > dim.low) {
      b.low = dim.low + 1;
      b.high = dim.high;  // for `i - 1`
    } else {
      b.low = dim.low;
      b.high = dim.high;
    }
    if (!dim.size_const.empty() && b.low == 0 && b.high == dim.high && rng_.chance(70)) {
      range_text = "0 .. " + dim.size_const + "-1";
    } else if (!dim.size_const.empty() && b.low == 0 && b.high == dim.high - 1 && rng_.chance(70)) {
      range_text = "0 .. " + dim.size_const + " - 2";
    } else {
      range_text = std::to_string(b.low) + " .. " + std::to_string(b.high);
    }
    return b;
  }

  // The anchor of a sum body: a reference to the array the sum runs over.
  std::string anchor_num(const SensorInfo& s, const Scope& scope) {
    std::string e = element(s, scope);
    if (s.kind == Kind::enumeration) {
      const std::string& m = rng_.pick(members(s));
      return rng_.chance(50) ? "(if " + e + " == " + m + " then 1 else 0)"
                             : "(" + e + " != " + m + ")";
    }
    return e;
  }

  // A sum body weighted by a constant factor of the sum's binder, as families whose members
  // differ only in that factor come from: `(i + 1) * a`, `a / (i * i + 1)`, `-i * a`, or with
  // two binders `(i - j) * a`.
  std::string weighted_body(const std::string& a, const Scope& scope) {
    const std::string& b = scope.back().name;
    switch (rng_.below(4)) {
      case 0:
        return "(" + b + " + 1) * " + a;
      case 1:
        return a + " / (" + b + " * " + b + " + 1)";
      case 2:
        if (scope.size() >= 2) {
          return "(" + scope[scope.size() - 2].name + " - " + b + ") * " + a;
        }
        return "-" + b + " * " + a;
      default:
        return "-" + b + " * " + a;
    }
  }

  std::string sum_body(int depth, const SensorInfo& s, const Scope& scope) {
    std::string a = anchor_num(s, scope);
    if (rng_.chance(15)) {
      return weighted_body(a, scope);
    }
    switch (rng_.below(7)) {
      case 0:
        return a + " * " + (rng_.chance(50) ? literal() : rng_.pick(consts_).name);
      case 1:
        return a + " / " + constant_divisor();
      case 2:
        return "(if " + (s.kind == Kind::boolean ? element(s, scope) : "(" + a + " > 0)") +
               " then " + num(depth - 1, scope) + " else " + num_leaf(scope) + ")";
      case 3:
        return "(" + a + " + " + num(depth - 1, scope) + ")";
      case 4:
        return "(" + a + " * " + num_leaf(scope) + ")";
      case 5:
        if (depth >= 2 && sum_budget_ > 0) {
          return "(" + a + " * (" + sum_expr(depth - 1, scope) + "))";  // a nested sum
        }
        return a;
      default:
        return a;
    }
  }

  // `sum(...) body` over an array (one binder, several binders, or nested sums), or over a
  // plain range with the binder used as a number.
  std::string sum_expr(int depth, const Scope& outer) {
    --sum_budget_;
    std::vector<const SensorInfo*> arrays;
    for (const SensorInfo& s : sensors_) {
      if (!s.dims.empty() && !s.big) {
        arrays.push_back(&s);
      }
    }
    Scope scope = outer;
    if (arrays.empty() || rng_.chance(10)) {
      BinderInfo b{fresh_binder(scope), rng_.between(-1, 1), 0};
      b.high = b.low + rng_.between(1, 3);
      std::string head =
          "sum(" + b.name + " : " + std::to_string(b.low) + " .. " + std::to_string(b.high) + ") ";
      scope.push_back(b);
      return head + "(" + b.name + " * " + num(depth - 1, scope) + ")";
    }
    const SensorInfo& s = *rng_.pick(arrays);
    std::string head = "sum(";
    std::string range;
    BinderInfo b0 = binder_for(s.dims[0], scope, range);
    head += b0.name + " : " + range;
    scope.push_back(b0);
    if (s.dims.size() == 2) {
      int form = rng_.below(3);
      if (form == 0) {
        // Several binders in one sum.
        BinderInfo b1 = binder_for(s.dims[1], scope, range);
        head += ", " + b1.name + " : " + range + ") ";
        scope.push_back(b1);
        return head + sum_body(depth, s, scope);
      }
      if (form == 1) {
        // A nested sum over the second dimension.
        head += ") ";
        BinderInfo b1 = binder_for(s.dims[1], scope, range);
        std::string inner = "sum(" + b1.name + " : " + range + ") ";
        Scope inner_scope = scope;
        inner_scope.push_back(b1);
        return head + "(" + num_leaf(scope) + " * (" + inner + sum_body(depth, s, inner_scope) +
               "))";
      }
      // One binder, the other index constant.
    }
    head += ") ";
    return head + sum_body(depth, s, scope);
  }

  // ---- reward terms ----

  const SensorInfo* any_sensor(Kind kind) {
    auto p = pool(kind);
    return p.empty() ? nullptr : rng_.pick(p);
  }

  // Semantically separable though syntactically coupled: `if b then x + c else x`.
  std::string coupled_term() {
    Scope none;
    std::string x = num_leaf(none);
    if (rng_.chance(50)) {
      x = "(" + x + " * 2)";
    }
    return "(if " + cond_leaf(none) + " then " + x + " + " + literal() + " else " + x + ")";
  }

  std::string nonseparable_term() {
    Scope none;
    switch (rng_.below(4)) {
      case 0:
        return "(" + num_leaf(none) + " * " + num_leaf(none) + ")";
      case 1:
        return "max(" + num_leaf(none) + ", " + num_leaf(none) + ", " + num_leaf(none) + ")";
      case 2:
        return "(if " + cond_leaf(none) + " then " + num_leaf(none) + " else 0)";
      default:
        return "min(" + num_leaf(none) + ", (" + num_leaf(none) + " - " + num_leaf(none) + "))";
    }
  }

  std::string action_term() {
    Scope none;
    return "(if action == " + rng_.pick(actions_) + " then -0.1 elif " + action_compare() +
           " then " + num(1, none) + " else 0)";
  }

  std::string enum_term() {
    const SensorInfo* s = any_sensor(Kind::enumeration);
    if (s == nullptr) {
      return "";
    }
    Scope none;
    std::string e = element(*s, none);
    const auto& m = members(*s);
    std::string text = "(if " + e + " == " + m.back() + " then " + literal();
    if (m.size() > 2) {
      text += " elif " + e + " < " + m[1] + " then -" + literal();
    }
    return text + " else " + num_leaf(none) + ")";
  }

  std::string folding_term() {
    static const std::vector<std::string> t = {"(C0 * 2 - 1)", "C2 / 2", "(3 * 0.5 + C1)",
                                               "-(C0 + C2)", "max(C0, C1, 2) / 4"};
    return rng_.pick(t);
  }

  std::string max_of_sum_term() {
    Scope none;
    std::string s = sum_expr(2, none);
    return std::string(rng_.chance(70) ? "max(" : "min(") + s + ", " + num(1, none) + ")";
  }

  std::string let_twice_term() {
    std::string l = let_ref(false);
    if (l.empty()) {
      std::string b = let_ref(true);
      if (b.empty()) {
        return "";
      }
      ++lets_[static_cast<std::size_t>(std::stoi(b.substr(1)))].uses;
      return "(if " + b + " then 1 elif not " + b + " then -1 else 0)";
    }
    ++lets_[static_cast<std::size_t>(std::stoi(l.substr(1)))].uses;
    return rng_.chance(50) ? "(" + l + " + " + l + " * C2)"
                           : "(if " + l + " > 1 then " + l + " else -" + l + ")";
  }

  std::string weighted_term() {
    Scope none;
    const SensorInfo* s = any_sensor(Kind::integer);
    if (s == nullptr) {
      s = any_sensor(Kind::boolean);
    }
    if (s == nullptr) {
      return "";
    }
    std::string e = element(*s, none);
    switch (rng_.below(3)) {
      case 0:
        return "C2 * " + e;
      case 1:
        return e + " / " + constant_divisor();
      default:
        return "abs(" + e + " - 1)";
    }
  }

  // A term that reads every element of an array, so that no element is context.
  std::string read_all(const SensorInfo& s) {
    read_.insert(s.name);
    std::string head = "sum(";
    std::string idx;
    static const std::vector<std::string> names = {"i", "j"};
    for (std::size_t d = 0; d < s.dims.size(); ++d) {
      const Dim& dim = s.dims[d];
      head += (d > 0 ? ", " : "") + names[d] + " : " + std::to_string(dim.low) + " .. " +
              std::to_string(dim.high);
      idx += "[" + names[d] + "]";
    }
    std::string e = s.name + idx;
    if (s.kind == Kind::enumeration) {
      e = "(" + e + " == " + members(s)[1] + ")";
    }
    return head + ") " + e + (s.big ? " / " + std::to_string(s.slots()) : " * C2");
  }

  std::string make_reward() {
    Scope none;
    std::vector<std::string> terms;
    auto add = [&](std::string t) {
      if (!t.empty()) {
        terms.push_back(std::move(t));
      }
    };
    for (const SensorInfo& s : sensors_) {
      if (s.big) {
        add(read_all(s));
      }
    }
    if (rng_.chance(55))
      add(coupled_term());
    if (rng_.chance(55))
      add(nonseparable_term());
    if (rng_.chance(70))
      add(sum_expr(3, none));
    if (rng_.chance(35))
      add(max_of_sum_term());
    if (rng_.chance(40))
      add(guarded_division(2, none));
    if (rng_.chance(40))
      add(action_term());
    if (rng_.chance(50))
      add(enum_term());
    if (rng_.chance(25))
      add(folding_term());
    if (rng_.chance(40))
      add(weighted_term());
    if (rng_.chance(50))
      add(let_twice_term());
    for (int k = rng_.between(0, 2); k > 0; --k) {
      add(num(3, none));
    }
    for (const LetInfo& l : lets_) {
      if (l.uses == 0 && !l.unused) {
        add(l.boolean ? "(if " + l.name + " then 2 else 0)" : l.name);
      }
    }
    for (const SensorInfo& s : sensors_) {
      if (read_.count(s.name) == 0) {
        add(s.dims.empty()
                ? (s.kind == Kind::enumeration ? "(" + s.name + " == " + members(s)[0] + ")"
                                               : s.name + " * C2")
                : read_all(s));
      }
    }
    add_language_terms(terms);
    if (terms.empty()) {
      add(weighted_term());
    }
    std::string text = terms[0];
    for (std::size_t t = 1; t < terms.size(); ++t) {
      text += (rng_.chance(75) ? "\n       + " : "\n       - ") + terms[t];
    }
    return text;
  }

  // ---- all / any, enumeration comparisons, const arrays, parametric lets ----
  // Drawn from their own stream, so that every other choice a seed makes is what it was
  // before they were added; their declarations are emitted after the others of their kind.

  // A 1-D bool array the random grammar may read (not the large one), or none.
  const SensorInfo* language_bool_array() {
    std::vector<const SensorInfo*> arrays;
    for (const SensorInfo& s : sensors_) {
      if (s.kind == Kind::boolean && s.dims.size() == 1 && !s.big) {
        arrays.push_back(&s);
      }
    }
    return arrays.empty() ? nullptr : language_rng_.pick(arrays);
  }

  static std::string range_of(const Dim& d) {
    return std::to_string(d.low) + " .. " + std::to_string(d.high);
  }

  std::string all_any_term() {
    const SensorInfo* a = language_bool_array();
    if (a == nullptr) {
      return "";
    }
    const char* kind = language_rng_.chance(50) ? "all" : "any";
    std::string body = a->name + "[i]";
    if (language_rng_.chance(30)) {
      body = "(not " + body + ")";
    }
    std::string test = std::string(kind) + "(i : " + range_of(a->dims[0]) + ") " + body;
    if (const SensorInfo* g = language_grid(); g != nullptr && language_rng_.chance(40)) {
      test = std::string(kind) + "(r : " + range_of(g->dims[0]) + ", c : " + range_of(g->dims[1]) +
             ") " + g->name + "[r][c]";
    }
    return language_rng_.chance(60)
               ? "(if " + test + " then " + number_text(language_rng_.between(1, 5)) + " else 0)"
               : "(" + test + ") * C2";
  }

  // A 2-D bool array, or none.
  const SensorInfo* language_grid() {
    for (const SensorInfo& s : sensors_) {
      if (s.kind == Kind::boolean && s.dims.size() == 2 && !s.big) {
        return &s;
      }
    }
    return nullptr;
  }

  // Two scalar sensors of different enumerations that share a member (such as `none`).
  std::string enum_pair_term() {
    for (const SensorInfo& x : sensors_) {
      for (const SensorInfo& y : sensors_) {
        if (x.kind != Kind::enumeration || y.kind != Kind::enumeration || !x.dims.empty() ||
            !y.dims.empty() || x.enumeration == y.enumeration) {
          continue;
        }
        const auto& xm = enumeration_pool[static_cast<std::size_t>(x.enumeration)];
        const auto& ym = enumeration_pool[static_cast<std::size_t>(y.enumeration)];
        bool shared = std::any_of(xm.begin(), xm.end(), [&](const std::string& m) {
          return std::find(ym.begin(), ym.end(), m) != ym.end();
        });
        if (shared) {
          return "(if " + x.name + (language_rng_.chance(50) ? " == " : " != ") + y.name +
                 " then " + number_text(language_rng_.between(1, 4)) + " else 0)";
        }
      }
    }
    return "";
  }

  // `const CW[n] = {...};` sized like an array, and a weighted sum over that array.
  std::string const_array_term() {
    const SensorInfo* a = language_bool_array();
    if (a == nullptr) {
      return "";
    }
    const Dim& d = a->dims[0];
    int size = d.high - d.low + 1;
    std::string name = "CW" + std::to_string(const_array_text_.size());
    std::string text = "const " + name + "[" + std::to_string(size) + "] = {";
    for (int k = 0; k < size; ++k) {
      static const std::vector<std::string> values = {"1", "2", "0.5", "C0", "-C2", "3 * C1"};
      text += (k > 0 ? ", " : "") + language_rng_.pick(values);
    }
    const_array_text_.push_back(text + "};");
    std::string index = d.low == 0 ? "i" : "i - " + std::to_string(d.low);
    if (d.low < 0) {
      index = "i + " + std::to_string(-d.low);
    }
    return language_rng_.chance(50)
               ? "sum(i : " + range_of(d) + ") " + name + "[" + index + "] * " + a->name + "[i]"
               : "sum(i : " + range_of(d) + ") (if " + a->name + "[i] then " + name + "[" + index +
                     "] else " + name + "[0])";
  }

  // `let pl0(x) = ...;` over an array, used inside a sum and once with a constant argument.
  std::string parametric_let_term() {
    const SensorInfo* a = language_bool_array();
    if (a == nullptr) {
      return "";
    }
    const Dim& d = a->dims[0];
    std::string name = "pl" + std::to_string(parametric_let_text_.size());
    bool two = language_rng_.chance(40);
    parametric_let_text_.push_back(
        "let " + name +
        (two ? "(x, w) = if " + a->name + "[x] then w else 0;"
             : "(x) = " + a->name + "[x] and not " + a->name + "[" + std::to_string(d.low) + "];"));
    std::string use = two ? name + "(i, i * C2)" : "(if " + name + "(i) then C2 else 0)";
    std::string constant_use = two ? name + "(" + std::to_string(d.high) + ", 1)"
                                   : "(" + name + "(" + std::to_string(d.high) + "))";
    return "sum(i : " + range_of(d) + ") " + use + " + " + constant_use;
  }

  // A fresh latched bool array that nothing else reads, summed with a factor of its binder (an
  // expression of it, or a const array's element): the weighted families, which the random
  // terms above, sharing their arrays, rarely leave alone.
  std::string weighted_family_term() {
    const int n = language_rng_.between(2, 4);
    if (log2_total_ + n > 19) {
      return "";
    }
    log2_total_ += n;
    const std::string k = std::to_string(language_sensor_text_.size());
    const std::string name = "wf" + k;
    const std::string last = std::to_string(n - 1);
    language_sensor_text_.push_back("sensor " + name + "[" + std::to_string(n) +
                                    "] : bool latched;");
    switch (language_rng_.below(3)) {
      case 0:
        return "sum(i : 0 .. " + last + ") (i + 1) * " + name + "[i]";
      case 1:
        return "sum(i : 0 .. " + last + ") " + name + "[i] / (i + 2)";
      default: {
        std::string array = "const WF" + k + "[" + std::to_string(n) + "] = {";
        for (int v = 0; v < n; ++v) {
          array += (v > 0 ? ", " : "") + number_text(language_rng_.between(1, 4));
        }
        const_array_text_.push_back(array + "};");
        return "sum(i : 0 .. " + last + ") WF" + k + "[i] * " + name + "[i]";
      }
    }
  }

  void add_language_terms(std::vector<std::string>& terms) {
    auto add = [&](std::string t) {
      if (!t.empty()) {
        terms.push_back(std::move(t));
      }
    };
    if (language_rng_.chance(30))
      add(all_any_term());
    if (language_rng_.chance(50))
      add(enum_pair_term());
    if (language_rng_.chance(25))
      add(const_array_term());
    if (language_rng_.chance(25))
      add(parametric_let_term());
    if (language_rng_.chance(20))
      add(weighted_family_term());
  }

  // ---- output ----

  std::string emit(const std::string& reward) {
    std::string out = "// Generated spec.\ntask " + task_ + ";\n\n";
    for (std::size_t c = 0; c < consts_.size(); ++c) {
      out += "const " + consts_[c].name + " = " + const_text_[c] + ";\n";
    }
    for (const std::string& text : const_array_text_) {
      out += text + "\n";
    }
    out += "\n";
    std::size_t next_action = 0;
    auto emit_actions = [&](std::size_t end) {
      if (next_action >= end) {
        return;
      }
      out += "action ";
      for (std::size_t a = next_action; a < end; ++a) {
        out += (a > next_action ? ", " : "") + actions_[a];
      }
      out += ";\n";
      next_action = end;
    };
    // The first action declaration may come before the sensors.
    if (!action_split_.empty() && rng_.chance(50)) {
      emit_actions(static_cast<std::size_t>(action_split_[0]));
    }
    for (const SensorInfo& s : sensors_) {
      out += "sensor " + s.name;
      for (const Dim& d : s.dims) {
        out += "[" + d.text + "]";
      }
      out += " : " + s.domain_text;
      if (s.latched) {
        out += " latched";
      }
      if (!s.depends.empty()) {
        out += " depends on ";
        for (std::size_t k = 0; k < s.depends.size(); ++k) {
          out += (k > 0 ? ", " : "") + s.depends[k];
        }
      }
      out += ";\n";
    }
    for (const std::string& text : language_sensor_text_) {
      out += text + "\n";
    }
    for (int split : action_split_) {
      emit_actions(static_cast<std::size_t>(split));
    }
    emit_actions(actions_.size());
    out += "\n";
    for (std::size_t l = 0; l < lets_.size(); ++l) {
      out += "let " + lets_[l].name + " = " + let_text_[l] + ";\n";
    }
    for (const std::string& text : parametric_let_text_) {
      out += text + "\n";
    }
    out += "\nreward = " + reward + ";\n";
    return out;
  }

  Rng rng_;
  Rng alias_rng_;
  Rng language_rng_;
  std::string task_;
  bool large_ = false;
  bool depends_ = false;
  int sum_budget_ = 4;  // sums per spec from the random grammar, beyond the templates
  double log2_total_ = 0;
  std::vector<ConstInfo> consts_;
  std::vector<std::string> const_text_;
  std::vector<int> enums_;
  std::vector<SensorInfo> sensors_;
  std::vector<std::string> actions_;
  std::vector<int> action_split_;
  std::vector<LetInfo> lets_;
  std::vector<std::string> let_text_;
  std::set<std::string> read_;
  std::vector<std::string> const_array_text_;
  std::vector<std::string> parametric_let_text_;
  std::vector<std::string> language_sensor_text_;
};

}  // namespace

std::string generate_spec(std::uint64_t seed, const std::string& task_name) {
  return SpecGenerator(seed, task_name).run();
}

}  // namespace rewardc::testing
