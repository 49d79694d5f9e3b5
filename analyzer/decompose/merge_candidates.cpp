// Where the arbiter's combination of module values can fail, read off the modules' ranges and
// states without enumerating anything: the candidates for the run-time merging of the paper's
// section 6 (Karlsson 1994), which only detection while training confirms.
#include <algorithm>
#include <cstdint>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>

#include "analyzer/decompose/decomposer.hpp"

namespace rewardc::analyzer::decompose_internal {

namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

// A family or a module outside one, with what the rules on ranges need to know of its members:
// whether some pair of them, or some member and a member of another side, has a reason.
struct Side {
  std::int32_t first = 0;  // its first module; members are consecutive
  std::int32_t size = 0;
  // Members whose reward can be positive, can be negative, and the first of each: one member
  // that can be both is no pair within the side.
  std::int32_t positive = 0;
  std::int32_t negative = 0;
  std::int32_t first_positive = -1;
  std::int32_t first_negative = -1;
  // The two lowest highs and the two highest lows, with their members, for the same reason.
  double high[2] = {infinity, infinity};
  std::int32_t high_member[2] = {-1, -1};
  double low[2] = {-infinity, -infinity};
  std::int32_t low_member[2] = {-1, -1};

  void add(std::int32_t m, const Module& module) {
    ++size;
    // Signs that are proved: an interval enclosure reaching past 0 shows no reward there.
    if (proved_positive(module)) {
      first_positive = positive++ == 0 ? m : first_positive;
    }
    if (proved_negative(module)) {
      first_negative = negative++ == 0 ? m : first_negative;
    }
    if (module.reward_high < high[1]) {
      int k = module.reward_high < high[0] ? 0 : 1;
      if (k == 0) {
        high[1] = high[0];
        high_member[1] = high_member[0];
      }
      high[k] = module.reward_high;
      high_member[k] = m;
    }
    if (module.reward_low > low[1]) {
      int k = module.reward_low > low[0] ? 0 : 1;
      if (k == 0) {
        low[1] = low[0];
        low_member[1] = low_member[0];
      }
      low[k] = module.reward_low;
      low_member[k] = m;
    }
  }
};

// Whether some member of `a` can be positive while some other module of `b` is negative.
bool opposite_signs(const Side& a, const Side& b, bool within) {
  if (within) {
    return a.positive > 0 && a.negative > 0 &&
           !(a.positive == 1 && a.negative == 1 && a.first_positive == a.first_negative);
  }
  return (a.positive > 0 && b.negative > 0) || (b.positive > 0 && a.negative > 0);
}

// Whether some member of `a` never pays more than some other module of `b` pays at least: its
// discounted values then never exceed that module's, and a maximum never lets it decide.
bool outranked(const Side& a, const Side& b, bool within) {
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      if (a.high_member[i] >= 0 && b.low_member[j] >= 0 &&
          (!within || a.high_member[i] != b.low_member[j]) && a.high[i] <= b.low[j]) {
        return true;
      }
    }
  }
  return false;
}

using Pair = std::pair<std::int32_t, std::int32_t>;
constexpr Pair no_pair{-1, -1};

void keep_first(Pair& kept, Pair found) {
  if (kept == no_pair || found < kept) {
    kept = found;
  }
}

}  // namespace

void Decomposer::find_merge_candidates() {
  const std::vector<Module>& modules = result_.modules;
  std::vector<Side> sides;
  std::vector<std::int32_t> side_of(modules.size());
  for (std::size_t m = 0; m < modules.size(); ++m) {
    if (modules[m].family < 0 || modules[m].member == 0) {
      sides.emplace_back().first = static_cast<std::int32_t>(m);
    }
    side_of[m] = static_cast<std::int32_t>(sides.size() - 1);
    sides.back().add(static_cast<std::int32_t>(m), modules[m]);
  }
  if (sides.size() > merge_side_limit) {
    result_.merge_candidates_skipped = true;
    return;
  }
  std::size_t n = sides.size();

  // The first pair of modules of each pair of sides that see a common slot, slot by slot: at a
  // slot, the first module of each side that sees it (and the second, within one side) make the
  // first pair sharing that slot, so the least over the slots is the first pair sharing any.
  std::vector<std::vector<std::int32_t>> seen_by(model_.slots.size());
  for (std::size_t m = 0; m < modules.size(); ++m) {
    for (const SensorUse& use : modules[m].sensors) {
      seen_by[static_cast<std::size_t>(use.slot)].push_back(static_cast<std::int32_t>(m));
    }
  }
  struct Run {
    std::int32_t side = 0;
    std::int32_t first = 0;
    std::int32_t second = -1;
  };
  std::vector<Pair> sharing(n * n, no_pair);
  std::vector<Run> runs;
  for (const std::vector<std::int32_t>& seers : seen_by) {
    // Modules in order, so a side's members are one run and the runs' sides increase.
    runs.clear();
    for (std::int32_t m : seers) {
      std::int32_t side = side_of[static_cast<std::size_t>(m)];
      if (!runs.empty() && runs.back().side == side) {
        runs.back().second = runs.back().second < 0 ? m : runs.back().second;
      } else {
        runs.push_back({side, m, -1});
      }
    }
    for (std::size_t i = 0; i < runs.size(); ++i) {
      auto a = static_cast<std::size_t>(runs[i].side);
      if (runs[i].second >= 0) {
        keep_first(sharing[a * n + a], {runs[i].first, runs[i].second});
      }
      for (std::size_t j = i + 1; j < runs.size(); ++j) {
        keep_first(sharing[a * n + static_cast<std::size_t>(runs[j].side)],
                   {runs[i].first, runs[j].first});
      }
    }
  }

  bool nearest = result_.arbiter == ArbiterKind::nearest_neighbor;
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i; j < n; ++j) {
      const Side& a = sides[i];
      const Side& b = sides[j];
      bool within = i == j;
      if (within && a.size < 2) {
        continue;
      }
      MergeCandidate c;
      c.within_family = within;
      Pair shown = sharing[i * n + j];
      if (opposite_signs(a, b, within)) {
        c.reasons.push_back(MergeReason::opposite_signs);
      }
      if (shown != no_pair) {
        c.reasons.push_back(MergeReason::shared_sensors);
      }
      c.discarded = {nearest && outranked(a, b, within),
                     nearest && !within && outranked(b, a, false)};
      if (c.discarded[0] || c.discarded[1]) {
        c.reasons.push_back(MergeReason::discarded);
      }
      if (c.reasons.empty()) {
        continue;
      }
      if (++result_.merge_candidate_count > merge_candidate_limit) {
        continue;
      }
      if (shown == no_pair) {
        shown = within ? Pair{a.first, a.first + 1} : Pair{a.first, b.first};
      }
      auto size_a = static_cast<std::uint64_t>(a.size);
      c.pairs = within ? size_a * (size_a - 1) / 2 : size_a * static_cast<std::uint64_t>(b.size);
      set_pair(c, shown.first, shown.second);
      result_.merge_candidates.push_back(std::move(c));
    }
  }
}

// The pair shown for a candidate, and what a module merged over it would see.
void Decomposer::set_pair(MergeCandidate& c, std::int32_t a, std::int32_t b) const {
  c.modules = {a, b};
  std::vector<SlotId> first;
  std::vector<SlotId> second;
  for (const SensorUse& use : result_.modules[static_cast<std::size_t>(a)].sensors) {
    first.push_back(use.slot);
  }
  for (const SensorUse& use : result_.modules[static_cast<std::size_t>(b)].sensors) {
    second.push_back(use.slot);
  }
  std::set_intersection(first.begin(), first.end(), second.begin(), second.end(),
                        std::back_inserter(c.shared));
  std::set_union(first.begin(), first.end(), second.begin(), second.end(),
                 std::back_inserter(c.sensors));
  for (SlotId s : c.sensors) {
    c.states *= static_cast<std::uint64_t>(model_.slots[static_cast<std::size_t>(s)].domain.size());
  }
}

// Where an approximate split's residual is not zero between two of its parts, their modules
// are a candidate whose states are known before training (ResidualPair::region): the reason
// joins the pair's candidate, or makes one.
void Decomposer::add_residual_candidates() {
  if (result_.merge_candidates_skipped) {
    return;
  }
  bool added = false;
  for (const ApproximateSplit& split : result_.approximation.splits) {
    if (!split.applied) {
      continue;
    }
    for (const ResidualPair& pair : split.pairs) {
      std::int32_t a = split.parts[static_cast<std::size_t>(pair.parts[0])].module;
      std::int32_t b = split.parts[static_cast<std::size_t>(pair.parts[1])].module;
      if (a < 0 || b < 0) {
        continue;
      }
      auto found = std::find_if(result_.merge_candidates.begin(), result_.merge_candidates.end(),
                                [&](const MergeCandidate& c) {
                                  return !c.within_family && c.modules[0] == a && c.modules[1] == b;
                                });
      if (found != result_.merge_candidates.end()) {
        found->reasons.push_back(MergeReason::residual);
        continue;
      }
      if (++result_.merge_candidate_count > merge_candidate_limit) {
        continue;
      }
      MergeCandidate c;
      c.reasons = {MergeReason::residual};
      set_pair(c, a, b);
      result_.merge_candidates.push_back(std::move(c));
      added = true;
    }
  }
  if (added) {
    // Side order: a fitted module is a side of its own, so its first module orders it.
    std::stable_sort(
        result_.merge_candidates.begin(), result_.merge_candidates.end(),
        [](const MergeCandidate& x, const MergeCandidate& y) { return x.modules < y.modules; });
  }
}

}  // namespace rewardc::analyzer::decompose_internal
