// An expression of the Model's IR compiled to flat postfix code over a value stack: what
// Evaluator::evaluate runs, so that a reward evaluated on every step costs no recursion, no
// walk over the nodes' operand vectors and no allocation. The code performs the same
// floating-point operations in the same order as the tree, and skips what the tree skips
// (and, or, select, any, all), so the two agree bit for bit. A subexpression that a `let` shares,
// or that a loop's body holds without reading its binder, is computed once per run and then
// read back (memo_load below): the same double, where the tree recomputes it.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <unordered_map>
#include <utility>
#include <vector>

#include "analyzer/model/model.hpp"

namespace rewardc::analyzer {

// The compiled programs of one Evaluator, each compiled on its first evaluation: the Model may
// still be growing nodes while constants are evaluated, and an expression compiled once is
// never changed after (the resolver and the passes only add nodes).
class EvaluatorProgram {
 public:
  explicit EvaluatorProgram(const Model& model) : model_(&model) {}

  // Where expr's program starts, compiling it the first time.
  std::int32_t entry(ExprId expr) {
    const auto k = static_cast<std::size_t>(expr - first_);
    if (k < entries_.size() && entries_[k] >= 0) [[likely]] {
      return entries_[k];
    }
    return compile(expr);
  }

  // Runs the program at `entry`. `binders` holds one value per binder (the loops of sum, any
  // and all write theirs there, as the tree does); `previous` is what prev reads.
  double run(std::int32_t entry, std::span<const std::int32_t> observation,
             std::span<const std::int32_t> previous, std::int32_t action,
             std::span<std::int32_t> binders);

  // The instructions of every program compiled so far (tests: a shared let is compiled once).
  std::size_t instructions() const { return code_.size(); }

 private:
  // What one instruction does; `a`, `b`, `target` and `value` as each case says. The reads of
  // slots read the observation reached, or with `previous` set the one before (prev decides
  // which when it is compiled).
  enum class Code : std::uint8_t {
    constant,       // push value
    slot,           // push slot a
    indexed_slot1,  // top = slot a + (int(top) - b): a one-dimensional sensor's element
    binder_slot1,   // push slot a + (binder target's value - b): the same, indexed by a binder
    index_first,    // top = int(top) - b: the first index of a sensor's offset, less its low
    index_next,     // pop i; top = top * a + (int(i) - b): the offset with the next dimension
    offset_slot,    // top = slot a + top
    binder,         // push binder a's value
    action,         // push the action
    negate,
    logical_not,
    add,
    subtract,
    multiply,
    divide,
    equal,
    not_equal,
    less,
    less_equal,
    greater,
    greater_equal,
    min,  // pop v; top = v < top ? v : top
    max,  // pop v; top = v > top ? v : top
    abs,
    truth,                // top = top != 0 ? 1 : 0
    and_test,             // top == 0: top = 0 and jump to target; else pop
    or_test,              // top != 0: top = 1 and jump to target; else pop
    jump_if_zero,         // pop c; c == 0: jump to target
    jump,                 // to target
    binder_first,         // binder a's value = b
    binder_loop,          // binder a's value != b (the last): step it and jump to target
    add_loop,             // add; then as binder_loop: a sum's body ends with both
    became_slot,          // push became(slot a): slot a != 0 and the previous one == 0, as 1 or 0
    became_binder_slot1,  // the same of slot a + (binder target's value - b)
    sum_became,  // push the sum of became(slot a + j), j = 0 .. b, in order; binder target = value
    decide,      // pop x; (x != 0) == (value != 0): push value and jump to target
    element,     // top = const array a's values[top]
    memo_load,   // memo a computed in this run: push its value and jump to target
    memo_store,  // memo a = top, computed in this run
    memo_read,   // push memo a, which the code before has computed in this run
    end,         // the program's value is the top
  };

  struct Instruction {
    Code code = Code::end;
    bool previous = false;
    std::int32_t a = 0;
    std::int32_t b = 0;
    std::int32_t target = 0;
    double value = 0;
  };

  // What compile learns of each node reachable from the expression it compiles.
  struct Shape {
    std::int32_t parents = 0;  // edges into it from the nodes reachable
    std::int64_t size = 0;     // instructions the tree's code would take (saturating)
    bool loop_free = true;     // reads no binder and binds none: a memo skips no binder write
  };

  std::int32_t compile(ExprId expr);
  Shape& shape(ExprId expr);
  bool memoized(ExprId expr);
  void emit(ExprId expr, std::int32_t depth);
  void emit_node(ExprId expr, std::int32_t depth);
  bool emit_became(const Node& node);
  bool emit_sum_became(const Node& sum, std::int32_t low, std::int32_t high);
  // The memos that every path to the code being emitted has computed, as a log of marks:
  // what a conditional part computes is unmarked after it (forget_since).
  std::size_t marks() const { return marked_.size(); }
  void forget_since(std::size_t mark);
  std::int32_t here() const { return static_cast<std::int32_t>(code_.size()); }
  void push(Code code, std::int32_t a = 0, std::int32_t b = 0, double value = 0) {
    code_.push_back({code, previous_, a, b, 0, value});
  }
  // Sets where the jump at `at` goes, once that is known.
  void jump_from(std::int32_t at, std::int32_t to) {
    code_[static_cast<std::size_t>(at)].target = to;
  }

  const Model* model_;
  std::vector<Instruction> code_;  // every program, each ending with Code::end
  // Per ExprId from first_ on, -1 until compiled: only over the ids compiled, as the resolver
  // makes an Evaluator for each constant it evaluates and a model can have millions of nodes.
  std::vector<std::int32_t> entries_;
  ExprId first_ = 0;
  std::vector<double> stack_;  // as deep as the deepest program needs
  std::int32_t deepest_ = 0;
  bool previous_ = false;   // emitting the operand of a prev
  std::int32_t loops_ = 0;  // the loops (sum, any, all) around what is being emitted
  // Per compile: the shapes of the nodes reachable from the expression compiled.
  std::unordered_map<ExprId, Shape> shapes_;
  // A memo per (node, read on the previous observation): its value and the run it is of.
  std::map<std::pair<ExprId, bool>, std::int32_t> memo_of_;
  std::vector<double> memo_values_;
  std::vector<std::uint64_t> memo_runs_;
  std::vector<std::uint8_t> computed_;  // per memo, while a program is emitted
  std::vector<std::int32_t> marked_;
  std::uint64_t run_ = 0;  // this run's number: a memo of an earlier run is stale
};

}  // namespace rewardc::analyzer
