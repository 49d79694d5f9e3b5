// The Model's expression IR as C++ expression text that computes exactly what the evaluator
// computes: the same double operations in the same order, constant subexpressions folded to
// the evaluator's own results, so generated and interpreted rewards agree bit for bit.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/model/evaluator.hpp"
#include "analyzer/model/model.hpp"

namespace rewardc::codegen {

// Thrown when a family's split pieces pin different reads in different members, so that
// one piece of code cannot serve them all; the caller then emits the members one by one.
struct NonUniformFamily {};

// An exactly representable C++ literal for a double (hexadecimal where needed).
std::string double_literal(double value);

// The const arrays that the emitted code indexes at run time, as `detail::const_array_<id>`
// definitions (for the header's `namespace detail`).
std::string const_array_definitions(const analyzer::Model& model);

class ExpressionEmitter {
 public:
  // `pin_values`: one per slot, the value a piece's pinned slot takes
  // (Decomposition::pin_values); kept by reference.
  ExpressionEmitter(const analyzer::Model& model, const std::vector<std::int32_t>& pin_values);

  // The global reward: sums are loops, lets are calls.
  std::string reward();

  // Any expression of the model outside a module (the termination condition).
  std::string expression(analyzer::ExprId id);

  // A let's value, as the body of its function.
  std::string let_value(std::int32_t let);

  // One piece of a module: its term under its bindings, the scale steps and the multiplier.
  // A `family` makes its binders the run-time variables `b<id>` (a family's member);
  // `member_pins` then holds each member's pinned slots for this piece, else only the
  // piece's own.
  std::string piece(const analyzer::Term& term, const analyzer::Piece& piece,
                    const analyzer::Family* family,
                    const std::vector<const std::vector<analyzer::SlotId>*>& member_pins);

  // `value` (C++ text) through a piece's scale steps and multiplier, as piece() applies them
  // to the term's value: a family's reward range as its members' factors scale one range.
  std::string scaled(const analyzer::Term& term, const analyzer::Piece& piece,
                     const analyzer::Family* family, const std::string& value);

  // The C++ name of a binder's run-time variable.
  static std::string binder_variable(std::int32_t binder);

  // Whether let `let`'s value reads the previous observation (prev, became): its function then
  // takes it as a third parameter, `previous`.
  bool let_reads_previous(std::int32_t let) const {
    return let_reads_previous_[static_cast<std::size_t>(let)];
  }
  // Whether the text emitted since the last call to this function names `previous` (prev's
  // reads, or a let that reads it): the code around it must then declare it.
  bool take_reads_previous() {
    const bool reads = wrote_previous_;
    wrote_previous_ = false;
    return reads;
  }

 private:
  bool foldable(analyzer::ExprId id);
  double fold(analyzer::ExprId id);
  std::string emit(analyzer::ExprId id);
  // Binds the term's binders: a family's are run-time variables, the others known values.
  void enter_term(const analyzer::Term& term, const analyzer::Family* family);
  std::string apply_scale(const analyzer::Term& term, const analyzer::Piece& piece,
                          std::string text);
  std::string read_slot(analyzer::SlotId slot);
  std::string emit_indexed(const analyzer::Node& n);
  std::string emit_loop(const analyzer::Node& n);
  std::string emit_list(const analyzer::Node& n, const char* helper);
  // In pin mode: whether every member pins `slot_of(m)`, none does, or they differ (throws).
  template <typename SlotOf>
  bool pinned_in_all(SlotOf slot_of);
  // The pin value every member gives `slot_of(m)` (throws when they differ).
  template <typename SlotOf>
  double member_pin_value(SlotOf slot_of);
  bool pinned_known(analyzer::SlotId slot) const;
  void reset_scope();
  // The observation a slot read reads: `previous` inside prev, else `obs`.
  const char* observation() const { return in_previous_ ? "previous" : "obs"; }

  const analyzer::Model& model_;
  analyzer::Evaluator evaluator_;
  const std::vector<std::int32_t>& pins_;           // every slot at its pin value
  std::vector<std::optional<std::int32_t>> known_;  // binder values fixed at generation
  std::vector<bool> runtime_;                       // binders held in a C++ variable
  std::vector<std::int32_t> let_of_node_;           // node -> let index, or -1
  std::int32_t emitting_let_ = -1;                  // the let whose own function is being emitted
  bool pin_mode_ = false;                     // a split piece: reads of pinned slots are constants
  const analyzer::Family* family_ = nullptr;  // the family whose member a piece is
  std::vector<const std::vector<analyzer::SlotId>*> member_pins_;
  std::vector<bool> let_reads_previous_;  // per let
  bool in_previous_ = false;              // emitting prev's operand
  bool wrote_previous_ = false;           // see take_reads_previous
};

}  // namespace rewardc::codegen
