#include "analyzer/model/evaluator_program.hpp"

#include <algorithm>
#include <cmath>

namespace rewardc::analyzer {

namespace {

// The ops whose value is always exactly 0 or 1, which `truth` would leave as it is. (Not a
// bool slot: an observation out of its domain would then differ.)
bool exactly_truth(Op op) {
  switch (op) {
    case Op::logical_not:
    case Op::equal:
    case Op::not_equal:
    case Op::less:
    case Op::less_equal:
    case Op::greater:
    case Op::greater_equal:
    case Op::logical_and:
    case Op::logical_or:
    case Op::all:
    case Op::any:
      return true;
    default:
      return false;
  }
}

}  // namespace

std::int32_t EvaluatorProgram::compile(ExprId expr) {
  if (entries_.empty()) {
    first_ = expr;
  } else if (expr < first_) {
    entries_.insert(entries_.begin(), static_cast<std::size_t>(first_ - expr), -1);
    first_ = expr;
  }
  const auto k = static_cast<std::size_t>(expr - first_);
  if (entries_.size() <= k) {
    entries_.resize(k + 1, -1);
  }
  shapes_.clear();
  shape(expr);
  const std::int32_t start = here();
  emit(expr, 0);
  push(Code::end);
  entries_[k] = start;
  shapes_.clear();
  forget_since(0);
  // One more than the deepest: the bottom value is never read, it is where the top points
  // while the stack is empty.
  stack_.resize(static_cast<std::size_t>(deepest_) + 1);
  return start;
}

// Counts the edges into every node reachable from expr, over the DAG once (a let's value is
// one node however often it is used), with the tree's code size and whether a binder is read
// or bound below.
EvaluatorProgram::Shape& EvaluatorProgram::shape(ExprId expr) {
  const auto [at, fresh] = shapes_.try_emplace(expr);
  Shape& mine = at->second;  // references into an unordered_map survive its rehashing
  if (!fresh) {
    return mine;
  }
  const Node& node = model_->node(expr);
  mine.size = 1;
  mine.loop_free = node.op != Op::binder && !binds_binder(node.op);
  constexpr std::int64_t saturated = std::int64_t{1} << 40;
  for (ExprId operand : node.operands) {
    Shape& child = shape(operand);
    ++child.parents;
    // A loop's code holds its body twice (the first term, then the loop).
    const std::int64_t copies = binds_binder(node.op) ? 2 : 1;
    mine.size = std::min(saturated, mine.size + copies * child.size);
    mine.loop_free = mine.loop_free && child.loop_free;
  }
  return mine;
}

// Whether expr gets a memo: it would be computed more than once per run (used by several
// nodes, or inside a loop that does not change it), it is worth more than the memo's two
// instructions, and skipping it skips no binder write (Evaluator::binder reads where the loops
// left theirs).
bool EvaluatorProgram::memoized(ExprId expr) {
  const Shape& s = shapes_.at(expr);
  return s.loop_free && s.size >= 4 && (s.parents >= 2 || loops_ > 0);
}

// Emits code that leaves expr's value on the stack, which holds `depth` values before it.
void EvaluatorProgram::emit(ExprId expr, std::int32_t depth) {
  if (!memoized(expr)) {
    emit_node(expr, depth);
    return;
  }
  const auto [at, fresh] =
      memo_of_.try_emplace({expr, previous_}, static_cast<std::int32_t>(memo_values_.size()));
  if (fresh) {
    memo_values_.push_back(0.0);
    memo_runs_.push_back(0);
    computed_.push_back(0);
  }
  const std::int32_t memo = at->second;
  deepest_ = std::max(deepest_, depth + 1);
  const auto k = static_cast<std::size_t>(memo);
  if (computed_[k] != 0) {
    // Every path here has computed it: so a let used twice is compiled once.
    push(Code::memo_read, memo);
    return;
  }
  const std::int32_t load = here();
  push(Code::memo_load, memo);
  emit_node(expr, depth);
  push(Code::memo_store, memo);
  jump_from(load, here());
  computed_[k] = 1;
  marked_.push_back(memo);
}

void EvaluatorProgram::forget_since(std::size_t mark) {
  while (marked_.size() > mark) {
    computed_[static_cast<std::size_t>(marked_.back())] = 0;
    marked_.pop_back();
  }
}

// became(b) of a slot, or of a one-dimensional sensor's element indexed by a binder, the form
// of most latched rewards (`sum(i : ...) became(visited[i])`): one instruction for the four of
// `b and not prev(b)`, with the same value.
bool EvaluatorProgram::emit_became(const Node& node) {
  const ExprId value = node.operands[0];
  const Node& was_not = model_->node(node.operands[1]);
  if (previous_ || was_not.op != Op::logical_not) {
    return false;
  }
  const Node& before = model_->node(was_not.operands[0]);
  if (before.op != Op::previous || before.operands[0] != value) {
    return false;
  }
  const Node& read = model_->node(value);
  if (read.op == Op::slot) {
    push(Code::became_slot, read.index);
    return true;
  }
  if (read.op != Op::indexed_slot) {
    return false;
  }
  const Sensor& sensor = model_->sensors[static_cast<std::size_t>(read.index)];
  if (read.operands.empty()) {
    push(Code::became_slot, sensor.first_slot);
    return true;
  }
  if (read.operands.size() == 1 && model_->node(read.operands[0]).op == Op::binder) {
    push(Code::became_binder_slot1, sensor.first_slot, sensor.dimensions[0].low);
    code_.back().target = model_->node(read.operands[0]).index;
    return true;
  }
  return false;
}

// `sum(i : low .. high) became(b[i])`, every latched reward's form, as one instruction: the
// same additions in the same order (the first term starts the sum), the binder left at high as
// the loop leaves it. Not where the body is memoized: its memo would never be stored.
bool EvaluatorProgram::emit_sum_became(const Node& sum, std::int32_t low, std::int32_t high) {
  const ExprId body = sum.operands[0];
  const Node& node = model_->node(body);
  if (previous_ || memoized(body) || node.op != Op::logical_and) {
    return false;
  }
  const std::size_t size = code_.size();
  if (!emit_became(node)) {
    return false;
  }
  const Instruction became = code_.back();
  if (became.code != Code::became_binder_slot1 || became.target != sum.index) {
    code_.resize(size);
    return false;
  }
  code_.resize(size);
  push(Code::sum_became, became.a + (low - became.b), high - low, static_cast<double>(high));
  code_.back().target = sum.index;
  return true;
}

void EvaluatorProgram::emit_node(ExprId expr, std::int32_t depth) {
  deepest_ = std::max(deepest_, depth + 1);
  const Node& node = model_->node(expr);
  const std::vector<ExprId>& operands = node.operands;
  auto binary = [&](Code code) {
    emit(operands[0], depth);
    emit(operands[1], depth + 1);
    push(code);
  };
  auto unary = [&](Code code) {
    emit(operands[0], depth);
    push(code);
  };
  switch (node.op) {
    case Op::constant:
      push(Code::constant, 0, 0, node.value);
      return;
    case Op::slot:
      push(Code::slot, node.index);
      return;
    case Op::indexed_slot: {
      const Sensor& sensor = model_->sensors[static_cast<std::size_t>(node.index)];
      const std::int32_t first_slot = sensor.first_slot;
      const std::vector<Dimension>& dimensions = sensor.dimensions;
      if (operands.empty()) {
        push(Code::slot, first_slot);
      } else if (operands.size() == 1 && model_->node(operands[0]).op == Op::binder) {
        // int(double(v)) is v: the binder's value indexes as the tree's conversions do.
        push(Code::binder_slot1, first_slot, dimensions[0].low);
        code_.back().target = model_->node(operands[0]).index;
      } else if (operands.size() == 1) {
        emit(operands[0], depth);
        push(Code::indexed_slot1, first_slot, dimensions[0].low);
      } else {
        // The offset is an integer smaller than the slot count, so the stack's double holds it
        // exactly, as the tree's int64 does.
        emit(operands[0], depth);
        push(Code::index_first, 0, dimensions[0].low);
        for (std::size_t d = 1; d < operands.size(); ++d) {
          emit(operands[d], depth + 1);
          push(Code::index_next, dimensions[d].size(), dimensions[d].low);
        }
        push(Code::offset_slot, first_slot);
      }
      return;
    }
    case Op::binder:
      push(Code::binder, node.index);
      return;
    case Op::action:
      push(Code::action);
      return;
    case Op::negate:
      unary(Code::negate);
      return;
    case Op::logical_not:
      unary(Code::logical_not);
      return;
    case Op::abs:
      unary(Code::abs);
      return;
    case Op::add:
      binary(Code::add);
      return;
    case Op::subtract:
      binary(Code::subtract);
      return;
    case Op::multiply:
      binary(Code::multiply);
      return;
    case Op::divide:
      binary(Code::divide);
      return;
    case Op::equal:
      binary(Code::equal);
      return;
    case Op::not_equal:
      binary(Code::not_equal);
      return;
    case Op::less:
      binary(Code::less);
      return;
    case Op::less_equal:
      binary(Code::less_equal);
      return;
    case Op::greater:
      binary(Code::greater);
      return;
    case Op::greater_equal:
      binary(Code::greater_equal);
      return;
    case Op::min:
    case Op::max: {
      emit(operands[0], depth);
      for (std::size_t i = 1; i < operands.size(); ++i) {
        emit(operands[i], depth + 1);
        push(node.op == Op::min ? Code::min : Code::max);
      }
      return;
    }
    case Op::logical_and:
    case Op::logical_or: {
      if (node.op == Op::logical_and && emit_became(node)) {
        return;
      }
      emit(operands[0], depth);
      const std::int32_t test = here();
      push(node.op == Op::logical_and ? Code::and_test : Code::or_test);
      const std::size_t mark = marks();  // the second operand may be skipped
      emit(operands[1], depth);
      forget_since(mark);
      if (!exactly_truth(model_->node(operands[1]).op)) {
        push(Code::truth);
      }
      jump_from(test, here());
      return;
    }
    case Op::select: {
      emit(operands[0], depth);
      const std::int32_t test = here();
      push(Code::jump_if_zero);
      const std::size_t mark = marks();  // one branch runs, not both
      emit(operands[1], depth);
      forget_since(mark);
      const std::int32_t skip = here();
      push(Code::jump);
      jump_from(test, here());
      emit(operands[2], depth);
      forget_since(mark);
      jump_from(skip, here());
      return;
    }
    case Op::sum: {
      const Binder& binder = model_->binders[static_cast<std::size_t>(node.index)];
      if (binder.low > binder.high) {
        push(Code::constant, 0, 0, 0.0);
        return;
      }
      const std::int32_t low = binder.low;
      const std::int32_t high = binder.high;
      if (emit_sum_became(node, low, high)) {
        return;
      }
      // The first term starts the sum, as in the tree (a one-term sum is its term, -0.0
      // included); each later one is added to it in binder order, the bounds being constants:
      // the body's copy runs for low + 1 .. high and ends with add_loop.
      push(Code::binder_first, node.index, low);
      ++loops_;
      emit(operands[0], depth);
      if (low < high) {
        push(Code::binder_first, node.index, low + 1);
        const std::int32_t body = here();
        // The loop runs only for a second value: what its copy alone computes may not be.
        const std::size_t mark = marks();
        emit(operands[0], depth + 1);
        forget_since(mark);
        push(Code::add_loop, node.index, high);
        jump_from(here() - 1, body);
      }
      --loops_;
      return;
    }
    case Op::all:
    case Op::any: {
      const Binder& binder = model_->binders[static_cast<std::size_t>(node.index)];
      const double deciding = node.op == Op::any ? 1.0 : 0.0;
      if (binder.low > binder.high) {
        push(Code::constant, 0, 0, 1.0 - deciding);
        return;
      }
      const std::int32_t low = binder.low;
      const std::int32_t high = binder.high;
      push(Code::binder_first, node.index, low);
      const std::int32_t body = here();
      ++loops_;
      emit(operands[0], depth);
      --loops_;
      const std::int32_t decide = here();
      push(Code::decide, 0, 0, deciding);
      push(Code::binder_loop, node.index, high);
      jump_from(here() - 1, body);
      push(Code::constant, 0, 0, 1.0 - deciding);
      jump_from(decide, here());
      return;
    }
    case Op::previous:
      // The resolver refuses prev inside prev, so there is no outer one to restore.
      previous_ = true;
      emit(operands[0], depth);
      previous_ = false;
      return;
    case Op::element:
      emit(operands[0], depth);
      push(Code::element, node.index);
      return;
  }
}

double EvaluatorProgram::run(std::int32_t entry, std::span<const std::int32_t> observation,
                             std::span<const std::int32_t> previous, std::int32_t action,
                             std::span<std::int32_t> binders) {
  const Instruction* const code = code_.data();
  const Instruction* pc = code + entry;
  // A memo holds a value of this run only: the observation, previous and action are new.
  const std::uint64_t run = ++run_;
  double* const memo_values = memo_values_.data();
  std::uint64_t* const memo_runs = memo_runs_.data();
  double* top = stack_.data();  // the top value
  const std::int32_t* const sources[2] = {observation.data(), previous.data()};
  std::int32_t* const binder = binders.data();
  auto slot = [&](const Instruction& in, std::int64_t s) {
    return double(sources[in.previous][s]);
  };
  auto truth = [](bool value) { return value ? 1.0 : 0.0; };
  // `b and not prev(b)` as and_test and logical_not compute it: 0.0 where b is 0.
  auto became = [](std::int32_t now, std::int32_t before) {
    return now != 0 && before == 0 ? 1.0 : 0.0;
  };
  for (;;) {
    const Instruction& in = *pc++;
    switch (in.code) {
      case Code::constant:
        *++top = in.value;
        break;
      case Code::slot:
        *++top = slot(in, in.a);
        break;
      case Code::indexed_slot1:
        // The resolver proved every index an in-range integer for every binder value.
        *top = slot(in, in.a + (static_cast<std::int64_t>(*top) - in.b));
        break;
      case Code::binder_slot1:
        *++top = slot(in, in.a + (std::int64_t{binder[in.target]} - in.b));
        break;
      case Code::index_first:
        *top = double(static_cast<std::int64_t>(*top) - in.b);
        break;
      case Code::index_next: {
        const auto index = static_cast<std::int64_t>(*top--);
        *top = double(static_cast<std::int64_t>(*top) * in.a + (index - in.b));
        break;
      }
      case Code::offset_slot:
        *top = slot(in, in.a + static_cast<std::int64_t>(*top));
        break;
      case Code::binder:
        *++top = binder[in.a];
        break;
      case Code::action:
        *++top = action;
        break;
      case Code::negate:
        *top = -*top;
        break;
      case Code::logical_not:
        *top = *top != 0 ? 0.0 : 1.0;
        break;
      case Code::add:
        --top;
        *top = top[0] + top[1];
        break;
      case Code::subtract:
        --top;
        *top = top[0] - top[1];
        break;
      case Code::multiply:
        --top;
        *top = top[0] * top[1];
        break;
      case Code::divide:
        --top;
        *top = top[0] / top[1];
        break;
      case Code::equal:
        --top;
        *top = truth(top[0] == top[1]);
        break;
      case Code::not_equal:
        --top;
        *top = truth(top[0] != top[1]);
        break;
      case Code::less:
        --top;
        *top = truth(top[0] < top[1]);
        break;
      case Code::less_equal:
        --top;
        *top = truth(top[0] <= top[1]);
        break;
      case Code::greater:
        --top;
        *top = truth(top[0] > top[1]);
        break;
      case Code::greater_equal:
        --top;
        *top = truth(top[0] >= top[1]);
        break;
      case Code::min:
        --top;
        *top = top[1] < top[0] ? top[1] : top[0];
        break;
      case Code::max:
        --top;
        *top = top[1] > top[0] ? top[1] : top[0];
        break;
      case Code::abs:
        *top = std::fabs(*top);
        break;
      case Code::truth:
        *top = truth(*top != 0);
        break;
      case Code::and_test:
        if (*top != 0) {
          --top;
        } else {
          *top = 0.0;
          pc = code + in.target;
        }
        break;
      case Code::or_test:
        if (*top != 0) {
          *top = 1.0;
          pc = code + in.target;
        } else {
          --top;
        }
        break;
      case Code::jump_if_zero:
        // `c != 0 ? then : else`: NaN takes the then branch, as c == 0 is false for it.
        if (*top-- == 0) {
          pc = code + in.target;
        }
        break;
      case Code::jump:
        pc = code + in.target;
        break;
      case Code::binder_first:
        binder[in.a] = in.b;
        break;
      case Code::binder_loop:
        if (binder[in.a] != in.b) {
          ++binder[in.a];
          pc = code + in.target;
        }
        break;
      case Code::add_loop:
        --top;
        *top = top[0] + top[1];
        if (binder[in.a] != in.b) {
          ++binder[in.a];
          pc = code + in.target;
        }
        break;
      case Code::became_slot:
        *++top = became(sources[0][in.a], sources[1][in.a]);
        break;
      case Code::became_binder_slot1: {
        const std::int64_t s = in.a + (std::int64_t{binder[in.target]} - in.b);
        *++top = became(sources[0][s], sources[1][s]);
        break;
      }
      case Code::sum_became: {
        const std::int32_t* const now = sources[0] + in.a;
        const std::int32_t* const before = sources[1] + in.a;
        double total = became(now[0], before[0]);
        for (std::int32_t j = 1; j <= in.b; ++j) {
          total = total + became(now[j], before[j]);
        }
        binder[in.target] = static_cast<std::int32_t>(in.value);
        *++top = total;
        break;
      }
      case Code::decide:
        if ((*top != 0) == (in.value != 0)) {
          *top = in.value;
          pc = code + in.target;
        } else {
          --top;
        }
        break;
      case Code::element:
        // The resolver proved the index an in-range integer for every binder value.
        *top = model_->const_arrays[static_cast<std::size_t>(in.a)]
                   .values[static_cast<std::size_t>(*top)];
        break;
      case Code::memo_load:
        if (memo_runs[in.a] == run) {
          *++top = memo_values[in.a];
          pc = code + in.target;
        }
        break;
      case Code::memo_store:
        memo_values[in.a] = *top;
        memo_runs[in.a] = run;
        break;
      case Code::memo_read:
        *++top = memo_values[in.a];
        break;
      case Code::end:
        return *top;
    }
  }
}

}  // namespace rewardc::analyzer
