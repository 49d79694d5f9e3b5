// Training speed on the grid world (N = 10, SIZE = 20), the agents' speed goals: the
// dynamic agent, a hand-instantiated ModularAgent, the agent `rewardc compile` generates from
// examples/gridworld_latched.rwd and a hand-written reference loop, side by side in one run; and
// what the arbitration statistics cost when on, there and on SID; and the reproduction's Hybrid
// Reward Architecture configuration on the fruit world, generated and dynamic.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <rewardc/agent_config.hpp>
#include <rewardc/environment.hpp>
#include <rewardc/fruit.hpp>
#include <rewardc/gridworld.hpp>
#include <rewardc/modular_agent.hpp>
#include <rewardc/module_set.hpp>
#include <rewardc/rng.hpp>
#include <rewardc/sid.hpp>

#include "analyzer/dynamic/dynamic_modules.hpp"
#include "bench/spec_analysis.hpp"
#include "bench_fruit_agent.hpp"  // generated at build time, as the next
#include "bench_fruit_relabel_agent.hpp"
#include "bench_grid_agent.hpp"  // generated at build time (rewardc_add_agent in CMakeLists.txt)

namespace {

using namespace rewardc;

constexpr std::int32_t kSize = 20;
constexpr std::int32_t kGoals = 10;
constexpr std::int32_t kActions = 4;
constexpr std::uint64_t kGoalStates = std::uint64_t(kSize) * kSize * 2;
// Every iteration is this many environment steps, and every benchmark this many iterations
// of a fresh agent: the four then walk the same trajectory and do the same updates (they
// learn alike, see check_same_learning), so a step costs each the same work. With a free
// iteration count a faster variant would train further, into episodes of a different mix.
constexpr std::uint64_t kStepsPerIteration = 100'000;
constexpr std::int64_t kIterations = 20;
constexpr std::uint64_t kEnvironmentSeed = 1000;  // episode e is reset(kEnvironmentSeed + e)

// The one configuration all four train with; `measured`: with the arbitration statistics on,
// counting from the first step.
// `merging`: merging on too, after no warm-up, with thresholds no step passes, so that every
// step is judged and none marks a state: the cost of --merge auto before its first merge.
AgentConfig training_config(bool measured = false, bool merging = false) {
  AgentConfig config;
  config.arbiter = ArbiterKind::nearest_neighbor;
  config.learner.kind = LearnerKind::q_learning;
  config.learner.step_size = StepSizeKind::constant;
  config.learner.alpha = 0.1;
  config.learner.gamma = 0.9;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(0.1));
  config.seed = 42;
  config.stream = 0;
  config.initial_q = 0.0f;
  config.arbitration.enabled = measured || merging;
  config.arbitration.warmup = 0;
  if (merging) {
    config.merge.enabled = true;
    config.arbitration.loss_threshold = 1.0;
    config.arbitration.surprise_threshold = 1.0;
  }
  return config;
}

GridWorldConfig world_config() {
  GridWorldConfig config;
  config.size = kSize;
  config.goals = kGoals;
  config.step_cap = 1000;
  return config;
}

// What `rewardc compile` would emit for examples/gridworld_latched.rwd, written by hand: the family
// `visited[i] / N` over x, y, visited[i]. The index is DynamicModules' convention, a mixed
// radix over the sensors in slot order, the first most significant.
struct Goal {
  static constexpr std::uint64_t states = kGoalStates;
  static constexpr std::int64_t family_size = kGoals;
  static constexpr bool achievement = true;
  static constexpr std::int32_t achievement_slot(std::int64_t i) { return std::int32_t(2 + i); }
  static std::uint64_t index(Observation obs, std::int64_t i) {
    return (std::uint64_t(obs[0] - 0) * kSize + std::uint64_t(obs[1] - 0)) * 2 +
           std::uint64_t(obs[std::size_t(2 + i)]);
  }
  static double reward(Observation obs, std::int32_t, std::int64_t i) {
    return double(obs[std::size_t(2 + i)]) / double(kGoals);
  }
  static constexpr RewardRange reward_range(std::int64_t) { return {0.0, 1.0 / double(kGoals)}; }
};
struct Task {
  static constexpr std::int32_t action_count = kActions;
  static ObservationLayout layout() {
    ObservationLayout layout{range_slot("x", 0, kSize - 1), range_slot("y", 0, kSize - 1)};
    for (std::int32_t i = 0; i < kGoals; ++i) {
      layout.push_back(bool_slot(element_name("visited", i)));
    }
    return layout;
  }
};
using HandModules = StaticModules<Task, Goal>;
static_assert(ModuleSet<HandModules>);

// The practical limit: the same task with nothing generic left. One plain table per module,
// the counts and constants known, and the agent's arithmetic and Rng draws in the agent's
// order (Q-learning with a constant step, nearest neighbor over the modules not yet
// achieved, epsilon-greedy with random ties), so that it learns bit for bit like the
// agents, which the program checks before it measures.
class ReferenceAgent {
 public:
  explicit ReferenceAgent(const AgentConfig& config)
      : alpha_(config.learner.alpha),
        gamma_(config.learner.gamma),
        epsilon_(config.exploration.parameter.start),
        rng_(config.seed, config.stream) {
    for (std::size_t k = 0; k < kGoals; ++k) {
      q_[k].assign(kGoalStates * kActions, config.initial_q);
      visits_[k].assign(kGoalStates * kActions, 0);
    }
  }

  std::int32_t begin_episode(Observation obs) {
    const std::uint64_t base = cell_index(obs);
    for (std::size_t k = 0; k < kGoals; ++k) {
      state_[k] = base + std::uint64_t(obs[2 + k]);
      done_[k] = obs[2 + k] != 0;
    }
    action_ = choose();
    return action_;
  }

  std::int32_t observe(Observation next, bool terminated) {
    ++steps_;
    const std::uint64_t base = cell_index(next);
    for (std::size_t k = 0; k < kGoals; ++k) {
      // An achieved module neither learns nor votes; "active" is exactly "not done" here.
      if (done_[k]) {
        continue;
      }
      const bool ends = next[2 + k] != 0;
      const std::uint64_t next_state = base + std::uint64_t(next[2 + k]);
      const double reward = double(next[2 + k]) / double(kGoals);
      // An achievement is worth what its latched reward pays from then on: r / (1 - gamma).
      double target = ends ? reward / (1.0 - gamma_) : reward;
      if (!(terminated || ends)) {
        const float* next_row = &q_[k][next_state * kActions];
        target += gamma_ * double(*std::max_element(next_row, next_row + kActions));
      }
      const std::size_t at = state_[k] * kActions + std::size_t(action_);
      if (visits_[k][at] != std::numeric_limits<std::uint32_t>::max()) {
        ++visits_[k][at];
      }
      const double old = double(q_[k][at]);
      q_[k][at] = float(old + alpha_ * (target - old));
      state_[k] = next_state;
      done_[k] = ends;
    }
    if (terminated) {
      action_ = -1;
      return -1;
    }
    action_ = choose();
    return action_;
  }

  const std::vector<float>& table(std::size_t k) const { return q_[k]; }
  const std::vector<std::uint32_t>& visits(std::size_t k) const { return visits_[k]; }
  const Rng& rng() const { return rng_; }
  std::uint64_t steps() const { return steps_; }

 private:
  static std::uint64_t cell_index(Observation obs) {
    return (std::uint64_t(obs[0]) * kSize + std::uint64_t(obs[1])) * 2;
  }

  std::int32_t choose() {
    std::array<double, kActions> scores;
    scores.fill(-std::numeric_limits<double>::infinity());
    bool any = false;
    for (std::size_t k = 0; k < kGoals; ++k) {
      if (!done_[k]) {
        any = true;
        const float* row = &q_[k][state_[k] * kActions];
        for (std::size_t a = 0; a < kActions; ++a) {
          scores[a] = std::max(scores[a], double(row[a]));
        }
      }
    }
    if (!any) {
      scores.fill(0.0);
    }
    // One uniform draw always, then a uniform action or the best with a random tie-break.
    if (rng_.uniform() < epsilon_) {
      return std::int32_t(rng_.below(kActions));
    }
    double best = scores[0];
    std::uint64_t ties = 1;
    for (std::size_t a = 1; a < kActions; ++a) {
      if (scores[a] > best) {
        best = scores[a];
        ties = 1;
      } else if (scores[a] == best) {
        ++ties;
      }
    }
    std::uint64_t pick = ties == 1 ? 0 : rng_.below(ties);
    for (std::size_t a = 0; a < kActions; ++a) {
      if (scores[a] == best && pick-- == 0) {
        return std::int32_t(a);
      }
    }
    return 0;
  }

  double alpha_, gamma_, epsilon_;
  std::array<std::vector<float>, kGoals> q_;
  std::array<std::vector<std::uint32_t>, kGoals> visits_;
  std::array<std::uint64_t, kGoals> state_{};
  std::array<bool, kGoals> done_{};
  Rng rng_;
  std::uint64_t steps_ = 0;
  std::int32_t action_ = -1;
};

// The experiment loop every variant runs: step, observe, and on the end of an episode
// (terminated, or truncated at the step cap) reset with the next seed and begin again.
template <class Agent, class World = GridWorld>
class Trainer {
 public:
  Trainer(Agent& agent, World& world) : agent_(agent), world_(world) { start(); }

  void run(std::uint64_t steps) {
    for (std::uint64_t n = 0; n < steps; ++n) {
      const StepResult result = world_.step(action_);
      const std::int32_t next = agent_.observe(result.observation, result.terminated);
      if (result.terminated || result.truncated) {
        start();  // a truncated episode's returned action is dropped, as the agent says
      } else {
        action_ = next;
      }
    }
  }
  std::uint64_t episodes() const { return episodes_; }

 private:
  void start() { action_ = agent_.begin_episode(world_.reset(kEnvironmentSeed + episodes_++)); }

  Agent& agent_;
  World& world_;
  std::int32_t action_ = 0;
  std::uint64_t episodes_ = 0;
};

// The grid world spec, analyzed once for the whole program: DynamicModules holds references
// into it, so it stays put.
const bench::SpecAnalysis& gridworld_analysis() {
  static const auto analysis = std::make_unique<bench::SpecAnalysis>(
      bench::analyze_example("gridworld_latched.rwd", {{"N", kGoals}, {"SIZE", kSize}}));
  return *analysis;
}

using DynamicAgent = ModularAgent<analyzer::DynamicModules>;
using HandAgent = ModularAgent<HandModules>;
// The same agents with merging and the statistics compiled out (rewardc/agent_features.hpp).
using LeanHandAgent = ModularAgent<HandModules, learning_only>;
using LeanGeneratedAgent = ModularAgent<bench_grid::Modules, learning_only>;
using GeneratedAgent = bench_grid::Agent;
static_assert(bench_grid::action_count == kActions && bench_grid::module_count == kGoals);

std::unique_ptr<DynamicAgent> make_dynamic_agent(const GridWorld& world, bool measured = false,
                                                 bool merging = false) {
  const bench::SpecAnalysis& a = gridworld_analysis();
  return std::make_unique<DynamicAgent>(analyzer::DynamicModules(a.model, a.decomposition),
                                        world.layout(), training_config(measured, merging));
}
std::unique_ptr<HandAgent> make_hand_agent(const GridWorld& world, bool measured = false) {
  return std::make_unique<HandAgent>(HandModules{}, world.layout(), training_config(measured));
}

// SID (examples/sid.rwd, its recommended greatest mass): penalties are possible there, so with
// the statistics on every measured step also computes the spec's reward.
const bench::SpecAnalysis& sid_analysis() {
  static const auto analysis =
      std::make_unique<bench::SpecAnalysis>(bench::analyze_example("sid.rwd", {}));
  return *analysis;
}
std::unique_ptr<DynamicAgent> make_sid_agent(const SidWorld& world, bool measured,
                                             bool merging = false) {
  const bench::SpecAnalysis& a = sid_analysis();
  AgentConfig config = training_config(measured, merging);
  config.arbiter = ArbiterKind::greatest_mass;
  return std::make_unique<DynamicAgent>(analyzer::DynamicModules(a.model, a.decomposition),
                                        world.layout(), config);
}
std::unique_ptr<GeneratedAgent> make_generated_agent(const GridWorld& world) {
  return std::make_unique<GeneratedAgent>(
      bench_grid::make_agent(world.layout(), training_config()));
}

template <class Agent, class World = GridWorld>
void measure(benchmark::State& state, Agent& agent, World world = World(world_config())) {
  Trainer<Agent, World> trainer(agent, world);
  for (auto _ : state) {
    trainer.run(kStepsPerIteration);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(kStepsPerIteration));
  state.counters["episodes"] = double(trainer.episodes());
}

// HRA's tabular configuration on its own task, examples/fruit.rwd: greatest mass,
// the mean target, gamma 0.99, alpha 0.001, a uniformly random behaviour (epsilon 1).
AgentConfig hra_config() {
  AgentConfig config = training_config();
  config.arbiter = ArbiterKind::greatest_mass;
  config.learner.kind = LearnerKind::mean;
  config.learner.gamma = 0.99;
  config.learner.alpha = 0.001;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(1.0));
  return config;
}
const bench::SpecAnalysis& fruit_analysis() {
  static const auto analysis =
      std::make_unique<bench::SpecAnalysis>(bench::analyze_example("fruit.rwd", {}));
  return *analysis;
}
void BM_fruit_hra_dynamic(benchmark::State& state) {
  FruitWorld world;
  const bench::SpecAnalysis& a = fruit_analysis();
  DynamicAgent agent(analyzer::DynamicModules(a.model, a.decomposition), world.layout(),
                     hra_config());
  measure(state, agent, world);
}
// The same agent with every module reward interpreted on every step: the dynamic agent before
// its reward tables (analyzer::DynamicModules::Rewards).
void BM_fruit_hra_dynamic_interpreted(benchmark::State& state) {
  FruitWorld world;
  const bench::SpecAnalysis& a = fruit_analysis();
  DynamicAgent agent(analyzer::DynamicModules(a.model, a.decomposition,
                                              analyzer::DynamicModules::Rewards::interpreted),
                     world.layout(), hra_config());
  measure(state, agent, world);
}
void BM_fruit_hra_generated(benchmark::State& state) {
  FruitWorld world;
  auto agent = bench_fruit::make_agent(world.layout(), hra_config());
  measure(state, agent, world);
}
// HRA's configuration whole: each fruit's module also learns from every transition as if its
// fruit were present (examples/fruit_relabel.rwd, the world's visited sensors, relabelling on).
AgentConfig hra_relabel_config() {
  AgentConfig config = hra_config();
  config.relabel = true;
  return config;
}
FruitConfig visited_world() {
  FruitConfig config;
  config.sensors = FruitSensors::visited;
  return config;
}
const bench::SpecAnalysis& fruit_relabel_analysis() {
  static const auto analysis =
      std::make_unique<bench::SpecAnalysis>(bench::analyze_example("fruit_relabel.rwd", {}));
  return *analysis;
}
void BM_fruit_hra_relabel_dynamic(benchmark::State& state) {
  FruitWorld world(visited_world());
  const bench::SpecAnalysis& a = fruit_relabel_analysis();
  DynamicAgent agent(analyzer::DynamicModules(a.model, a.decomposition), world.layout(),
                     hra_relabel_config());
  measure(state, agent, world);
}
void BM_fruit_hra_relabel_generated(benchmark::State& state) {
  FruitWorld world(visited_world());
  auto agent = bench_fruit_relabel::make_agent(world.layout(), hra_relabel_config());
  measure(state, agent, world);
}
// The same, each episode replayed once when it ends (AgentConfig::replay): the configuration
// that learns HRA's task fastest per episode (docs/experiments.md).
AgentConfig hra_replay_config() {
  AgentConfig config = hra_relabel_config();
  config.replay = 1;
  return config;
}
void BM_fruit_hra_replay_dynamic(benchmark::State& state) {
  FruitWorld world(visited_world());
  const bench::SpecAnalysis& a = fruit_relabel_analysis();
  DynamicAgent agent(analyzer::DynamicModules(a.model, a.decomposition), world.layout(),
                     hra_replay_config());
  measure(state, agent, world);
}
void BM_fruit_hra_replay_generated(benchmark::State& state) {
  FruitWorld world(visited_world());
  auto agent = bench_fruit_relabel::make_agent(world.layout(), hra_replay_config());
  measure(state, agent, world);
}

void BM_dynamic_agent(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_dynamic_agent(layout_source);
  measure(state, *agent);
}
void BM_hand_modular_agent(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_hand_agent(layout_source);
  measure(state, *agent);
}
void BM_generated_agent(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_generated_agent(layout_source);
  measure(state, *agent);
}
void BM_hand_modular_agent_learning_only(benchmark::State& state) {
  GridWorld world(world_config());
  auto agent = std::make_unique<LeanHandAgent>(HandModules{}, world.layout(), training_config());
  measure(state, *agent);
}
void BM_generated_agent_learning_only(benchmark::State& state) {
  GridWorld world(world_config());
  auto agent = std::make_unique<LeanGeneratedAgent>(
      bench_grid::make_agent<learning_only>(world.layout(), training_config()));
  measure(state, *agent);
}
void BM_reference_loop(benchmark::State& state) {
  ReferenceAgent agent(training_config());
  measure(state, agent);
}
void BM_hand_modular_agent_stats(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_hand_agent(layout_source, true);
  measure(state, *agent);
}
void BM_dynamic_agent_stats(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_dynamic_agent(layout_source, true);
  measure(state, *agent);
}
void BM_dynamic_sid(benchmark::State& state) {
  SidWorld world;
  auto agent = make_sid_agent(world, false);
  measure(state, *agent, world);
}
void BM_dynamic_sid_stats(benchmark::State& state) {
  SidWorld world;
  auto agent = make_sid_agent(world, true);
  measure(state, *agent, world);
}
// Merging on with nothing marked (training_config); the counter says whether that held.
template <class Agent>
void count_merged(benchmark::State& state, const Agent& agent) {
  state.counters["merged_modules"] = double(agent.merged_modules().size());
}
void BM_dynamic_agent_merge(benchmark::State& state) {
  GridWorld layout_source(world_config());
  auto agent = make_dynamic_agent(layout_source, false, true);
  measure(state, *agent);
  count_merged(state, *agent);
}
void BM_dynamic_sid_merge(benchmark::State& state) {
  SidWorld world;
  auto agent = make_sid_agent(world, false, true);
  measure(state, *agent, world);
  count_merged(state, *agent);
}

BENCHMARK(BM_dynamic_agent)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_hand_modular_agent)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_generated_agent)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_reference_loop)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_hand_modular_agent_learning_only)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(kIterations);
BENCHMARK(BM_generated_agent_learning_only)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_hand_modular_agent_stats)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_dynamic_agent_stats)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_dynamic_sid)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_dynamic_sid_stats)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_dynamic_agent_merge)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_dynamic_sid_merge)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_dynamic)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_dynamic_interpreted)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_generated)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_relabel_dynamic)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_relabel_generated)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_replay_dynamic)->Unit(benchmark::kMillisecond)->Iterations(kIterations);
BENCHMARK(BM_fruit_hra_replay_generated)->Unit(benchmark::kMillisecond)->Iterations(kIterations);

// A ModularAgent's tables and stream against the reference's: a ratio between programs that
// compute different things would measure nothing.
template <class Agent>
bool learns_like_reference(const char* name, Agent& agent, const ReferenceAgent& reference) {
  const QTable& table = agent.tables().at(0);
  bool same = agent.tables().size() == 1 && table.members() == kGoals &&
              table.states() == kGoalStates && agent.rng() == reference.rng() &&
              agent.steps() == reference.steps();
  for (std::int64_t k = 0; same && k < kGoals; ++k) {
    const std::vector<float>& q = reference.table(std::size_t(k));
    const std::vector<std::uint32_t>& n = reference.visits(std::size_t(k));
    const std::size_t cells = q.size();
    same = std::memcmp(table.values().data() + table.row_of(k, 0) * kActions, q.data(),
                       cells * sizeof(float)) == 0 &&
           std::memcmp(table.visit_counts().data() + table.row_of(k, 0) * kActions, n.data(),
                       cells * sizeof(std::uint32_t)) == 0;
  }
  if (!same) {
    std::fprintf(stderr, "agent_bench: the %s does not learn like the reference loop\n", name);
  }
  return same;
}

bool check_same_learning(std::uint64_t steps) {
  GridWorld world_a(world_config()), world_b(world_config()), world_c(world_config()),
      world_d(world_config()), world_e(world_config()), world_f(world_config());
  auto dynamic = make_dynamic_agent(world_a);
  auto hand = make_hand_agent(world_b);
  auto generated = make_generated_agent(world_d);
  auto dynamic_stats = make_dynamic_agent(world_e, true);
  auto hand_stats = make_hand_agent(world_f, true);
  ReferenceAgent reference(training_config());
  Trainer<DynamicAgent>(*dynamic, world_a).run(steps);
  Trainer<HandAgent>(*hand, world_b).run(steps);
  Trainer<GeneratedAgent>(*generated, world_d).run(steps);
  Trainer<DynamicAgent>(*dynamic_stats, world_e).run(steps);
  Trainer<HandAgent>(*hand_stats, world_f).run(steps);
  Trainer<ReferenceAgent> reference_trainer(reference, world_c);
  reference_trainer.run(steps);
  // With the arbitration statistics on they must still learn as the reference does.
  const bool same =
      learns_like_reference("dynamic agent", *dynamic, reference) &&
      learns_like_reference("hand ModularAgent", *hand, reference) &&
      learns_like_reference("generated agent", *generated, reference) &&
      learns_like_reference("dynamic agent with statistics", *dynamic_stats, reference) &&
      learns_like_reference("hand ModularAgent with statistics", *hand_stats, reference) &&
      dynamic_stats->arbitration_stats().greedy_steps > 0;
  if (same) {
    std::fprintf(stderr,
                 "agent_bench: the four learn bit for bit alike over %llu steps (%llu "
                 "episodes)\n",
                 static_cast<unsigned long long>(steps),
                 static_cast<unsigned long long>(reference_trainer.episodes()));
  }
  return same;
}

// The console report, then each agent's time per step against the reference loop's: the
// figure the goal is stated in, and one that holds on a busy machine where absolute
// times drift. With --benchmark_repetitions it gives the ratio of the medians and of the
// fastest runs (the least disturbed by other load); --benchmark_enable_random_interleaving
// spreads a burst of load over all four.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      auto rate = run.counters.find("items_per_second");
      if (run.run_type == Run::RT_Iteration && !run.error_occurred && rate != run.counters.end()) {
        rates_[run.run_name.function_name].push_back(rate->second.value);
      }
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    // The arbitration statistics' cost, on against off, and merging's before its
    // first merge (goal: <= 1.1x).
    for (const auto& [on, off] : {std::pair<const char*, const char*>{"BM_hand_modular_agent_stats",
                                                                      "BM_hand_modular_agent"},
                                  {"BM_dynamic_agent_stats", "BM_dynamic_agent"},
                                  {"BM_dynamic_sid_stats", "BM_dynamic_sid"},
                                  {"BM_dynamic_agent_merge", "BM_dynamic_agent"},
                                  {"BM_dynamic_sid_merge", "BM_dynamic_sid"}}) {
      auto with = rates_.find(on);
      auto without = rates_.find(off);
      if (with != rates_.end() && without != rates_.end()) {
        std::printf("%-27s %5.2fx the time per step of %s (median), %5.2fx (fastest runs)\n", on,
                    median(without->second) / median(with->second), off,
                    best(without->second) / best(with->second));
      }
    }
    // HRA's code trains its tabular agent at about 4,200 steps per second on this
    // machine kind (the figure, measured with HRA's code; goal: >= 1,000x that).
    for (const char* name : {"BM_fruit_hra_generated", "BM_fruit_hra_dynamic",
                             "BM_fruit_hra_relabel_generated", "BM_fruit_hra_relabel_dynamic",
                             "BM_fruit_hra_replay_generated", "BM_fruit_hra_replay_dynamic"}) {
      if (auto it = rates_.find(name); it != rates_.end()) {
        std::printf(
            "%-30s %8.0fx HRA's 4,200 training steps per second (median), %8.0fx "
            "(fastest runs); goal: >= 1000x\n",
            name, median(it->second) / 4200.0, best(it->second) / 4200.0);
      }
    }
    {
      auto tabulated = rates_.find("BM_fruit_hra_dynamic");
      auto interpreted = rates_.find("BM_fruit_hra_dynamic_interpreted");
      if (tabulated != rates_.end() && interpreted != rates_.end()) {
        std::printf(
            "%-22s %5.2fx the steps per second with rewards interpreted (median), %5.2fx "
            "(fastest runs)\n",
            "BM_fruit_hra_dynamic", median(tabulated->second) / median(interpreted->second),
            best(tabulated->second) / best(interpreted->second));
      }
    }
    auto reference = rates_.find("BM_reference_loop");
    if (reference == rates_.end()) {
      return;
    }
    for (const char* name :
         {"BM_hand_modular_agent", "BM_generated_agent", "BM_dynamic_agent",
          "BM_hand_modular_agent_learning_only", "BM_generated_agent_learning_only"}) {
      if (auto it = rates_.find(name); it != rates_.end()) {
        std::printf(
            "%-35s %5.2fx the reference loop's time per step (median), %5.2fx (fastest "
            "runs), over %zu runs; goal for ModularAgent and the generated agent: <= 1.25x\n",
            name, median(reference->second) / median(it->second),
            best(reference->second) / best(it->second), it->second.size());
      }
    }
    auto generated = rates_.find("BM_generated_agent");
    auto dynamic = rates_.find("BM_dynamic_agent");
    if (generated != rates_.end() && dynamic != rates_.end()) {
      std::printf(
          "%-22s %5.2fx the dynamic agent's steps per second (median), %5.2fx (fastest runs); "
          "goal: >= 10x\n",
          "BM_generated_agent", median(generated->second) / median(dynamic->second),
          best(generated->second) / best(dynamic->second));
    }
    std::fflush(stdout);
  }

 private:
  static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 == 1 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
  }
  static double best(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

  std::map<std::string, std::vector<double>> rates_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  if (!check_same_learning(50'000)) {
    return 1;
  }
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
