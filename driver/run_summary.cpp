// Laying out the learning summary as text for a reader, from the same document the JSON form
// prints, so that the two cannot disagree.
#include "driver/run_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <fmt/format.h>

namespace rewardc::driver::run_detail {

namespace {

std::string percent(const Json& rate) {
  return fmt::format("{:.1f}%", 100.0 * rate.get<double>());
}

bool returns_differ(const Json& s) {
  const double spec = s["mean_spec_return"].get<double>();
  const double env = s["mean_environment_return"].get<double>();
  return std::fabs(spec - env) > 1e-9 * (1 + std::fabs(env));
}

// Whether any row the summary prints has a spec return other than the environment's: only
// then does it show the environment's column.
bool any_returns_differ(const Json& j) {
  std::vector<const Json*> rows{&j["training"]["all"]};
  for (const Json& part : j["training"]["curve"]) {
    rows.push_back(&part);
  }
  if (const Json& e = j["evaluation"]; !e.is_null()) {
    rows.push_back(&e["before"]);
    if (e.contains("after")) {  // not after a Ctrl-C
      rows.push_back(&e["after"]);
    }
  }
  return std::any_of(rows.begin(), rows.end(), [](const Json* s) { return returns_differ(*s); });
}

std::string stats_header(const std::string& first, bool environment) {
  return fmt::format("  {:<16}  {:>11}  {}{:>11}  {:>10}\n", first, "spec return",
                     environment ? fmt::format("{:>10}  ", "env return") : "", "mean length",
                     "terminated");
}

std::string stats_row(const Json& s, bool environment) {
  return fmt::format(
      "{:>11.3f}  {}{:>11.1f}  {:>10}", s["mean_spec_return"].get<double>(),
      environment ? fmt::format("{:>10.3f}  ", s["mean_environment_return"].get<double>()) : "",
      s["mean_length"].get<double>(), percent(s["terminated_rate"]));
}

// What --preactivate started with (docs/merging.md, "Pre-activation"): the counts, and each
// pair skipped with why.
std::string preactivation_lines(const Json& p) {
  if (p.is_null()) {
    return "";
  }
  const auto merged = p["merged_modules"].get<std::uint64_t>();
  const auto states = p["states"].get<std::uint64_t>();
  const auto skipped = p["skipped_pairs"].get<std::uint64_t>();
  std::string out = fmt::format(
      "  pre-activated {} merged module{} in {} state{} where the approximation's residual is "
      "not zero; {} of {} residual pair{} skipped\n",
      merged, merged == 1 ? "" : "s", states, states == 1 ? "" : "s", skipped, p["pairs"].size(),
      p["pairs"].size() == 1 ? "" : "s");
  // The first few: a family's pairs grow with its square, and all but the first may not fit.
  constexpr std::uint64_t shown = 5;
  std::uint64_t listed = 0;
  for (const Json& e : p["pairs"]) {
    if (!e["applied"].get<bool>() && listed++ < shown) {
      out += fmt::format("  skipped {} + {}: {}\n", e["names"][0].get<std::string>(),
                         e["names"][1].get<std::string>(), e["skipped"].get<std::string>());
    }
  }
  if (skipped > shown) {
    out += fmt::format("  ... and {} more skipped (--format json lists every pair)\n",
                       skipped - shown);
  }
  return out;
}

// The merged modules: one line each, and what the bound stopped.
std::string merging_lines(const Json& m, std::uint64_t agent_steps) {
  const Json& list = m["merged"];
  const auto active = m["active_states"].get<std::uint64_t>();
  std::string out = fmt::format(
      "merging   {} merged module{}, {} active state{} of at most {}; merged modules decided {} "
      "steps\n",
      list.size(), list.size() == 1 ? "" : "s", active, active == 1 ? "" : "s",
      m["max_merged_states"].get<std::uint64_t>(), m["merged_decision_steps"].get<std::uint64_t>());
  // The first ones in creation order; a spec of many modules can merge hundreds of pairs.
  constexpr std::size_t shown = 20;
  for (std::size_t i = 0; i < std::min(shown, list.size()); ++i) {
    const Json& e = list[i];
    const double value = e["discrepancy"].get<double>();
    const std::string discrepancy =
        e["trigger"] == "loss"       ? fmt::format("a loss of {:.3f} module value scales", value)
        : e["trigger"] == "residual" ? fmt::format("pre-activation (residual up to {:.4g})", value)
                                     : fmt::format("an unforeseen reward of {:.4g}", value);
    const auto states = e["active_states"].get<std::uint64_t>();
    // Pre-activated states are named only where there are some, so that a run without
    // --preactivate reads as before.
    const auto residual = e["residual_marks"].get<std::uint64_t>();
    out += fmt::format(
        "  {} + {}: created at step {} of {} by {}; {} active state{} ({} by loss, {} by "
        "surprise, {} by growth{})\n",
        e["names"][0].get<std::string>(), e["names"][1].get<std::string>(),
        e["created_step"].get<std::uint64_t>(), agent_steps, discrepancy, states,
        states == 1 ? "" : "s", e["loss_marks"].get<std::uint64_t>(),
        e["surprise_marks"].get<std::uint64_t>(), e["growth_marks"].get<std::uint64_t>(),
        residual == 0 ? "" : fmt::format(", {} pre-activated", residual));
  }
  if (list.size() > shown) {
    out += fmt::format("  ... and {} more, in creation order (--format json lists every one)\n",
                       list.size() - shown);
  }
  out += preactivation_lines(m["preactivation"]);
  if (const auto refused = m["refused_marks"].get<std::uint64_t>(); refused > 0) {
    out += fmt::format(
        "  the bound of {} merged states stopped {} mark{} (the first at step {}); raise "
        "--max-merged-states to merge there\n",
        m["max_merged_states"].get<std::uint64_t>(), refused, refused == 1 ? "" : "s",
        m["first_refused_step"].get<std::uint64_t>());
  }
  return out;
}

// The arbitration statistics in one line: how often and how much the arbiter's own choices
// cost the modules, and the penalties nobody who decided foresaw.
std::string detection_line(const Json& a) {
  const auto greedy = a["greedy_steps"].get<std::uint64_t>();
  const auto warmup = a["warmup"].get<std::uint64_t>();
  if (greedy == 0) {
    return fmt::format(
        "detection nothing measured: no greedy step after the warm-up of {} agent steps\n", warmup);
  }
  const auto surprises = a["surprises"].get<std::uint64_t>();
  const auto penalties = a["penalties"].get<std::uint64_t>();
  const std::string surprise_text =
      a["penalties_possible"].get<bool>()
          ? fmt::format("reward surprises in {} of them, {} of {} penalt{}",
                        percent(a["surprises_share"]), surprises, penalties,
                        penalties == 1 ? "y" : "ies")
          : std::string("no penalty is possible in the reward's range");
  return fmt::format(
      "detection loss > {} in {} of {} greedy steps, mean {:.4f} of a module's value scale; {}; "
      "relevance {}, surprise threshold {}, warm-up {} steps\n",
      a["loss_threshold"].dump(), percent(a["losses_above_threshold_share"]), greedy,
      a["mean_loss"].get<double>(), surprise_text, a["relevance"].dump(),
      a["surprise_threshold"].dump(), warmup);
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
      agent["learner"].get<std::string>() +
          (agent.value("relabel", false) ? std::string(", relabelled") : std::string()) +
          (agent.value("replay", 0) != 0
               ? fmt::format(", replayed {} time{}", agent["replay"].get<std::int32_t>(),
                             agent["replay"].get<std::int32_t>() == 1 ? "" : "s")
               : std::string()),
      agent["alpha"].dump(), agent["gamma"].dump(), agent["epsilon"].dump());
  if (j["approximation"].is_object()) {
    const Json& a = j["approximation"];
    const auto splits = a["splits_applied"].get<std::int64_t>();
    out += fmt::format(
        "approx    approximate decomposition, never proved: {} group{} split into {} fitted "
        "module{}, largest residual {:.6g} of the spec's reward (rewardc analyze --approximate "
        "says "
        "where)\n",
        splits, splits == 1 ? "" : "s", a["fitted_modules"].get<std::int64_t>(),
        a["fitted_modules"].get<std::int64_t>() == 1 ? "" : "s",
        a["largest_residual"].get<double>());
  }
  if (j["loaded"].is_string()) {
    out += fmt::format("loaded    {}, at agent step {}\n", j["loaded"].get<std::string>(),
                       training["agent_steps_before"].get<std::uint64_t>());
  }
  const auto episodes = training["episodes"].get<std::int64_t>();
  const bool environment = any_returns_differ(j);
  if (environment) {
    out += fmt::format(
        "returns   spec = the spec's reward summed over an episode's steps, undiscounted (the "
        "agent learns its discounted sum); env = the environment's own reward, {}\n",
        j["environment_reward"].get<std::string>());
  } else if (episodes > 0 || !j["evaluation"].is_null()) {
    out += fmt::format(
        "returns   the spec's reward summed over an episode; the environment's own reward ({}) "
        "sums to the same here\n",
        j["environment_reward"].get<std::string>());
  }
  out +=
      fmt::format("training  {} steps (agent total {}), {} episode{} finished",
                  training["steps"].get<std::int64_t>(),
                  training["agent_steps"].get<std::uint64_t>(), episodes, episodes == 1 ? "" : "s");
  if (const auto rest = training["unfinished_steps"].get<std::int64_t>(); rest > 0) {
    out += fmt::format(", {} step{} of an unfinished one", rest, rest == 1 ? "" : "s");
  }
  if (training.contains("interrupted") && !training["interrupted"].is_null()) {
    out += fmt::format("; interrupted (Ctrl-C) of {} steps asked for",
                       training["interrupted"].get<std::int64_t>());
  }
  out += "\n";
  if (episodes > 0) {
    out += stats_header("episodes", environment);
    for (const Json& part : training["curve"]) {
      const auto first = part["first_episode"].get<std::int64_t>();
      const auto last = first + part["episodes"].get<std::int64_t>() - 1;
      out += fmt::format(
          "  {:<16}  {}\n",
          first == last ? fmt::format("{}", first) : fmt::format("{} .. {}", first, last),
          stats_row(part, environment));
    }
    out += fmt::format("  {:<16}  {}\n", "all", stats_row(training["all"], environment));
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
  if (const Json& a = j["arbitration"]; !a.is_null()) {
    out += detection_line(a);
  }
  if (const Json& m = j["merging"]; !m.is_null()) {
    out += merging_lines(m, j["training"]["agent_steps"].get<std::uint64_t>());
  }
  if (const Json& e = j["evaluation"]; !e.is_null()) {
    const auto count = e["episodes"].get<std::int64_t>();
    const std::string seeds = j["world"] == "fixed" ? fmt::format("all in the world of seed {}",
                                                                  j["seed"].get<std::uint64_t>())
                                                    : fmt::format("seeds 0 .. {}", count - 1);
    out +=
        fmt::format("greedy evaluation: {} episode{}, {}\n", count, count == 1 ? "" : "s", seeds);
    out += stats_header("", environment);
    out += fmt::format("  {:<16}  {}\n", "before training", stats_row(e["before"], environment));
    if (e.contains("after")) {
      out += fmt::format("  {:<16}  {}\n", "after training", stats_row(e["after"], environment));
    } else {
      out += fmt::format("  {:<16}  not evaluated: the run was interrupted\n", "after training");
    }
  }
  if (j["saved"].is_string()) {
    out += fmt::format("saved     {}\n", j["saved"].get<std::string>());
  }
  return out;
}

}  // namespace rewardc::driver::run_detail
