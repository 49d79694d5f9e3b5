// `rewardc run`: the training loop of the dynamic agent on a built-in environment, the
// statistics of its learning summary in text and JSON, and its checkpoints.
#include "driver/run_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analyzer/decompose.hpp"
#include "analyzer/dynamic_modules.hpp"
#include "analyzer/fingerprint.hpp"
#include "driver/output_file.hpp"
#include "driver/spec_input.hpp"
#include "grammar/diagnostics.hpp"
#include "rewardc/checkpoint.hpp"
#include "rewardc/environments.hpp"
#include "rewardc/fruit.hpp"
#include "rewardc/gridworld.hpp"
#include "rewardc/modular_agent.hpp"
#include "rewardc/sid.hpp"

namespace rewardc::driver {

namespace {

using Agent = ModularAgent<analyzer::DynamicModules>;
using Json = nlohmann::ordered_json;

// The agent's RNG stream and the greedy evaluation's tie-breaking stream; the environment's
// randomness comes from its reset seeds (Seeding), never from these.
constexpr std::uint64_t agent_stream = 1;
constexpr std::uint64_t evaluation_stream = 2;
// At most this many parts in the learning curve: tenths of the episodes.
constexpr std::int64_t curve_parts = 10;

// The options once checked, in the runtime's terms.
struct Settings {
  bool fixed_world = false;
  LearnerConfig learner;
  std::optional<ArbiterKind> arbiter;  // nothing: the decomposition's recommendation
};

std::string join_names(std::span<const std::string_view> names) {
  std::string text;
  for (std::size_t i = 0; i < names.size(); ++i) {
    text += i == 0 ? "" : (i + 1 == names.size() ? " or " : ", ");
    text += names[i];
  }
  return text;
}

std::string unknown_choice(const std::string& option, const std::string& value,
                           std::span<const std::string_view> names) {
  std::vector<std::string> candidates(names.begin(), names.end());
  return fmt::format("{} {}: expected {}{}", option, value, join_names(names),
                     grammar::did_you_mean(value, candidates));
}

// Everything that can be judged from the command line alone; throws UsageError.
Settings check_options(const RunOptions& options) {
  Settings settings;
  const auto environments = environment_names();
  if (std::find(environments.begin(), environments.end(), options.env) == environments.end()) {
    throw UsageError{unknown_choice("--env", options.env, environments)};
  }
  if (options.world.empty()) {
    settings.fixed_world = options.env == "gridworld";
  } else if (options.world == "fixed" || options.world == "random") {
    settings.fixed_world = options.world == "fixed";
  } else {
    static constexpr std::string_view names[] = {"fixed", "random"};
    throw UsageError{unknown_choice("--world", options.world, names)};
  }
  if (options.steps <= 0) {
    throw UsageError{
        fmt::format("--steps {}: expected a positive number of training steps", options.steps)};
  }
  if (!options.arbiter.empty()) {
    settings.arbiter = parse_arbiter(options.arbiter);
    if (!settings.arbiter) {
      static constexpr std::string_view names[] = {"nearest_neighbor", "greatest_mass",
                                                   "min_worst_loss"};
      throw UsageError{unknown_choice("--arbiter", options.arbiter, names)};
    }
  }
  if (auto kind = parse_learner(options.learner)) {
    settings.learner.kind = *kind;
  } else {
    static constexpr std::string_view names[] = {"q", "sarsa", "global_greedy"};
    throw UsageError{unknown_choice("--learner", options.learner, names)};
  }
  if (options.alpha == "1/n") {
    settings.learner.step_size = StepSizeKind::inverse_visits;
  } else {
    double alpha = 0;
    const char* end = options.alpha.data() + options.alpha.size();
    auto [at, error] = std::from_chars(options.alpha.data(), end, alpha);
    if (options.alpha.empty() || error != std::errc{} || at != end || !(alpha > 0 && alpha <= 1)) {
      throw UsageError{fmt::format(
          "--alpha {}: expected a step size in (0, 1], or 1/n for 1 / visits", options.alpha)};
    }
    settings.learner.alpha = alpha;
  }
  if (!(options.gamma >= 0 && options.gamma <= 1)) {
    throw UsageError{fmt::format("--gamma {}: expected a discount in [0, 1]", options.gamma)};
  }
  settings.learner.gamma = options.gamma;
  if (!(options.epsilon >= 0 && options.epsilon <= 1)) {
    throw UsageError{
        fmt::format("--epsilon {}: expected a probability in [0, 1]", options.epsilon)};
  }
  if (options.step_cap < 0 || options.step_cap > std::numeric_limits<std::int32_t>::max()) {
    throw UsageError{
        fmt::format("--step-cap {}: expected a positive episode length, or 0 for the environment's",
                    options.step_cap)};
  }
  if (options.eval_episodes < 0 || options.eval_episodes > 1'000'000) {
    throw UsageError{
        fmt::format("--eval-episodes {}: expected 0 .. 1000000", options.eval_episodes)};
  }
  if (options.format != "text" && options.format != "json") {
    static constexpr std::string_view names[] = {"text", "json"};
    throw UsageError{unknown_choice("--format", options.format, names)};
  }
  return settings;
}

std::int32_t to_int32(std::int64_t value) {
  return static_cast<std::int32_t>(std::clamp<std::int64_t>(
      value, std::numeric_limits<std::int32_t>::min(), std::numeric_limits<std::int32_t>::max()));
}

std::optional<double> const_value(const analyzer::Model& model, std::string_view name) {
  for (const analyzer::Const& c : model.consts) {
    if (c.name == name) {
      return c.value;
    }
  }
  return std::nullopt;
}

struct BuiltEnvironment {
  AnyEnvironment env;
  Json config;              // the configuration, for the JSON summary
  std::string description;  // and for the text one
};

// The named environment, configured to fit the spec where it can be: the grid world takes
// its size from x's domain (else the const SIZE) and its goal count from the `visited` slots
// (else the const N). Throws std::invalid_argument for a configuration it cannot lay out.
BuiltEnvironment build_environment(const RunOptions& options, const analyzer::Model& model) {
  const std::int32_t cap = to_int32(options.step_cap);
  if (options.env == "gridworld") {
    GridWorldConfig config;
    if (auto x = model.find_sensor("x")) {
      config.size = to_int32(model.sensors[static_cast<std::size_t>(*x)].domain.size());
    } else if (auto size = const_value(model, "SIZE")) {
      config.size = to_int32(static_cast<std::int64_t>(*size));
    }
    if (auto visited = model.find_sensor("visited")) {
      config.goals = model.sensors[static_cast<std::size_t>(*visited)].slot_count;
    } else if (auto n = const_value(model, "N")) {
      config.goals = to_int32(static_cast<std::int64_t>(*n));
    }
    if (cap > 0) {
      config.step_cap = cap;
    }
    GridWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "gridworld"},
                 {"size", config.size},
                 {"goals", config.goals},
                 {"step_cap", config.step_cap}},
            fmt::format("size {}, {} goal{}, step cap {}", config.size, config.goals,
                        config.goals == 1 ? "" : "s", config.step_cap)};
  }
  if (options.env == "fruit") {
    FruitConfig config;
    if (cap > 0) {
      config.step_cap = cap;
    }
    FruitWorld world(config);
    return {AnyEnvironment(std::move(world)),
            Json{{"name", "fruit"},
                 {"fruits_present", config.fruits_present},
                 {"step_cap", config.step_cap}},
            fmt::format("{} fruits present, step cap {}", config.fruits_present, config.step_cap)};
  }
  SidConfig config;
  if (cap > 0) {
    config.step_cap = cap;
  }
  SidWorld world(config);
  return {AnyEnvironment(std::move(world)), Json{{"name", "sid"}, {"step_cap", config.step_cap}},
          fmt::format("obstacles and lights, step cap {}", config.step_cap)};
}

// Why the environment's actions cannot be the spec's, naming the first that differs.
std::optional<std::string> action_mismatch(const analyzer::Model& model,
                                           const AnyEnvironment& env) {
  const auto names = env.action_names();
  const std::size_t common = std::min(names.size(), model.actions.size());
  for (std::size_t a = 0; a < common; ++a) {
    if (names[a] != model.actions[a].name) {
      return fmt::format("action {}: the spec declares '{}', the environment has '{}'", a,
                         model.actions[a].name, names[a]);
    }
  }
  if (names.size() != model.actions.size()) {
    return fmt::format("the spec declares {} actions, the environment has {}", model.actions.size(),
                       names.size());
  }
  return std::nullopt;
}

// Where the episodes' randomness comes from. In a fixed world every episode resets with the
// run's seed. In a random one, the training episode that begins at agent step t resets with a
// mix of the seed and t: new for every episode, and for a run continued from a checkpoint
// (its steps go on counting); the greedy evaluation uses seeds 0 .. K-1, the same for every
// run, so that runs compare. Neither is related to the agent's own stream.
struct Seeding {
  bool fixed_world = false;
  std::uint64_t seed = 0;

  std::uint64_t training(std::uint64_t step) const {
    if (fixed_world) {
      return seed;
    }
    SplitMix64 mix(seed ^ (step * 0xd1b54a32d192ed03ULL));
    return mix.next();
  }
  std::uint64_t evaluation(std::int64_t episode) const {
    return fixed_world ? seed : static_cast<std::uint64_t>(episode);
  }
};

// The achievement modules of one group (a family or a lone module): the latched slots whose
// becoming true is the module's goal.
struct AchievementGroup {
  std::string name;
  std::vector<std::int32_t> slots;
};

std::vector<AchievementGroup> achievement_groups(Agent& agent,
                                                 const analyzer::Decomposition& decomposition) {
  std::vector<AchievementGroup> groups;
  std::int32_t current = -1;
  for (std::size_t k = 0; k < agent.module_count(); ++k) {
    const ModuleRef& ref = agent.module(k);
    if (ref.achievement_slot < 0) {
      continue;
    }
    if (ref.group != current) {
      current = ref.group;
      const analyzer::Module& m = decomposition.modules[static_cast<std::size_t>(
          agent.modules().module_index(ref.group, ref.member))];
      groups.push_back(
          {m.family >= 0 ? decomposition.families[static_cast<std::size_t>(m.family)].name : m.name,
           {}});
    }
    groups.back().slots.push_back(ref.achievement_slot);
  }
  return groups;
}

// Finished episodes, with per achievement group the number of goals reached.
class EpisodeLog {
 public:
  explicit EpisodeLog(const std::vector<AchievementGroup>& groups) : groups_(&groups) {}

  void add(double episode_return, std::int64_t length, bool terminated, Observation last) {
    returns_.push_back(episode_return);
    lengths_.push_back(length);
    terminated_.push_back(terminated ? 1 : 0);
    for (const AchievementGroup& g : *groups_) {
      std::int64_t reached = 0;
      for (std::int32_t slot : g.slots) {
        reached += last[static_cast<std::size_t>(slot)] != 0 ? 1 : 0;
      }
      reached_.push_back(reached);
    }
  }

  std::int64_t size() const { return static_cast<std::int64_t>(returns_.size()); }

  double mean_recent_return(std::int64_t count) const {
    const std::int64_t begin = std::max<std::int64_t>(0, size() - count);
    double sum = 0;
    for (std::int64_t e = begin; e < size(); ++e) {
      sum += returns_[static_cast<std::size_t>(e)];
    }
    return size() > begin ? sum / static_cast<double>(size() - begin) : 0.0;
  }

  // The statistics of episodes [begin, end), in episode order so that sums are reproducible.
  Json stats(std::int64_t begin, std::int64_t end) const {
    const auto n = static_cast<double>(end - begin);
    double total_return = 0;
    double total_length = 0;
    double terminated = 0;
    std::vector<double> reached(groups_->size(), 0.0);
    for (std::int64_t e = begin; e < end; ++e) {
      const auto i = static_cast<std::size_t>(e);
      total_return += returns_[i];
      total_length += static_cast<double>(lengths_[i]);
      terminated += terminated_[i];
      for (std::size_t g = 0; g < groups_->size(); ++g) {
        reached[g] += static_cast<double>(reached_[i * groups_->size() + g]);
      }
    }
    Json out;
    out["first_episode"] = begin + 1;
    out["episodes"] = end - begin;
    out["mean_return"] = n > 0 ? total_return / n : 0.0;
    out["mean_length"] = n > 0 ? total_length / n : 0.0;
    out["terminated_rate"] = n > 0 ? terminated / n : 0.0;
    Json achievements = Json::array();
    for (std::size_t g = 0; g < groups_->size(); ++g) {
      achievements.push_back(n > 0 ? reached[g] / n : 0.0);
    }
    out["goals_reached"] = achievements;  // per achievement group, the mean per episode
    return out;
  }

 private:
  const std::vector<AchievementGroup>* groups_;
  std::vector<double> returns_;
  std::vector<std::int64_t> lengths_;
  std::vector<std::uint8_t> terminated_;
  std::vector<std::int64_t> reached_;  // episode-major, one per group
};

// Greedy episodes, learning nothing and leaving the agent's RNG alone:
// ties are broken by a stream of their own, restarted for every evaluation, so that the
// evaluations before and after training meet the same episodes with the same tie stream.
Json evaluate(Agent& agent, AnyEnvironment& env, const std::vector<AchievementGroup>& groups,
              std::int64_t count, const Seeding& seeding) {
  Rng tie_breaker(seeding.seed, evaluation_stream);
  EpisodeLog log(groups);
  for (std::int64_t e = 0; e < count; ++e) {
    Observation obs = env.reset(seeding.evaluation(e));
    double episode_return = 0;
    std::int64_t length = 0;
    while (true) {
      const StepResult r = env.step(agent.greedy(obs, tie_breaker));
      episode_return += r.reward;
      ++length;
      obs = r.observation;
      if (r.terminated || r.truncated) {
        log.add(episode_return, length, r.terminated, obs);
        break;
      }
    }
  }
  Json out = log.stats(0, count);
  out.erase("first_episode");
  return out;
}

// The single updating line on a terminal; silent when stderr is not one.
class Progress {
 public:
  explicit Progress(bool enabled) : enabled_(enabled && ::isatty(STDERR_FILENO) == 1) {}
  ~Progress() { finish(); }

  void update(std::int64_t step, std::int64_t steps, const EpisodeLog& log) {
    if (!enabled_ || (step & 1023) != 0) {
      return;
    }
    const auto now = std::chrono::steady_clock::now();
    if (shown_ && now - last_ < std::chrono::milliseconds(100)) {
      return;
    }
    last_ = now;
    shown_ = true;
    std::cerr << fmt::format(
                     "\rrewardc run: step {}/{} ({}%), {} episodes, recent return {:.3f}\033[K",
                     step, steps, step * 100 / steps, log.size(), log.mean_recent_return(100))
              << std::flush;
  }
  void finish() {
    if (shown_) {
      std::cerr << "\r\033[K" << std::flush;
      shown_ = false;
    }
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point last_;
};

std::string percent(const Json& rate) {
  return fmt::format("{:.1f}%", 100.0 * rate.get<double>());
}

std::string stats_row(const Json& s) {
  return fmt::format("{:>11.3f}  {:>11.1f}  {:>10}", s["mean_return"].get<double>(),
                     s["mean_length"].get<double>(), percent(s["terminated_rate"]));
}

std::string text_summary(const Json& j) {
  std::string out;
  const Json& agent = j["agent"];
  const Json& training = j["training"];
  out += fmt::format("{} on {} ({}), {} world, seed {}\n", j["task"].get<std::string>(),
                     j["environment"]["name"].get<std::string>(),
                     j["environment_description"].get<std::string>(), j["world"].get<std::string>(),
                     j["seed"].get<std::uint64_t>());
  const auto modules = agent["modules"].get<std::int64_t>();
  const auto groups = agent["groups"].get<std::int64_t>();
  out += fmt::format(
      "agent     {} module{} in {} group{}, {} table entries; arbiter {}{}, learner {}, alpha {}, "
      "gamma {}, epsilon {}\n",
      modules, modules == 1 ? "" : "s", groups, groups == 1 ? "" : "s",
      agent["table_entries"].get<std::uint64_t>(), agent["arbiter"].get<std::string>(),
      agent["arbiter_recommended"].get<bool>() ? " (recommended)" : "",
      agent["learner"].get<std::string>(), agent["alpha"].dump(), agent["gamma"].dump(),
      agent["epsilon"].dump());
  if (j["loaded"].is_string()) {
    out += fmt::format("loaded    {}, at agent step {}\n", j["loaded"].get<std::string>(),
                       training["agent_steps_before"].get<std::uint64_t>());
  }
  const auto episodes = training["episodes"].get<std::int64_t>();
  out +=
      fmt::format("training  {} steps (agent total {}), {} episode{} finished",
                  training["steps"].get<std::int64_t>(),
                  training["agent_steps"].get<std::uint64_t>(), episodes, episodes == 1 ? "" : "s");
  if (const auto rest = training["unfinished_steps"].get<std::int64_t>(); rest > 0) {
    out += fmt::format(", {} step{} of an unfinished one", rest, rest == 1 ? "" : "s");
  }
  out += "\n";
  if (episodes > 0) {
    out += fmt::format("  {:<16}  {:>11}  {:>11}  {:>10}\n", "episodes", "mean return",
                       "mean length", "terminated");
    for (const Json& part : training["curve"]) {
      const auto first = part["first_episode"].get<std::int64_t>();
      const auto last = first + part["episodes"].get<std::int64_t>() - 1;
      out += fmt::format(
          "  {:<16}  {}\n",
          first == last ? fmt::format("{}", first) : fmt::format("{} .. {}", first, last),
          stats_row(part));
    }
    out += fmt::format("  {:<16}  {}\n", "all", stats_row(training["all"]));
  }
  if (!j["achievements"].empty()) {
    out +=
        fmt::format("  {:<28}  {:>12}  {:>12}\n", "goals reached per episode", "all", "last tenth");
    for (const Json& a : j["achievements"]) {
      const auto members = a["modules"].get<std::int64_t>();
      auto mean = [&](const Json& v) {
        return v.is_null() ? std::string("-")
                           : fmt::format("{:.2f} of {}", v.get<double>(), members);
      };
      out += fmt::format("  {:<28}  {:>12}  {:>12}\n",
                         fmt::format("{} ({} module{})", a["name"].get<std::string>(), members,
                                     members == 1 ? "" : "s"),
                         mean(a["goals_reached"]), mean(a["last_tenth_goals_reached"]));
    }
  }
  if (const Json& e = j["evaluation"]; !e.is_null()) {
    const auto count = e["episodes"].get<std::int64_t>();
    const std::string seeds = j["world"] == "fixed" ? fmt::format("all in the world of seed {}",
                                                                  j["seed"].get<std::uint64_t>())
                                                    : fmt::format("seeds 0 .. {}", count - 1);
    out +=
        fmt::format("greedy evaluation: {} episode{}, {}\n", count, count == 1 ? "" : "s", seeds);
    out += fmt::format("  {:<16}  {:>11}  {:>11}  {:>10}\n", "", "mean return", "mean length",
                       "terminated");
    out += fmt::format("  {:<16}  {}\n", "before training", stats_row(e["before"]));
    out += fmt::format("  {:<16}  {}\n", "after training", stats_row(e["after"]));
  }
  if (j["saved"].is_string()) {
    out += fmt::format("saved     {}\n", j["saved"].get<std::string>());
  }
  return out;
}

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) {
    return ".";
  }
  return slash == 0 ? "/" : path.substr(0, slash);
}

void print_error(const std::string& message) {
  std::cerr << "rewardc: error: " << message << "\n";
}

}  // namespace

int run_run(const RunOptions& options) {
  const Settings settings = check_options(options);
  std::optional<LoadedSpec> spec = load_spec(options.spec, options.defines);
  if (!spec) {
    return exit_spec_error;
  }
  grammar::Diagnostics diagnostics;
  std::optional<analyzer::Decomposition> decomposition =
      analyzer::decompose(spec->model, analyzer::DecomposeOptions{}, diagnostics);
  std::cerr << grammar::format_diagnostics(spec->source, diagnostics);
  if (!decomposition) {
    return exit_spec_error;
  }
  const analyzer::Model& model = spec->model;
  // A run that cannot write its results at the end should not start.
  for (const auto& [option, path] : {std::pair<std::string, std::string>{"--save", options.save},
                                     {"-o", options.output == "-" ? "" : options.output}}) {
    if (!path.empty() && ::access(directory_of(path).c_str(), W_OK) != 0) {
      print_error(fmt::format("{} {}: cannot write in '{}': {}", option, path, directory_of(path),
                              std::strerror(errno)));
      return exit_spec_error;
    }
  }

  std::optional<BuiltEnvironment> built;
  try {
    built.emplace(build_environment(options, model));
  } catch (const std::invalid_argument& e) {
    print_error(fmt::format("--env {}: {}", options.env, e.what()));
    return exit_spec_error;
  }
  AnyEnvironment& env = built->env;

  AgentConfig config;
  const ArbiterKind recommended = *parse_arbiter(analyzer::arbiter_name(decomposition->arbiter));
  config.arbiter = settings.arbiter.value_or(recommended);
  config.learner = settings.learner;
  config.exploration = ExplorationConfig::epsilon_greedy(Schedule::constant(options.epsilon));
  config.seed = options.seed;
  config.stream = agent_stream;
  std::optional<Agent> agent;
  try {
    agent.emplace(analyzer::DynamicModules(model, *decomposition), env.layout(), config);
  } catch (const std::invalid_argument& e) {
    // A layout mismatch is the environment's fault; anything else is the spec's.
    const std::string what = e.what();
    const bool mismatch = what.rfind("the environment", 0) == 0;
    print_error(mismatch
                    ? fmt::format("--env {}: {}", options.env, what)
                    : fmt::format("{}: {}", options.spec == "-" ? "<stdin>" : options.spec, what));
    return exit_spec_error;
  }
  if (auto why = action_mismatch(model, env)) {
    print_error(fmt::format("--env {}: the environment does not match the agent's spec: {}",
                            options.env, *why));
    return exit_spec_error;
  }
  const std::uint64_t fingerprint = analyzer::fingerprint(model, *decomposition);
  if (!options.load.empty()) {
    try {
      load_checkpoint(*agent, options.load, fingerprint);
    } catch (const CheckpointError& e) {
      print_error(e.what());
      return exit_spec_error;
    }
  }
  const std::uint64_t steps_before = agent->steps();
  const std::vector<AchievementGroup> groups = achievement_groups(*agent, *decomposition);
  const Seeding seeding{settings.fixed_world, options.seed};

  Json evaluation;
  if (options.eval_episodes > 0) {
    evaluation["episodes"] = options.eval_episodes;
    evaluation["before"] = evaluate(*agent, env, groups, options.eval_episodes, seeding);
  }

  EpisodeLog history(groups);
  double episode_return = 0;
  std::int64_t length = 0;
  {
    Progress progress(options.progress);
    for (std::int64_t step = 0; step < options.steps; ++step) {
      progress.update(step, options.steps, history);
      if (length == 0) {
        agent->begin_episode(env.reset(seeding.training(agent->steps())));
      }
      const StepResult r = env.step(agent->act());
      episode_return += r.reward;
      ++length;
      // A truncated episode is observed as not terminated: it bootstraps (modular_agent.hpp).
      agent->observe(r.observation, r.terminated);
      if (r.terminated || r.truncated) {
        history.add(episode_return, length, r.terminated, r.observation);
        episode_return = 0;
        length = 0;
      }
    }
  }

  if (options.eval_episodes > 0) {
    evaluation["after"] = evaluate(*agent, env, groups, options.eval_episodes, seeding);
  }
  if (!options.save.empty()) {
    try {
      save_checkpoint(*agent, options.save, fingerprint);
    } catch (const CheckpointError& e) {
      print_error(e.what());
      return exit_spec_error;
    }
  }

  Json j;
  j["task"] = model.task;
  j["environment"] = built->config;
  j["environment_description"] = built->description;
  j["seed"] = options.seed;
  j["world"] = settings.fixed_world ? "fixed" : "random";
  Json agent_json;
  agent_json["modules"] = agent->module_count();
  agent_json["groups"] = agent->tables().size();
  std::uint64_t entries = 0;
  for (const QTable& t : agent->tables()) {
    entries += static_cast<std::uint64_t>(t.rows()) * static_cast<std::uint64_t>(t.actions());
  }
  agent_json["table_entries"] = entries;
  agent_json["arbiter"] = arbiter_name(config.arbiter);
  agent_json["arbiter_recommended"] = config.arbiter == recommended;
  agent_json["learner"] = learner_name(config.learner.kind);
  if (config.learner.step_size == StepSizeKind::inverse_visits) {
    agent_json["alpha"] = "1/n";
  } else {
    agent_json["alpha"] = config.learner.alpha;
  }
  agent_json["gamma"] = config.learner.gamma;
  agent_json["epsilon"] = options.epsilon;
  // A string: JSON readers keep integers exact only up to 2^53. Decimal, as the checkpoint
  // errors print it.
  agent_json["fingerprint"] = std::to_string(fingerprint);
  j["agent"] = agent_json;
  j["loaded"] = options.load.empty() ? Json() : Json(options.load);

  Json training;
  training["steps"] = options.steps;
  training["agent_steps_before"] = steps_before;
  training["agent_steps"] = agent->steps();
  const std::int64_t episodes = history.size();
  training["episodes"] = episodes;
  training["unfinished_steps"] = length;
  Json curve = Json::array();
  const std::int64_t parts = std::min(curve_parts, episodes);
  for (std::int64_t p = 0; p < parts; ++p) {
    curve.push_back(history.stats(p * episodes / parts, (p + 1) * episodes / parts));
  }
  training["all"] = history.stats(0, episodes);
  training["curve"] = curve;
  j["training"] = training;

  Json achievements = Json::array();
  for (std::size_t g = 0; g < groups.size(); ++g) {
    Json a;
    a["name"] = groups[g].name;
    a["modules"] = groups[g].slots.size();
    if (episodes > 0) {
      a["goals_reached"] = training["all"]["goals_reached"][g];
      a["last_tenth_goals_reached"] = curve.back()["goals_reached"][g];
    } else {
      a["goals_reached"] = nullptr;
      a["last_tenth_goals_reached"] = nullptr;
    }
    achievements.push_back(a);
  }
  j["achievements"] = achievements;
  j["evaluation"] = evaluation;
  j["saved"] = options.save.empty() ? Json() : Json(options.save);

  std::string text;
  if (options.format == "json") {
    Json out = j;
    out.erase("environment_description");
    text = out.dump(2) + "\n";
  } else {
    text = text_summary(j);
  }
  return write_output(options.output, text) ? exit_ok : exit_spec_error;
}

}  // namespace rewardc::driver
