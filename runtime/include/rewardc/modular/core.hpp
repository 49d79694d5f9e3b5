// The modular agent's core: the module tables and their episode states, the episode, choosing,
// and the temporal-difference step, written once over the rooms a step runs with (Rooms).
// Over 650 lines for a reason: the step's two forms (one pass, staged) and choosing read the
// same private tables and states; split across headers, that state would have to be public.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "rewardc/agent_config.hpp"
#include "rewardc/arbiter.hpp"
#include "rewardc/exploration.hpp"
#include "rewardc/learner.hpp"
#include "rewardc/modular/replay_log.hpp"
#include "rewardc/module_set.hpp"
#include "rewardc/observation_layout.hpp"
#include "rewardc/q_table.hpp"
#include "rewardc/rng.hpp"

namespace rewardc {

// Where module k (in group order, members in order) lives.
struct ModuleRef {
  std::int32_t group = 0;
  std::int64_t member = 0;
  std::int32_t achievement_slot = -1;
};

// Compile-time facts the agent specializes on when the module set offers them (StaticModules
// does, the compiler's interpreting module set does not): the action count, and the whole
// shape (groups, family sizes, states, achievement slots) as constant expressions.
template <class M>
concept FixedActionCount = requires {
  std::integral_constant<std::int32_t, M::action_count()>{};
};

template <class M>
concept FixedShape = FixedActionCount<M> && requires {
  std::integral_constant<std::int32_t, M::group_count()>{};
  std::integral_constant<std::int64_t, M::family_size(0)>{};
  std::integral_constant<std::uint64_t, M::states(0)>{};
  std::integral_constant<std::int32_t, M::achievement_slot(0, 0)>{};
};

// Relabel slots as constant expressions too (StaticModules offers them), so that relabelled
// learning folds away for the modules that relabel nothing.
template <class M>
concept FixedRelabelSlots = FixedShape<M> && HasRelabelSlots<M> && requires {
  std::integral_constant<std::int32_t, M::relabel_slot(0, 0)>{};
};

// Which achievements pay once, as constant expressions too (StaticModules offers them), so that
// an agent without any has the payment it had before they existed.
template <class M>
concept FixedPayOnce = FixedShape<M> && HasPayOnceAchievements<M> && requires {
  std::integral_constant<bool, M::achievement_pays_once(0)>{};
};

// The agent's parts. ModularAgent (modular_agent.hpp) is their facade; nothing else names them.
namespace modular {

// Module k's episode state. bool, not std::uint8_t: a store through an unsigned char may
// alias anything and would make the compiler reload the tables' pointers after it.
struct ModuleState {
  std::uint64_t state = 0;       // its state now
  std::uint64_t next_state = 0;  // s', between the two passes of a staged step
  std::int32_t achievement_slot = -1;
  bool done = false;         // achieved in this episode: neither learns nor votes
  bool active = false;       // votes and learns in the current state
  bool next_active = false;  // the same in s', between the two passes
};

// One group's table for one step: the rows of member i are contiguous from i * states, as
// QTable lays them out (QTable::row), with the sizes constants when the shape is fixed.
template <class States, class Actions>
struct GroupTable {
  float* q;
  std::uint32_t* visits;
  States states;
  Actions actions;

  std::size_t offset(std::int64_t i, std::uint64_t s) const {
    return std::size_t((std::uint64_t(i) * std::uint64_t(states) + s) * std::uint64_t(actions));
  }
  float* row(std::int64_t i, std::uint64_t s) const { return q + offset(i, s); }
  std::uint32_t* visit_row(std::int64_t i, std::uint64_t s) const { return visits + offset(i, s); }
};

// What a step runs besides the core, each a room or its empty stand-in:
//   voters    who votes and who else learns: the base modules alone (BaseVoters) or with the
//             merged modules (merged_modules.hpp). Interface: kBaseOnly, kMerging,
//             for_each_voter, for_each_greedy_voter, voter_bound, scale, superseded (who
//             votes), look_ahead, learn, advance, decided, mark (what else learns).
//   judge     who judges each choice and transition: NoJudge, or the arbitration statistics
//             (arbitration.hpp). Interface: note_transition, note_decision.
//   relabel   who learns more from a transition: NoRelabelling or Relabelling
//             (relabelling.hpp). Interface: kRelabels, learn.
//   payments  what the objective pays besides the module rewards (objective_payments.hpp).
//             Interface: spec_reward, group_share, constant_share.
template <class VotersT, class JudgeT, class RelabelT, class PaymentsT>
struct Rooms {
  using Voters = VotersT;
  using Relabel = RelabelT;
  VotersT& voters;
  JudgeT& judge;
  RelabelT& relabel;
  const PaymentsT& payments;
};
template <class V, class J, class R, class P>
Rooms(V&, J&, R&, const P&) -> Rooms<V, J, R, P>;

// The hot path. A step dispatches once on the learner and the arbiter (ModularAgent), to code
// in which both are constants; with a FixedShape module set the groups are unrolled, so a
// family's index, reward, achievement slot, table size and the action count fold into the
// loop. Q-learning and the mean over base voters take one pass over the modules (one_pass):
// each module's update needs only its own next row, and the arbiter's scores for the next
// choice are summed in the same pass (each module owns its rows, so a row read after that
// module's update is the one a later pass would read). Sarsa and global greedy need the
// arbiter's choice in s' before any update, and merged voters need s' resolved before theirs:
// two passes (staged).
template <ModuleSet Modules>
class Core {
 public:
  static constexpr bool kFixedShape = FixedShape<Modules>;
  // Whether module rewards read the observation before the transition, which the core then
  // keeps (`previous`).
  static constexpr bool kTransitionRewards = HasTransitionRewards<Modules>;
  static constexpr std::int32_t kFixedActions = [] {
    if constexpr (FixedActionCount<Modules>) {
      return std::int32_t(Modules::action_count());
    } else {
      return std::int32_t{0};
    }
  }();
  // The arbiter's running scores: a local array (registers) when the action count is a
  // constant, else the preallocated scores.
  using Scores = std::conditional_t<(kFixedActions > 0),
                                    std::array<double, std::size_t(std::max(kFixedActions, 1))>,
                                    std::span<double>>;
  using Table = GroupTable<std::uint64_t, std::int32_t>;

  Core(Modules modules_in, const ObservationLayout& environment_layout, AgentConfig config_in)
      : modules(std::move(modules_in)), config(config_in), rng(config_in.seed, config_in.stream) {
    config.validate();
    layout = modules.layout();
    if (auto why = layout_mismatch(layout, environment_layout)) {
      throw std::invalid_argument("the environment does not match the agent's spec: " + *why);
    }
    slot_count = layout.size();
    action_count = std::int32_t(modules.action_count());
    if (action_count <= 0) {
      throw std::invalid_argument("a modular agent needs at least one action");
    }
    const std::int32_t groups = std::int32_t(modules.group_count());
    if (groups <= 0) {
      throw std::invalid_argument("a modular agent needs at least one module");
    }
    tables.reserve(std::size_t(groups));
    for (std::int32_t g = 0; g < groups; ++g) {
      const std::int64_t members = std::int64_t(modules.family_size(g));
      tables.emplace_back(members, std::uint64_t(modules.states(g)), action_count,
                          config.initial_q);
      group_members.push_back(members);
      for (std::int64_t i = 0; i < members; ++i) {
        const std::int32_t slot = std::int32_t(modules.achievement_slot(g, i));
        if (slot >= 0) {
          const auto s = std::size_t(slot);
          if (s >= layout.size() || layout[s].values != 2 || layout[s].lowest != 0) {
            throw std::invalid_argument("module " + std::to_string(refs.size()) +
                                        ": achievement slot " + std::to_string(slot) +
                                        " is not a bool slot of the layout");
          }
        }
        refs.push_back({g, i, slot});
        states.push_back({0, 0, slot, false, false, false});
      }
    }
    scores.assign(std::size_t(action_count), 0.0);
    if constexpr (kTransitionRewards) {
      keeps_previous = true;
      if constexpr (SaysWhetherItReadsPrevious<Modules>) {
        keeps_previous = bool(modules.reads_previous());
      }
      // Left empty where nothing reads it: module rewards then read an empty observation.
      if (keeps_previous) {
        previous.assign(slot_count, 0);
      }
    }
    if constexpr (HasPayOnceAchievements<Modules>) {
      for (std::int32_t g = 0; g < groups; ++g) {
        group_pays_once.push_back(modules.achievement_pays_once(g) ? 1 : 0);
      }
    }
    if (config.replay > 0) {
      // A step makes at most one update per module and per relabelled value (at most 64): the
      // log is emptied, replayed, before a step that might not fit.
      replay_log =
          ReplayLog(std::size_t(config.replay_capacity), refs.size() * (config.relabel ? 64 : 1));
      records = true;
    }
  }

  // ---- Reaching a module: constants where the shape is fixed -------------------------

  // f(g, first) for each group g, first its first module's k. With a fixed shape g is a
  // std::integral_constant, so everything the module set says about g is a constant.
  template <class F>
  void for_each_group(F&& f) {
    if constexpr (kFixedShape) {
      [&]<std::size_t... G>(std::index_sequence<G...>) {
        std::size_t first = 0;
        ((f(std::integral_constant<std::int32_t, std::int32_t(G)>{}, first),
          first += std::size_t(Modules::family_size(std::int32_t(G)))),
         ...);
      }
      (std::make_index_sequence<std::size_t(Modules::group_count())>{});
    } else {
      std::size_t first = 0;
      for (std::size_t g = 0; g < group_members.size(); ++g) {
        f(std::int32_t(g), first);
        first += std::size_t(group_members[g]);
      }
    }
  }

  template <class F>
  std::int32_t with_arbiter(F&& f) {
    switch (config.arbiter) {
      case ArbiterKind::nearest_neighbor:
        return f.template operator()<ArbiterKind::nearest_neighbor>();
      case ArbiterKind::greatest_mass:
        return f.template operator()<ArbiterKind::greatest_mass>();
      default:
        return f.template operator()<ArbiterKind::min_worst_loss>();
    }
  }

  auto actions() const {
    if constexpr (kFixedActions > 0) {
      return std::integral_constant<std::int32_t, kFixedActions>{};
    } else {
      return action_count;
    }
  }
  std::int64_t members_of(auto g) const {
    if constexpr (kFixedShape) {
      return std::integral_constant<std::int64_t, Modules::family_size(decltype(g)::value)>{};
    } else {
      return group_members[std::size_t(g)];
    }
  }
  auto table_of(auto g) {
    QTable& t = tables[std::size_t(g)];
    if constexpr (kFixedShape) {
      using States = std::integral_constant<std::uint64_t, Modules::states(decltype(g)::value)>;
      return GroupTable<States, decltype(actions())>{t.values().data(), t.visit_counts().data(),
                                                     States{}, actions()};
    } else {
      return Table{t.values().data(), t.visit_counts().data(), t.states(), action_count};
    }
  }

  // The part of group g's members' indices they share (HasSharedIndex), or 0.
  std::uint64_t shared_index_of([[maybe_unused]] auto g, [[maybe_unused]] Observation obs) {
    if constexpr (HasSharedIndex<Modules>) {
      return std::uint64_t(modules.shared_index(g, obs));
    } else {
      return 0;
    }
  }
  // Member i's index from its group's shared part (shared_index_of's, on the same obs).
  std::uint64_t index_of(auto g, std::int64_t i, Observation obs,
                         [[maybe_unused]] std::uint64_t shared) {
    if constexpr (HasSharedIndex<Modules>) {
      const auto s = std::uint64_t(modules.member_index(g, i, obs, shared));
      assert(s < tables[std::size_t(g)].states() && "a module's index is below its states");
      return s;
    } else {
      return index_of(g, i, obs);
    }
  }
  std::uint64_t index_of(auto g, std::int64_t i, Observation obs) {
    const auto s = std::uint64_t(modules.index(g, i, obs));
    if constexpr (kFixedShape) {
      assert(s < Modules::states(g) && "a module's index is below its states");
    } else {
      assert(s < tables[std::size_t(g)].states() && "a module's index is below its states");
    }
    return s;
  }
  static bool achieved([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                       const ModuleState& m, Observation obs) {
    std::int32_t slot = m.achievement_slot;
    if constexpr (kFixedShape) {
      slot = Modules::achievement_slot(decltype(g)::value, i);
    }
    return slot >= 0 && obs[std::size_t(slot)] != 0;
  }
  bool is_active([[maybe_unused]] auto g, [[maybe_unused]] std::int64_t i,
                 [[maybe_unused]] Observation obs) {
    if constexpr (HasActiveModules<Modules>) {
      return bool(modules.active(g, i, obs));
    } else {
      return true;
    }
  }
  // Whether group g's achievement pays once (HasPayOnceAchievements); a constant where the
  // module set says so in constant expressions and g is one.
  bool pays_once([[maybe_unused]] auto g) const {
    if constexpr (!HasPayOnceAchievements<Modules>) {
      return false;
    } else if constexpr (FixedPayOnce<Modules> && requires { decltype(g)::value; }) {
      return Modules::achievement_pays_once(decltype(g)::value);
    } else {
      return group_pays_once[std::size_t(g)] != 0;
    }
  }
  // Member i's reward for the transition from `previous` by a to next; previous is empty where
  // no module reads it (keeps_previous false). Passed as the vector, which converts to an
  // Observation: an Observation made here is two words the compiler computes on every update,
  // before the module set's branch to the one path that reads them (the interpreter's cold one,
  // on a spec without prev); made as `keeps_previous ? Observation(previous) : next` it was 7
  // of the 149 instructions of a grid world module's update in the dynamic agent. A module set
  // may take it as a template and convert it where it reads it.
  [[gnu::always_inline]] inline double module_reward(auto g, std::int64_t i, Observation next,
                                                     std::int32_t a) {
    if constexpr (kTransitionRewards) {
      return double(modules.transition_reward(g, i, previous, next, a));
    } else {
      return double(modules.reward(g, i, next, a));
    }
  }
  // What group g's members are paid of the constant terms on an update, as a function of
  // whether it ends their part: payments.constant_share(g, ends). Read once a group where g is
  // a run-time index (an interpreter's module set): asked on every update there, payer_ was
  // reloaded after each visit count's store (an unsigned int, which may alias it) and compared
  // twice. With a fixed shape g is a constant and the question one comparison, and reading the
  // share once made the generated grid world agent's step slower (7.0 ms against 6.7, with fewer
  // instructions): there it stays on every update.
  template <class Payments>
  static auto share_of(const Payments& payments, auto g) {
    if constexpr (requires { decltype(g)::value; }) {
      return [&payments](bool ends) {
        return payments.constant_share(std::int32_t(decltype(g)::value), ends);
      };
    } else {
      return payments.group_share(std::int32_t(g));
    }
  }
  // Module k's states and its row at state s, by module number (the rooms that pair modules).
  std::uint64_t states_of(std::size_t k) const {
    return tables[std::size_t(refs[k].group)].states();
  }
  const float* base_row(std::size_t k, std::uint64_t state) const {
    return tables[std::size_t(refs[k].group)].row(refs[k].member, state);
  }

  Scores fresh_scores() {
    if constexpr (kFixedActions > 0) {
      return Scores{};
    } else {
      return Scores(scores);
    }
  }
  static auto span(Scores& s) {
    if constexpr (kFixedActions > 0) {
      return std::span<double, std::size_t(kFixedActions)>(s);
    } else {
      return s;
    }
  }
  static auto const_span(Scores& s) {
    if constexpr (kFixedActions > 0) {
      return std::span<const double, std::size_t(kFixedActions)>(s);
    } else {
      return std::span<const double>(s);
    }
  }
  void check_size(Observation obs) const {
    if (obs.size() != slot_count) [[unlikely]] {
      size_mismatch(obs.size());
    }
  }

  // ---- The episode and choosing -----------------------------------------------------

  // Who learns at an episode's first observation, which the first transition then leaves.
  void begin_states(Observation obs) {
    if constexpr (kTransitionRewards) {
      if (keeps_previous) {
        std::copy(obs.begin(), obs.end(), previous.begin());
      }
    }
    for_each_group([&](auto g, std::size_t first) {
      const std::int64_t members = members_of(g);
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = states[first + std::size_t(i)];
        m.state = index_of(g, i, obs);
        m.done = achieved(g, i, m, obs);
        m.active = !m.done && is_active(g, i, obs);
      }
    });
    in_episode = true;
  }
  // The episode's end: with replay, its updates made again (replay_episode).
  std::int32_t end_episode() {
    in_episode = false;
    action = -1;
    if (!replay_log.empty()) [[unlikely]] {
      replay_episode();
    }
    return -1;
  }

  // The core's share of an episode's state (ModularAgent::EpisodeContext): what a step reads
  // and writes of one episode, as opposed to the tables, the step count and the RNG, which all
  // episodes share.
  struct Episode {
    std::vector<ModuleState> states;
    std::vector<std::int32_t> previous;
    ReplayLog replay_log;
    std::int32_t action = -1;
    bool in_episode = false;
  };
  // A context not in an episode, sized like this core's so that swapping it in allocates
  // nothing. The achievement slots are copied: achieved() reads them from the states.
  Episode fresh_episode() const {
    Episode e{states, previous, replay_log.fresh(), -1, false};
    for (ModuleState& m : e.states) {
      m = ModuleState{0, 0, m.achievement_slot, false, false, false};
    }
    std::fill(e.previous.begin(), e.previous.end(), 0);
    return e;
  }
  // Exchanges the episode in the core with e's: vectors swap their buffers, nothing is copied.
  void swap_episode(Episode& e) noexcept {
    states.swap(e.states);
    previous.swap(e.previous);
    if (records) {  // without replay every log is empty
      replay_log.swap(e.replay_log);
    }
    std::swap(action, e.action);
    std::swap(in_episode, e.in_episode);
  }

  // ---- Replay (AgentConfig::replay) ---------------------------------------------------

  // The episode's updates so far learned again, config.replay times (ReplayLog::replay). Each
  // target is computed anew from the tables as they are, with the update's own reward and end.
  // Draws nothing, counts no step. Out of line: once an episode, and only with replay.
  [[gnu::noinline]] void replay_episode() {
    const LearnerConfig& learner = config.learner;
    replay_log.replay(config.replay, [&](const ReplayEntry& e) {
      QTable& table = tables[std::size_t(e.group)];
      const float* values = table.values().data();
      double target = e.reward;
      if (e.next_row >= 0) {
        target +=
            learner.gamma * bootstrap_value(learner.kind, values + e.next_row, action_count, 0);
      }
      td_update(learner, table.values()[e.at], table.visit_counts()[e.at], target);
    });
  }

  // Starts the arbiter's scores and adds the rows of who votes in s (or s'); whether any did.
  template <ArbiterKind Arbiter, class Voters>
  bool votes(Voters& voters, Scores& s, bool in_next_state) {
    scores_begin<Arbiter>(s);
    bool any = false;
    voters.for_each_voter(*this, in_next_state, [&](const float* row, std::uint32_t) {
      any = true;
      scores_add<Arbiter>(s, row);
    });
    return any;
  }
  // The exploring choice among the voters in the current state.
  template <ArbiterKind Arbiter, class Voters>
  std::int32_t choose(Voters& voters) {
    Scores s = fresh_scores();
    if (!votes<Arbiter>(voters, s, false)) {
      scores_none(s);
    }
    voters.decided(false);
    return explore(config.exploration, span(s), steps, rng);
  }
  // The arbiter's greedy choice in obs, which need not be the episode's.
  template <class Voters>
  std::int32_t greedy(Voters& voters, Observation obs, Rng& tie_breaker) {
    return with_arbiter([&]<ArbiterKind Arbiter>() {
      Scores s = fresh_scores();
      scores_begin<Arbiter>(s);
      bool any = false;
      voters.for_each_greedy_voter(*this, obs, [&](const float* row, std::uint32_t) {
        any = true;
        scores_add<Arbiter>(s, row);
      });
      if (!any) {
        scores_none(s);
      }
      return argmax_random_tie(const_span(s), tie_breaker);
    });
  }

  // ---- The step, once the environment's promises are checked and the step is counted --

  // The step's end, once every room has read the transition: next is the next one's start.
  // Not in td_step: the copy made each of td_step's instantiations too large for the compiler
  // to inline into the step's dispatch (max-inline-insns-single), a call more on every step.
  void end_step([[maybe_unused]] Observation next) {
    if constexpr (kTransitionRewards) {
      if (keeps_previous) {
        std::copy(next.begin(), next.end(), previous.begin());
      }
    }
  }

  template <LearnerKind Kind, ArbiterKind Arbiter, class R>
  [[gnu::always_inline]] inline std::int32_t td_step(Observation next, bool terminated, R rooms) {
    if constexpr ((Kind == LearnerKind::q_learning || Kind == LearnerKind::mean) &&
                  R::Voters::kBaseOnly) {
      // Relabelled, always inline: since the copy of the observation left td_step for the
      // step's end, the compiler no longer inlined this step into the generated relabelled
      // agent's (max-inline-insns-auto), 9% more instructions in its benchmark. Elsewhere its
      // choice: forced everywhere, it lengthened the dynamic agent's step by 1%.
      if constexpr (R::Relabel::kRelabels) {
        return one_pass_inline<Kind, Arbiter>(next, terminated, rooms);
      } else {
        return one_pass<Kind, Arbiter>(next, terminated, rooms);
      }
    } else {
      static_assert(!R::Relabel::kRelabels, "relabelling learns in the one-pass step only");
      return staged<Kind, Arbiter>(next, terminated, rooms);
    }
  }

  // The learners whose bootstrap does not depend on the next action (Q-learning, the mean),
  // over base voters: one pass updates every module (and what the relabel room adds to it)
  // and sums the votes in s' from the rows as they are read.
  template <LearnerKind Kind, ArbiterKind Arbiter, class R>
  std::int32_t one_pass(Observation next, bool terminated, R rooms) {
    return one_pass_inline<Kind, Arbiter>(next, terminated, rooms);
  }
  // The same, inlined wherever it is called.
  template <LearnerKind Kind, ArbiterKind Arbiter, class R>
  [[gnu::always_inline]] inline std::int32_t one_pass_inline(Observation next, bool terminated,
                                                             R rooms) {
    rooms.judge.note_transition(*this, rooms.voters, next);
    // Copies, so that the compiler keeps them in registers across the table stores.
    const LearnerConfig learner = config.learner;
    const std::int32_t taken = action;
    Scores s = fresh_scores();
    scores_begin<Arbiter>(s);
    bool any = false;
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      const auto share = share_of(rooms.payments, g);
      const std::uint64_t shared = shared_index_of(g, next);
      ModuleState* state = states.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        const std::uint64_t next_state = index_of(g, i, next, shared);
        const bool ends = achieved(g, i, m, next);
        const bool next_active = !m.done && !ends && is_active(g, i, next);
        const float* next_row = table.row(i, next_state);
        if (m.active) {
          learn<Kind>(learner, rooms.payments, share, g, i, table, m.state, next, taken,
                      terminated || ends, ends, next_row, 0);
          rooms.relabel.template learn<Kind>(*this, rooms.payments, share, g, i,
                                             first + std::size_t(i), table, m.state, next_state,
                                             taken, terminated || ends, ends);
          m.done = m.done || ends;
        }
        m.state = next_state;
        m.active = next_active;
        if (next_active) {
          any = true;
          scores_add<Arbiter>(s, next_row);
        }
      }
    });
    if (terminated) {
      return end_episode();
    }
    if (!any) {
      scores_none(s);
    }
    action = explore(config.exploration, span(s), steps, rng);
    rooms.judge.note_decision(*this, rooms.voters, action, false);
    return action;
  }

  // Every learner over any voters: s' and who learns there first, then (Sarsa, global greedy)
  // the arbiter's choice in s' before any update, then the voters' own updates (merged
  // modules bootstrap on their constituents' rows as they were), then the base modules', then
  // (all but Sarsa) the exploring choice from the updated rows. Base voters sum the votes
  // inside the module passes; the order of the additions is the same either way.
  template <LearnerKind Kind, ArbiterKind Arbiter, class R>
  std::int32_t staged(Observation next, bool terminated, R rooms) {
    constexpr bool kChoosesAhead = Kind == LearnerKind::sarsa || Kind == LearnerKind::global_greedy;
    constexpr bool kVotesAhead = R::Voters::kBaseOnly && kChoosesAhead;
    constexpr bool kVotesAfter = R::Voters::kBaseOnly && Kind == LearnerKind::global_greedy;
    rooms.judge.note_transition(*this, rooms.voters, next);
    const LearnerConfig learner = config.learner;
    const std::int32_t taken = action;
    Scores s = fresh_scores();
    bool any = false;
    if constexpr (kVotesAhead) {
      scores_begin<Arbiter>(s);
    }
    for_each_group([&](auto g, std::size_t first) {
      [[maybe_unused]] const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      ModuleState* state = states.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        m.next_state = index_of(g, i, next);
        m.next_active = !m.done && !achieved(g, i, m, next) && is_active(g, i, next);
        if constexpr (kVotesAhead) {
          if (m.next_active) {
            any = true;
            scores_add<Arbiter>(s, table.row(i, m.next_state));
          }
        }
      }
    });
    rooms.voters.look_ahead(*this, terminated);
    std::int32_t bootstrap_action = 0;
    std::int32_t next_action = -1;
    if constexpr (kChoosesAhead) {
      if (!terminated) {
        if constexpr (!kVotesAhead) {
          any = votes<Arbiter>(rooms.voters, s, true);
        }
        if (!any) {
          scores_none(s);
        }
        if constexpr (Kind == LearnerKind::sarsa) {
          next_action = explore(config.exploration, span(s), steps, rng);
          bootstrap_action = next_action;
          rooms.voters.decided(true);
          // Judged on the rows it was chosen from, before the updates change any of them.
          rooms.judge.note_decision(*this, rooms.voters, next_action, true);
        } else {
          bootstrap_action = argmax_random_tie(const_span(s), rng);
        }
      }
    }
    rooms.voters.template learn<Kind, Arbiter>(*this, rooms.payments, next, taken, terminated,
                                               bootstrap_action);
    if constexpr (kVotesAfter) {
      scores_begin<Arbiter>(s);
      any = false;
    }
    for_each_group([&](auto g, std::size_t first) {
      const auto table = table_of(g);
      const std::int64_t members = members_of(g);
      const auto share = share_of(rooms.payments, g);
      ModuleState* state = states.data() + first;
      for (std::int64_t i = 0; i < members; ++i) {
        ModuleState& m = state[i];
        if (m.active) {
          const bool ends = achieved(g, i, m, next);
          learn<Kind>(learner, rooms.payments, share, g, i, table, m.state, next, taken,
                      terminated || ends, ends, table.row(i, m.next_state), bootstrap_action);
          m.done = m.done || ends;
        }
        m.state = m.next_state;
        m.active = m.next_active;
        if constexpr (kVotesAfter) {
          if (m.active) {
            any = true;
            scores_add<Arbiter>(s, table.row(i, m.state));
          }
        }
      }
    });
    rooms.voters.advance();
    if (terminated) {
      return end_episode();
    }
    if constexpr (Kind != LearnerKind::sarsa) {
      if constexpr (!kVotesAfter) {
        any = votes<Arbiter>(rooms.voters, s, false);
      }
      if (!any) {
        scores_none(s);
      }
      next_action = explore(config.exploration, span(s), steps, rng);
      rooms.voters.decided(false);
      rooms.judge.note_decision(*this, rooms.voters, next_action, false);
    }
    action = next_action;
    return action;
  }

  // The core's data, open to the rooms (its parts) and kept from everyone else by the facade.
  Modules modules;
  AgentConfig config;
  ObservationLayout layout;
  std::size_t slot_count = 0;
  std::int32_t action_count = 0;
  std::vector<QTable> tables;
  std::vector<std::int64_t> group_members;
  std::vector<ModuleRef> refs;
  // Per module k, preallocated so that a step allocates nothing.
  std::vector<ModuleState> states;
  std::vector<double> scores;
  // With transition rewards only: the observation the current transition leaves, one value
  // per slot, allocated once and overwritten at each step's end (relabelling changes its static
  // slot while it learns, and restores it); empty where no module reads it.
  std::vector<std::int32_t> previous;
  bool keeps_previous = false;  // transition rewards that read it (reads_previous())
  // With replay only: the episode's updates so far.
  ReplayLog replay_log;
  bool records = false;  // replay is on: learn keeps each update
  // With HasPayOnceAchievements only: per group, whether its achievement pays once.
  std::vector<std::uint8_t> group_pays_once;
  Rng rng;
  std::uint64_t steps = 0;  // transitions observed so far: the t of the exploration schedule
  std::int32_t action = -1;
  bool in_episode = false;

  // Member i of group g learns the transition from `state` by `taken`: the spec's reward read on
  // the transition to next (from `previous`), what the objective adds (`share`, the group's
  // share of the constant terms, share_of(payments, g)), and the bootstrap on next_row unless
  // `terminal`.
  // With replay on (records), the update is also kept for the episode's replay: a branch the
  // agent without replay always predicts, where a template parameter cost every agent type a
  // second copy of its one-pass steps (13% of the runtime tests' compile time).
  template <LearnerKind Kind, class Payments>
  [[gnu::always_inline]] inline void learn(const LearnerConfig& learner, const Payments& payments,
                                           const auto& share, auto g, std::int64_t i,
                                           const auto& table, std::uint64_t state, Observation next,
                                           std::int32_t taken, bool terminal, bool ends,
                                           const float* next_row, std::int32_t bootstrap_action) {
    double reward = module_reward(g, i, next, taken);
    // Whether the achievement pays once is asked inside the branch on ends: as the argument
    // `ends && !pays_once(g)` the compiler materialized it on every update.
    if (ends) [[unlikely]] {
      reward = payments.spec_reward(learner, reward, !pays_once(g));
    }
    reward += share(terminal);
    const double target =
        td_target<Kind>(learner, reward, terminal, next_row, table.actions, bootstrap_action);
    const std::size_t at = table.offset(i, state) + std::size_t(taken);
    td_update(learner, table.q[at], table.visits[at], target);
    if (records) [[unlikely]] {
      replay_log.keep(ReplayEntry{at,
                                  terminal ? std::int64_t(-1) : std::int64_t(next_row - table.q),
                                  reward, std::int32_t(g)});
    }
  }

 private:
  // Out of line and cold: the message's string building stays out of the hot path.
  [[noreturn, gnu::noinline, gnu::cold]] void size_mismatch(std::size_t slots) const {
    throw std::invalid_argument("an observation of " + std::to_string(slots) +
                                " slots; the agent's layout has " + std::to_string(layout.size()));
  }
};

}  // namespace modular
}  // namespace rewardc
