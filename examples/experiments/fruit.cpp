// Fruit collection mini: fruits eaten per greedy episode against training episodes, for the
// modular agent rewardc_add_agent() generated from examples/fruit.rwd (each arbiter with each
// learner) and for a monolithic Q-learner.
#include <stdexcept>

#include <fmt/format.h>

#include <rewardc/fruit.hpp>
#include <rewardc/monolithic_agent.hpp>

#include "experiments.hpp"
#include "fruit_agent.hpp"

namespace rewardc::experiments {

namespace {

constexpr std::uint64_t fruit_agent_stream = 4;
constexpr std::uint64_t fruit_episode_stream = 2;
constexpr std::uint64_t fruit_tie_stream = 3;
// The evaluation episodes are the same for every run: FruitWorld seeds from here on.
constexpr std::uint64_t fruit_eval_seed = 1'000'000;

// The monolithic agent's view of the fruit world: x, y and which fruits are on the board
// (placed and not eaten yet). The spec's raw observation (x, y, present[10], eaten[10]) would
// take a table of 100 * 2^20 states (3.3 GB); the board bits are what the task depends on
// (the reward, the end and every future), so this is the monolithic learner at its best.
class FruitBoard {
 public:
  explicit FruitBoard(FruitConfig config) : world_(config) {
    layout_.push_back(range_slot("x", 0, FruitWorld::size - 1));
    layout_.push_back(range_slot("y", 0, FruitWorld::size - 1));
    for (std::int32_t i = 0; i < FruitWorld::fruit_count; ++i) {
      layout_.push_back(bool_slot(element_name("board", i)));
    }
    observation_.assign(layout_.size(), 0);
  }
  std::span<const std::int32_t> reset(std::uint64_t seed) {
    world_.reset(seed);
    return view();
  }
  StepResult step(int action) {
    StepResult r = world_.step(action);
    r.observation = view();
    return r;
  }
  std::span<const std::int32_t> observation() const { return observation_; }
  const ObservationLayout& layout() const { return layout_; }
  int action_count() const { return world_.action_count(); }
  std::span<const std::string_view> action_names() const { return world_.action_names(); }
  const FruitWorld& world() const { return world_; }

 private:
  std::span<const std::int32_t> view() {
    observation_[0] = world_.position().x;
    observation_[1] = world_.position().y;
    for (std::int32_t i = 0; i < FruitWorld::fruit_count; ++i) {
      observation_[std::size_t(2 + i)] = world_.present(i) && !world_.eaten(i) ? 1 : 0;
    }
    return observation_;
  }

  FruitWorld world_;
  ObservationLayout layout_;
  std::vector<std::int32_t> observation_;
};

static_assert(Environment<FruitBoard>);

std::vector<AgentKind> agent_kinds(bool merging) {
  std::vector<AgentKind> kinds;
  for (ArbiterKind arbiter :
       {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
    for (LearnerKind learner :
         {LearnerKind::q_learning, LearnerKind::sarsa, LearnerKind::global_greedy}) {
      kinds.push_back({fmt::format("{}_{}", arbiter_name(arbiter), learner_name(learner)), false,
                       arbiter, learner});
    }
  }
  kinds.push_back({"monolithic_q", true, ArbiterKind::nearest_neighbor, LearnerKind::q_learning});
  if (merging) {
    for (ArbiterKind arbiter :
         {ArbiterKind::nearest_neighbor, ArbiterKind::greatest_mass, ArbiterKind::min_worst_loss}) {
      kinds.push_back({fmt::format("{}_q+merging", arbiter_name(arbiter)), false, arbiter,
                       LearnerKind::q_learning, true});
    }
  }
  return kinds;
}

// Fruits eaten per greedy episode, averaged over the fixed evaluation episodes.
template <class Agent, class Env>
double evaluate(Agent& agent, Env& env, const FruitOptions& options, std::uint64_t seed) {
  Rng ties(seed, fruit_tie_stream);
  std::int64_t eaten = 0;
  for (std::int32_t e = 0; e < options.eval_episodes; ++e) {
    std::span<const std::int32_t> obs = env.reset(fruit_eval_seed + std::uint64_t(e));
    for (;;) {
      const StepResult r = env.step(agent.greedy(obs, ties));
      if (r.terminated || r.truncated) {
        break;
      }
      obs = r.observation;
    }
    if constexpr (std::is_same_v<Env, FruitBoard>) {
      eaten += env.world().eaten_count();
    } else {
      eaten += env.eaten_count();
    }
  }
  return double(eaten) / double(options.eval_episodes);
}

constexpr const char* fruit_run_header = "agent,seed,episodes,fruits_per_episode\n";

template <class Agent, class Env>
std::string train(Agent& agent, Env& env, const AgentKind& kind, std::uint64_t seed,
                  const FruitOptions& options) {
  Env eval_env = env;
  Rng episodes(seed, fruit_episode_stream);
  std::string text = fruit_run_header;
  const auto record = [&](std::uint64_t e) {
    text += fmt::format("{},{},{},{}\n", kind.name, seed, e,
                        exact(evaluate(agent, eval_env, options, seed)));
  };
  record(0);
  for (std::uint64_t e = 1; e <= options.episodes; ++e) {
    std::int32_t action = agent.begin_episode(env.reset(episodes.next()));
    for (;;) {
      const StepResult r = env.step(action);
      if constexpr (std::is_same_v<Agent, MonolithicAgent>) {
        action = agent.observe(r.observation, r.reward, r.terminated);
      } else {
        action = agent.observe(r.observation, r.terminated);
      }
      if (r.terminated || r.truncated) {
        break;
      }
    }
    if (e % options.eval_every == 0 || e == options.episodes) {
      record(e);
    }
  }
  return text;
}

std::string run_one(const AgentKind& kind, std::uint64_t seed, const FruitOptions& options) {
  AgentConfig config = base_config(options.sweep, seed, fruit_agent_stream);
  config.arbiter = kind.arbiter;
  config.learner.kind = kind.learner;
  config.arbitration.enabled = kind.merging;
  config.merge.enabled = kind.merging;
  if (kind.monolithic) {
    FruitBoard env(FruitConfig{});
    MonolithicAgent agent(env.layout(), env.action_count(), config);
    return train(agent, env, kind, seed, options);
  }
  FruitWorld env(FruitConfig{});
  fruit_agent::Agent agent(fruit_agent::Modules{}, env.layout(), config);
  return train(agent, env, kind, seed, options);
}

}  // namespace

void fruit(const FruitOptions& options) {
  if (options.episodes == 0 || options.eval_every == 0 || options.eval_episodes <= 0) {
    throw std::invalid_argument("--episodes, --eval-every and --eval-episodes must be positive");
  }
  std::vector<Run> runs;
  if (options.merge != "off" && options.merge != "auto") {
    throw std::invalid_argument("--merge must be off or auto");
  }
  for (const AgentKind& kind : agent_kinds(options.merge == "auto")) {
    for (std::int32_t s = 1; s <= options.sweep.seeds; ++s) {
      // '+' is not in a run's file name.
      std::string id = kind.name;
      if (kind.merging) {
        id.replace(id.find("+merging"), 8, "_merging");
      }
      runs.push_back({fmt::format("{}_s{:03}", id, s),
                      [kind, s, &options] { return run_one(kind, std::uint64_t(s), options); }});
    }
  }
  const std::string settings =
      fmt::format("{} episodes={} eval_every={} eval_episodes={}{}",
                  options.sweep.learning_settings(), options.episodes, options.eval_every,
                  options.eval_episodes, options.merge == "auto" ? " merge=auto" : "");
  auto contents = run_sweep("fruit", runs, options.sweep, settings);
  if (!contents) {
    return;
  }
  // One point per (agent, episodes): the fruits per episode over the seeds.
  write_curve_csvs("fruit", fruit_run_header, *contents, {0, 2}, 3, "agent,episodes",
                   options.sweep);
}

}  // namespace rewardc::experiments
