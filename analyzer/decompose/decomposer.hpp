// Internal to decompose/: the state that the steps of decompose() share. Each step is defined
// in the .cpp file of its concept; nothing outside this directory includes this header.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "analyzer/decompose/decompose.hpp"
#include "analyzer/decompose/decomposition.hpp"
#include "analyzer/decompose/separability.hpp"
#include "analyzer/decompose/term_evaluator.hpp"
#include "analyzer/model/model.hpp"
#include "grammar/diagnostics.hpp"

// Internal to decompose/: not part of the analyzer's interface.
namespace rewardc::analyzer::decompose_internal {

// Points a piece's finiteness check enumerates at most (beyond: interval arithmetic).
inline constexpr std::int64_t pin_check_points = std::int64_t{1} << 16;

// Terms that share a slot, directly or through other terms: the syntactic grouping.
struct Group {
  std::vector<std::int32_t> terms;
  std::vector<SlotId> slots;  // sorted
  bool reads_action = false;
  std::int32_t family = -1;  // candidate family (index into Candidate list)
  std::int32_t member = 0;
};

struct Candidate {
  std::vector<FamilyAxis> axes;      // outermost first
  std::vector<std::int32_t> groups;  // member m is groups[m], numbered as Family's members
};

class Decomposer {
 public:
  Decomposer(const Model& model, const DecomposeOptions& options, grammar::Diagnostics& diagnostics)
      : model_(model), options_(options), diagnostics_(diagnostics) {}
  // The approximate pass: `model` is the fitted model, and each applied split replaces its
  // group's module by one module per part, whose term is `expressions[split][part]`.
  Decomposer(const Model& model, const DecomposeOptions& options, grammar::Diagnostics& diagnostics,
             const std::vector<ApproximateSplit>& splits,
             const std::vector<std::vector<ExprId>>& expressions)
      : model_(model),
        options_(options),
        diagnostics_(diagnostics),
        splits_(&splits),
        split_expressions_(&expressions) {}

  // decompose.cpp
  std::optional<Decomposition> run();

 private:
  const Term& term(std::int32_t t) const { return result_.terms[static_cast<std::size_t>(t)]; }

  // decompose.cpp
  void group_terms();
  std::vector<Module> split_group(const Group& g);
  // Sets the pin values of the group's slots so that every piece of its terms that pins a
  // slot is finite on every state, checked; false (pins left at the lowest values) when no
  // candidate is found.
  bool choose_pins(const Group& g, const std::vector<std::vector<SlotId>>& components);
  bool piece_finite(std::int32_t term, const std::vector<SlotId>& pinned);
  bool divides(ExprId id);
  void build_modules();

  // approximation_pass.cpp
  void apply_splits();
  void count_split_states();
  void check_fitted_modules();

  // families.cpp
  void find_family_candidates();
  void validate_families();
  bool affine(const Family& family, SlotId first, const std::vector<SlotId>& seconds, SlotId slot,
              std::int32_t m) const;

  // relevance.cpp
  void find_sensors(Module& m, std::int32_t id);

  // module_sizes.cpp
  bool check_sizes();
  std::string describe_state(const Module& m) const;

  // value_ranges.cpp
  void find_range(Module& m);
  void see_rewards(Module& m);

  // achievements.cpp
  void find_achievement(Module& m);
  // A family is an achievement only if every member is; otherwise no member is.
  void unify_family_achievements();

  // relabelling.cpp
  void find_relabelling();

  // constant_payer.cpp
  void choose_constant_payer();
  // A constant term's warning, said once the payer is known: `head` is what makes it constant.
  void warn_constant(Span span, std::string head) {
    constant_warnings_.emplace_back(span, std::move(head));
  }
  void warn_constants();

  // module_naming.cpp
  std::string slot_list_name(const std::vector<SlotId>& slots,
                             const std::function<std::string(std::size_t)>& element) const;
  void name_modules();
  std::string base_name(const Module& m,
                        const std::function<std::string(std::size_t)>& element) const;

  // warnings.cpp
  void warn();

  // arbiter_choice.cpp
  void recommend_arbiter();

  // merge_candidates.cpp
  void find_merge_candidates();
  void add_residual_candidates();
  void set_pair(MergeCandidate& c, std::int32_t a, std::int32_t b) const;

  void warning(Span span, std::string message) {
    diagnostics_.warning(span, message);
    result_.warnings.push_back({span, std::move(message)});
  }

  const Model& model_;
  const DecomposeOptions& options_;
  grammar::Diagnostics& diagnostics_;
  const std::vector<ApproximateSplit>* splits_ = nullptr;
  const std::vector<std::vector<ExprId>>* split_expressions_ = nullptr;
  Decomposition result_;
  std::vector<std::pair<Span, std::string>> constant_warnings_;
  std::optional<TermEvaluator> evaluator_;
  std::vector<std::int32_t> lowest_;  // every slot at its lowest value; scratch, restored
  std::vector<Group> groups_;
  std::vector<Candidate> candidates_;
  std::vector<std::int32_t> action_terms_;
  std::vector<Piece> action_pieces_;
  std::unordered_map<ExprId, std::int64_t> costs_;
  std::unordered_map<ExprId, bool> divides_;
  // Shared by every group's separability tests and every module's value range.
  WorkBudget budget_;
  std::vector<std::int32_t> stamp_;
  std::vector<SlotId> parent_;
  std::vector<SlotId> unrewarded_;  // slots in no module's reward_slots
};

}  // namespace rewardc::analyzer::decompose_internal
