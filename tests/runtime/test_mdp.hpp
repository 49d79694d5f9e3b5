// Small hand-made MDPs for the learner tests: a simulator, value iteration, and a module set
// whose members all see the whole state (the state is observation slot 0).
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <rewardc/modular_agent.hpp>
#include <rewardc/observation_layout.hpp>
#include <rewardc/rng.hpp>

namespace rewardc::test {

// Rewards depend on the state reached and the action taken, as in a spec.
using RewardFn = std::function<double(int next, int action)>;

struct Mdp {
  int states = 0;
  int actions = 0;
  // p[(s * actions + a) * states + s'] = P(s' | s, a)
  std::vector<double> p;
  std::vector<bool> terminal;  // entering it ends the episode

  double prob(int s, int a, int next) const {
    return p[std::size_t((s * actions + a) * states + next)];
  }
  int sample(int s, int a, Rng& rng) const {
    double u = rng.uniform();
    for (int n = 0; n < states; ++n) {
      u -= prob(s, a, n);
      if (u < 0) {
        return n;
      }
    }
    return states - 1;
  }
};

// The fixed point of q(s, a) = sum over s' of p(s' | s, a) (r(s', a) + gamma follow(q, s')), by
// iteration in double; follow is what the policy evaluated gets on from a state that is not
// terminal.
using Follow = std::function<double(const std::vector<double>& q, int next)>;
inline std::vector<double> fixed_point(const Mdp& mdp, const RewardFn& reward, double gamma,
                                       const Follow& follow) {
  std::vector<double> q(std::size_t(mdp.states * mdp.actions), 0.0);
  for (int sweep = 0; sweep < 10000; ++sweep) {
    std::vector<double> next(q.size());
    for (int s = 0; s < mdp.states; ++s) {
      for (int a = 0; a < mdp.actions; ++a) {
        double v = 0;
        for (int n = 0; n < mdp.states; ++n) {
          const double pr = mdp.prob(s, a, n);
          if (pr == 0) {
            continue;
          }
          const double after = mdp.terminal[std::size_t(n)] ? 0.0 : follow(q, n);
          v += pr * (reward(n, a) + gamma * after);
        }
        next[std::size_t(s * mdp.actions + a)] = v;
      }
    }
    q.swap(next);
  }
  return q;
}

// Q*(s, a) by value iteration.
inline std::vector<double> value_iteration(const Mdp& mdp, const RewardFn& reward, double gamma) {
  return fixed_point(mdp, reward, gamma, [&](const std::vector<double>& q, int n) {
    return *std::max_element(q.begin() + n * mdp.actions, q.begin() + (n + 1) * mdp.actions);
  });
}

// Q^pi(s, a) of a deterministic policy.
inline std::vector<double> evaluate_policy(const Mdp& mdp, const RewardFn& reward, double gamma,
                                           const std::vector<int>& policy) {
  return fixed_point(mdp, reward, gamma, [&](const std::vector<double>& q, int n) {
    return q[std::size_t(n * mdp.actions + policy[std::size_t(n)])];
  });
}

// Q^rand(s, a) of the uniformly random policy: what the mean learner converges to, whatever
// the behaviour.
inline std::vector<double> evaluate_random_policy(const Mdp& mdp, const RewardFn& reward,
                                                  double gamma) {
  return fixed_point(mdp, reward, gamma, [&](const std::vector<double>& q, int n) {
    double mean = 0;
    for (int b = 0; b < mdp.actions; ++b) {
      mean += q[std::size_t(n * mdp.actions + b)] / mdp.actions;
    }
    return mean;
  });
}

// One group: a family of rewards.size() members, each over the whole state.
struct MdpModules {
  int state_count = 0;
  int actions = 0;
  std::vector<RewardFn> rewards;

  std::int32_t group_count() const { return 1; }
  std::int64_t family_size(std::int32_t) const { return std::int64_t(rewards.size()); }
  std::uint64_t states(std::int32_t) const { return std::uint64_t(state_count); }
  std::int32_t achievement_slot(std::int32_t, std::int64_t) const { return -1; }
  std::int32_t action_count() const { return actions; }
  ObservationLayout layout() const { return {{"s", state_count, 0}}; }
  std::uint64_t index(std::int32_t, std::int64_t, Observation obs) const {
    return std::uint64_t(obs[0]);
  }
  double reward(std::int32_t, std::int64_t i, Observation obs, std::int32_t a) const {
    return rewards[std::size_t(i)](obs[0], a);
  }
};
static_assert(ModuleSet<MdpModules>);

// Runs `steps` transitions from `start`, episodes truncated after `cap` steps.
template <class Agent>
void train(Agent& agent, const Mdp& mdp, int start, std::uint64_t steps, int cap,
           std::uint64_t seed) {
  Rng world(seed, 1);
  std::int32_t s = start;
  agent.begin_episode(std::span<const std::int32_t>(&s, 1));
  int t = 0;
  for (std::uint64_t i = 0; i < steps; ++i) {
    const std::int32_t next = mdp.sample(s, agent.act(), world);
    const bool terminated = mdp.terminal[std::size_t(next)];
    s = next;
    agent.observe(std::span<const std::int32_t>(&s, 1), terminated);
    if (terminated || ++t == cap) {
      s = start;
      t = 0;
      agent.begin_episode(std::span<const std::int32_t>(&s, 1));
    }
  }
}

// A deterministic chain 0 .. n-1: action 1 moves right, action 0 left (0 is a wall); n-1 is
// terminal.
inline Mdp chain(int n) {
  Mdp m{n, 2, std::vector<double>(std::size_t(n * 2 * n), 0.0), std::vector<bool>(std::size_t(n))};
  for (int s = 0; s < n; ++s) {
    m.p[std::size_t((s * 2 + 0) * n + std::max(s - 1, 0))] = 1;
    m.p[std::size_t((s * 2 + 1) * n + std::min(s + 1, n - 1))] = 1;
  }
  m.terminal[std::size_t(n - 1)] = true;
  return m;
}

}  // namespace rewardc::test
