// Laying out the learning summary as text for a reader, from the same document the JSON form
// prints, so that the two cannot disagree.
#include "driver/run_summary.hpp"

#include <cstdint>

#include <fmt/format.h>

namespace rewardc::driver::run_detail {

namespace {

std::string percent(const Json& rate) {
  return fmt::format("{:.1f}%", 100.0 * rate.get<double>());
}

std::string stats_row(const Json& s) {
  return fmt::format("{:>11.3f}  {:>11.1f}  {:>10}", s["mean_return"].get<double>(),
                     s["mean_length"].get<double>(), percent(s["terminated_rate"]));
}

}  // namespace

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

}  // namespace rewardc::driver::run_detail
