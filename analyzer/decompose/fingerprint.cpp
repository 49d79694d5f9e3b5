// FNV-1a 64 of the parts of a Model and its Decomposition that shape an agent's tables.
#include "analyzer/decompose/fingerprint.hpp"

#include <bit>
#include <optional>
#include <string_view>
#include <vector>

namespace rewardc::analyzer {

namespace {

// Integers go in as 8 little-endian bytes and strings with their length first, so that no
// two different sequences of fields hash the same bytes.
class Hasher {
 public:
  void bytes(const unsigned char* p, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      hash_ = (hash_ ^ p[i]) * 0x100000001b3ULL;
    }
  }
  void u64(std::uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) {
      b[i] = static_cast<unsigned char>(v >> (8 * i));
    }
    bytes(b, 8);
  }
  void i64(std::int64_t v) { u64(static_cast<std::uint64_t>(v)); }
  void text(std::string_view s) {
    u64(s.size());
    bytes(reinterpret_cast<const unsigned char*>(s.data()), s.size());
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// A node's hash from its own fields and its operands' hashes, each node hashed once: a let's
// subtree that many uses share costs one walk.
class TreeHasher {
 public:
  explicit TreeHasher(const Model& model) : model_(model), done_(model.nodes.size()) {}

  std::uint64_t node(ExprId id) {
    if (id == no_expr) {
      return 0;
    }
    std::optional<std::uint64_t>& known = done_[static_cast<std::size_t>(id)];
    if (known) {
      return *known;
    }
    const Node& n = model_.node(id);
    std::vector<std::uint64_t> operands;
    operands.reserve(n.operands.size());
    for (ExprId operand : n.operands) {
      operands.push_back(node(operand));
    }
    Hasher h;
    h.u64(static_cast<std::uint64_t>(n.op));
    h.u64(static_cast<std::uint64_t>(n.type.kind));
    h.i64(n.type.enumeration);
    h.u64(std::bit_cast<std::uint64_t>(n.value));
    h.i64(n.index);
    if (binds_binder(n.op) || n.op == Op::binder) {
      const Binder& b = model_.binders[static_cast<std::size_t>(n.index)];
      h.i64(b.low);
      h.i64(b.high);
    }
    if (n.op == Op::element) {
      for (double v : model_.const_arrays[static_cast<std::size_t>(n.index)].values) {
        h.u64(std::bit_cast<std::uint64_t>(v));
      }
    }
    h.u64(operands.size());
    for (std::uint64_t o : operands) {
      h.u64(o);
    }
    known = h.value();
    return *known;
  }

 private:
  const Model& model_;
  std::vector<std::optional<std::uint64_t>> done_;
};

}  // namespace

std::uint64_t reward_fingerprint(const Model& model) {
  TreeHasher tree(model);
  Hasher h;
  h.text("rewardc reward fingerprint 1");
  h.u64(tree.node(model.reward));
  h.u64(static_cast<std::uint64_t>(model.termination_kind));
  h.u64(tree.node(model.termination));
  return h.value() == 0 ? 1 : h.value();
}

std::uint64_t fingerprint(const Model& model, const Decomposition& decomposition) {
  Hasher h;
  // Changes whenever what is hashed, or what a table's values mean, changes. 2: an
  // achievement's table holds the latched value c / (1 - gamma), not c, and the values of
  // episodes that terminate include the constant terms.
  h.text("rewardc fingerprint 2");
  h.u64(model.slots.size());
  for (const Slot& slot : model.slots) {
    h.text(slot.name);
    h.i64(slot.domain.low);
    h.i64(slot.domain.size());
  }
  h.u64(model.actions.size());
  for (const Action& action : model.actions) {
    h.text(action.name);
  }
  // A const array's values are the reward's weights: checkpoints trained with other values
  // must not load. Hashed only when the spec has one, so that other fingerprints stay as
  // they were.
  for (const ConstArray& array : model.const_arrays) {
    h.text(array.name);
    h.u64(array.values.size());
    for (double v : array.values) {
      h.u64(std::bit_cast<std::uint64_t>(v));
    }
  }
  h.u64(decomposition.modules.size());
  for (const Module& m : decomposition.modules) {
    h.text(m.name);
    h.u64(m.sensors.size());
    for (const SensorUse& use : m.sensors) {
      h.i64(use.slot);
    }
    h.u64(m.states);
    h.i64(m.achievement ? m.achievement_slot : -1);
    h.i64(m.family);
    h.i64(m.member);
    h.i64(m.family >= 0 ? decomposition.families[static_cast<std::size_t>(m.family)].size : 1);
  }
  // Hashed only where they apply, so that other fingerprints stay as they were. A constant's
  // tables are counted from k / (1 - gamma) since the constants were paid on each module's
  // steps (modular/objective_payments.hpp); before, its episodes' ends held k's end value.
  if (decomposition.constant_offset != 0) {
    h.text("constant terms paid on each module's steps");
    // One payer's table holds the costs to the end, the others' none of them.
    if (decomposition.constant_payer >= 0) {
      h.text("paid by");
      h.i64(decomposition.constant_payer);
    }
  }
  // A pay-once achievement's table holds c at its goal, not the latched c / (1 - gamma); a
  // module's rewards that read prev are a function of the transition.
  for (const Module& m : decomposition.modules) {
    if (m.achievement_pays_once || !m.previous_slots.empty()) {
      h.text(m.name);
      h.u64(m.achievement_pays_once ? 1 : 0);
      h.u64(m.previous_slots.size());
      for (SlotId slot : m.previous_slots) {
        h.i64(slot);
      }
    }
  }
  // A declared end decides what relabelled updates bootstrap on.
  if (model.termination_kind != Model::Termination::undeclared) {
    h.text(model.termination_kind == Model::Termination::never ? "terminates never"
                                                               : "terminates when");
    h.u64(model.termination_slots.size());
    for (SlotId slot : model.termination_slots) {
      h.i64(slot);
    }
  }
  return h.value();
}

}  // namespace rewardc::analyzer
