"""rewardc.Agent's lanes: act, greedy, q_values and observe on K rows, one independent episode
per row on the shared tables; their bad input; the lockstep C++ training over lanes; and the
evaluation's reproducible ties, _observe_scored and the settings' properties."""

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

GRID = EXAMPLES / "gridworld_latched.rwd"
FRUIT = EXAMPLES / "fruit.rwd"
FRUIT_RELABEL = EXAMPLES / "fruit_relabel.rwd"


def fruit(**kwargs):
    return rewardc.Agent(FRUIT, seed=3, **kwargs), rewardc.Environment("fruit", FRUIT)


def lockstep_by_hand(agent, envs, steps, seed, fixed=False):
    """What Agent._train_lanes does, written with the batch forms: K built-in environments in
    lockstep, lane k's e-th episode reset with _lane_seed(seed, fixed, start, k, e), a finished
    lane's next episode begun in the next round. Returns the finished episodes' lengths in the
    order they finished."""
    k_count = len(envs)
    start = agent.steps
    episodes = [0] * k_count
    lengths = [0] * k_count
    finished = []
    obs = np.zeros((k_count, len(agent.slots)), dtype=np.int32)
    fresh = [True] * k_count
    taken = 0
    while taken < steps:
        rows = min(k_count, steps - taken)
        for k in range(rows):
            if fresh[k]:
                obs[k], _ = envs[k].reset(
                    seed=rewardc._rewardc._lane_seed(seed, fixed, start, k, episodes[k]))
                fresh[k] = False
        actions = agent.act(obs[:rows])
        next_obs = np.zeros((rows, obs.shape[1]), dtype=np.int32)
        terminated = np.zeros(rows, dtype=bool)
        truncated = np.zeros(rows, dtype=bool)
        for k in range(rows):
            next_obs[k], _, terminated[k], truncated[k], _ = envs[k].step(int(actions[k]))
        nexts = agent.observe(obs[:rows], actions, next_obs, terminated, truncated)
        for k in range(rows):
            lengths[k] += 1
            if terminated[k] or truncated[k]:
                assert nexts[k] == -1
                finished.append(lengths[k])
                lengths[k] = 0
                episodes[k] += 1
                fresh[k] = True
            else:
                obs[k] = next_obs[k]
        taken += rows
    agent.end_episode()
    return finished


def probe_observations(env, count=6):
    rows = []
    for seed in range(count):
        obs, _ = env.reset(seed=seed)
        rows.append(np.asarray(obs, dtype=np.int32))
    return np.stack(rows)


@pytest.mark.parametrize("spec,kwargs", [
    (FRUIT, {}),
    (FRUIT, dict(learner="sarsa", arbiter="greatest_mass")),
    (FRUIT_RELABEL, dict(learner="mean", relabel=True, gamma=0.99)),
], ids=["q", "sarsa", "relabel"])
def test_lockstep_training_in_cpp_equals_the_batch_forms_by_hand(spec, kwargs):
    k_count, steps = 4, 6001  # not a multiple of K: the last round is partial
    cpp = rewardc.Agent(spec, seed=5, **kwargs)
    by_hand = rewardc.Agent(spec, seed=5, **kwargs)
    envs = [rewardc.Environment("fruit", spec) for _ in range(k_count)]
    result = cpp._train_lanes(envs, steps, seed=9, world="random")
    lengths = lockstep_by_hand(by_hand, [rewardc.Environment("fruit", spec)
                                         for _ in range(k_count)], steps, 9)
    assert cpp.steps == by_hand.steps == steps == result["steps"]
    assert result["lengths"] == lengths
    assert result["episodes"] == len(lengths) > 10
    assert sum(lengths) + result["unfinished_steps"] == steps
    probes = probe_observations(envs[0])
    assert np.array_equal(cpp.q_values(probes), by_hand.q_values(probes))
    assert cpp.lanes == by_hand.lanes == k_count
    assert not cpp.in_episode
    # A second call goes on from where the first left, in new worlds (start_steps moved on).
    again = cpp._train_lanes(envs, 400, seed=9, world="random")
    assert again["steps"] == 400 and cpp.steps == steps + 400


def test_lockstep_training_that_breaks_the_spec_end_leaves_the_lanes_usable():
    """A spec that ends an episode where the built-in world goes on: the lockstep loop stops at
    the first such transition with the agent's message, keeping the steps before it, and the
    agent (its lanes given back) can be trained again, up to the same kind of transition."""
    text = FRUIT.read_text().replace("terminates when all(", "terminates when eaten[0] or all(")
    assert text != FRUIT.read_text()
    agent = rewardc.Agent(text, seed=3)
    envs = [rewardc.Environment("fruit", FRUIT) for _ in range(3)]
    with pytest.raises(RuntimeError, match="condition is true, but the environment went on"):
        agent._train_lanes(envs, 200000)
    made = agent.steps
    assert 0 < made < 200000
    with pytest.raises(RuntimeError, match="condition is true, but the environment went on"):
        agent._train_lanes(envs, 200000)
    assert agent.steps > made
    # The worlds the failed calls left in mid-episode train an agent of the example's own spec
    # to the end: each lane resets its world.
    good = rewardc.Agent(FRUIT, seed=3)
    result = good._train_lanes(envs, 3000)
    assert result["steps"] == good.steps == 3000 and not good.in_episode


def test_lockstep_training_is_reproducible_and_lanes_see_different_worlds():
    runs = []
    for _ in range(2):
        agent, _ = fruit()
        envs = [rewardc.Environment("fruit", FRUIT) for _ in range(3)]
        result = agent._train_lanes(envs, 3000)
        runs.append((result, agent.q_values(probe_observations(envs[0]))))
    assert runs[0][0] == runs[1][0]
    assert np.array_equal(runs[0][1], runs[1][1])
    seeds = {rewardc._rewardc._lane_seed(0, False, 0, k, e) for k in range(3) for e in range(3)}
    assert len(seeds) == 9
    assert rewardc._rewardc._lane_seed(7, True, 100, 2, 5) == 7
    agent, env = fruit()
    with pytest.raises(ValueError, match="at least one environment"):
        agent._train_lanes([], 10)
    with pytest.raises(ValueError, match="does not match the agent's spec"):
        agent._train_lanes([rewardc.Environment("gridworld", GRID)], 10)
    assert agent.steps == 0


def test_one_row_batches_are_the_single_observation_agent_bit_for_bit():
    single, env = fruit()
    batched, env_b = fruit()
    obs, _ = env.reset(seed=1)
    obs_b, _ = env_b.reset(seed=1)
    a = single.act(obs)
    b = batched.act(np.asarray(obs_b)[None, :])
    assert b.dtype == np.int32 and b.shape == (1,)
    for _ in range(3000):
        assert a == b[0]
        obs, _, terminated, truncated, _ = env.step(a)
        obs_b, _, terminated_b, truncated_b, _ = env_b.step(int(b[0]))
        a = single.observe(obs, terminated, truncated)
        b = batched.observe(np.asarray(obs_b)[None, :], terminated_b, truncated_b)
        if a is None:
            assert b[0] == -1
            obs, _ = env.reset()
            obs_b, _ = env_b.reset()
            a = single.act(obs)
            b = batched.act(np.asarray(obs_b)[None, :])
    assert single.steps == batched.steps == 3000
    probes = probe_observations(env)
    assert np.array_equal(single.q_values(probes), batched.q_values(probes))


def test_batch_forms_return_arrays_row_by_row():
    agent, env = fruit()
    rewardc.train(env, agent, 2000)
    probes = probe_observations(env, 5)
    q = agent.q_values(probes)
    assert q.shape == (5, len(agent.modules), len(agent.actions)) and q.dtype == np.float32
    for k in range(5):
        assert np.array_equal(q[k], agent.q_values(probes[k]))
    agent.restart_ties(4)
    greedy = agent.greedy(probes)
    assert greedy.dtype == np.int32 and greedy.shape == (5,)
    agent.restart_ties(4)
    assert [agent.greedy(p) for p in probes] == list(greedy)
    # A list of rows is a batch too.
    agent.restart_ties(4)
    assert list(agent.greedy([list(p) for p in probes])) == list(greedy)
    assert agent.lanes == 1
    actions = agent.act(probes)
    assert actions.shape == (5,) and agent.lanes == 5 and agent.in_episode
    # Lanes in an episode take their current observation again, and answer the same action.
    assert np.array_equal(agent.act(probes), actions)
    assert agent.act(probes[0]) == actions[0]  # lane 0 is the single-observation episode
    agent.end_episode()
    assert not agent.in_episode
    with pytest.raises(RuntimeError, match="lane 0 .*no episode in progress"):
        agent.observe(probes, False)


def snapshot(agent, probes):
    return agent.steps, agent.in_episode, agent.lanes, agent.q_values(probes).tobytes()


def test_bad_batches_name_the_argument_and_row_and_change_nothing():
    agent, env = fruit()
    rewardc.train(env, agent, 1000)
    probes = probe_observations(env, 4)
    agent.act(probes[:2])  # lanes 0 and 1 in an episode
    before = snapshot(agent, probes)
    slots = len(agent.slots)
    bad = probes.copy()
    bad[2, 0] = 10  # x is 0 .. 9
    with pytest.raises(ValueError, match=r"obs\[2\]\[0\] \(x\): 10 is outside the slot's domain"):
        agent.act(bad)
    with pytest.raises(ValueError, match=r"obs: rows of 5 values; the spec has"):
        agent.act(probes[:, :5])
    with pytest.raises(TypeError, match="dtype float64"):
        agent.act(probes.astype(np.float64))
    with pytest.raises(TypeError, match=r"obs\[1\].*one type"):
        agent.act([list(probes[0]), probes[1]])
    with pytest.raises(TypeError, match=r"obs\[1\]\[3\].*float"):
        agent.act([list(probes[0]), [int(v) for v in probes[1][:3]] + [1.0] +
                   [int(v) for v in probes[1][4:]]])
    # Lane 1 is in an episode: another observation there is refused, before lane 2 begins.
    other = probes.copy()
    other[1] = probes[3]
    with pytest.raises(ValueError, match=r"obs\[1\] is not the observation lane 1 is in"):
        agent.act(other)
    next_obs = probes[:2].copy()
    actions = agent.act(probes[:2])
    with pytest.raises(ValueError, match=r"action: shape \(3\); expected \(2,\)"):
        agent.observe(probes[:2], np.array([0, 1, 2]), next_obs, False)
    with pytest.raises(TypeError, match="action: an array of dtype float64"):
        agent.observe(probes[:2], actions.astype(np.float64), next_obs, False)
    with pytest.raises(ValueError, match=r"action\[1\]: 4 is not in 0 .. 3"):
        agent.observe(probes[:2], np.array([0, 4]), next_obs, False)
    with pytest.raises(ValueError, match="next_obs: 1 rows; obs has 2"):
        agent.observe(probes[:2], actions, next_obs[:1], False)
    with pytest.raises(ValueError, match=r"terminated: 3 flags; expected 2"):
        agent.observe(probes[:2], actions, next_obs, np.array([False, False, True]))
    with pytest.raises(TypeError, match="terminated: an array of dtype int64"):
        agent.observe(probes[:2], actions, next_obs, np.array([0, 1]))
    with pytest.raises(TypeError, match=r"truncated\[1\]: 1 is a int"):
        agent.observe(probes[:2], actions, next_obs, False, [False, 1])
    out = next_obs.copy()
    out[1, 1] = -1
    with pytest.raises(ValueError, match=r"next_obs\[1\]\[1\] \(y\): -1 is outside"):
        agent.observe(out, False)
    with pytest.raises(ValueError, match="expected a 2-D array"):
        agent.act(probes[None, :, :])
    # The spec's end is checked for every row first too: no fruit left ends the episode.
    ended = next_obs.copy()
    ended[1, 2:] = 0
    with pytest.raises(ValueError, match=r"terminated\[1\]: False, but the spec's 'terminates "
                                         r"when' condition is true in next_obs\[1\]"):
        agent.observe(probes[:2], actions, ended, False)
    with pytest.raises(ValueError, match=r"terminated\[0\]: True, but .* is false"):
        agent.observe(ended, [True, True])
    assert slots == len(agent.slots)
    assert snapshot(agent, probes) == before


def test_transitions_from_k_environments_in_turn():
    """The issue's case: observe(obs, action, next_obs, ...) with transitions of several
    environments, one lane each, needs no end_episode() between them."""
    agent, _ = fruit()
    envs = [rewardc.Environment("fruit", FRUIT) for _ in range(3)]
    obs = np.stack([np.asarray(e.reset(seed=k)[0]) for k, e in enumerate(envs)])
    for _ in range(200):
        actions = np.array([np.random.default_rng(0).integers(4)] * 3)
        steps = [e.step(int(a)) for e, a in zip(envs, actions)]
        next_obs = np.stack([np.asarray(s[0]) for s in steps])
        terminated = np.array([s[2] for s in steps])
        truncated = np.array([s[3] for s in steps])
        nexts = agent.observe(obs, actions, next_obs, terminated, truncated)
        for k in range(3):
            if nexts[k] == -1:
                next_obs[k] = np.asarray(envs[k].reset()[0])
        obs = next_obs
    assert agent.steps == 600


# ---- Evaluation, _observe_scored, the settings ------------------------------------------

def test_evaluate_twice_agrees_and_exploring_is_reproducible():
    agent, env = fruit()
    rewardc.train(env, agent, 20000)
    first = agent.evaluate(env, 20)
    # greedy() calls between them move greedy's own stream, not the evaluation's.
    for p in probe_observations(env):
        agent.greedy(p)
    assert agent.evaluate(env, 20) == first
    assert agent.evaluate(env, 20, deterministic=True) == first
    exploring = agent.evaluate(env, 20, deterministic=False)
    assert agent.evaluate(env, 20, deterministic=False) == exploring
    assert exploring != first
    assert agent.evaluate(env, 20, deterministic=False, seed=1) != exploring
    steps = agent.steps
    assert steps == 20000  # evaluating learns nothing


def test_restart_ties_makes_greedy_reproducible():
    agent, env = fruit()  # untrained: every action ties
    probes = probe_observations(env)
    agent.restart_ties(11)
    first = [agent.greedy(p) for p in probes]
    second = [agent.greedy(p) for p in probes]
    agent.restart_ties(11)
    assert [agent.greedy(p) for p in probes] == first
    assert first != second or len(set(first)) > 1


def test_evaluate_on_another_environment_goes_to_python(monkeypatch):
    import rewardc._training as training
    calls = []

    def fake(agent, env, episodes, seed, world, deterministic, observation, action):
        calls.append((agent, env, episodes, seed, world, deterministic, observation, action))
        return {"fake": True}

    monkeypatch.setattr(training, "_evaluate_python", fake, raising=False)
    agent, env = fruit()
    other = object()
    assert agent.evaluate(other, 3, seed=2, deterministic=False) == {"fake": True}
    mapping = {"x": "x"}
    assert agent.evaluate(env, 4, observation=mapping) == {"fake": True}
    assert agent.evaluate(env, 5, action=[0, 1, 2, 3]) == {"fake": True}
    assert calls == [(agent, other, 3, 2, None, False, None, None),
                     (agent, env, 4, None, None, True, mapping, None),
                     (agent, env, 5, None, None, True, None, [0, 1, 2, 3])]


def test_observe_scored_is_observe_with_the_spec_reward():
    spec = EXAMPLES / "gridworld.rwd"
    scored = rewardc.Agent(spec, seed=2)
    plain = rewardc.Agent(spec, seed=2)
    env = rewardc.Environment("gridworld", spec)
    assert scored.reads_previous  # became(): the reward reads the observation before
    obs, _ = env.reset(seed=0)
    a = scored.begin_episode(obs)
    assert plain.begin_episode(obs) == a
    total = 0.0
    for _ in range(500):
        next_obs, _, terminated, truncated, _ = env.step(a)
        expected = plain.spec_reward(next_obs, a, obs)
        b = plain.observe(next_obs, terminated, truncated)
        a, reward = scored._observe_scored(next_obs, terminated, truncated)
        assert reward == expected and a == b
        total += reward
        obs = next_obs
        if a is None:
            obs, _ = env.reset()
            a = scored.begin_episode(obs)
            plain.begin_episode(obs)
    assert total > 0
    assert np.array_equal(scored.q_values(obs), plain.q_values(obs))


def test_settings_properties():
    agent = rewardc.Agent(FRUIT, epsilon=0.25, gamma=0.95, alpha=0.5)
    assert (agent.epsilon, agent.gamma, agent.alpha) == (0.25, 0.95, 0.5)
    assert rewardc.Agent(FRUIT, alpha="1/n").alpha == "1/n"
    with pytest.raises(AttributeError):
        agent.epsilon = 0.3


def test_a_static_sensor_changed_mid_batch_names_the_row_and_leaves_lanes_consistent():
    agent = rewardc.Agent(FRUIT_RELABEL, learner="mean", relabel=True, gamma=0.99)
    env = rewardc.Environment("fruit", FRUIT_RELABEL)
    obs = probe_observations(env, 2)
    actions = agent.act(obs)
    moved = obs.copy()
    present = agent.slots.index("present[0]")
    moved[1, present] = 1 - moved[1, present]  # a fruit appears mid-episode: a broken promise
    with pytest.raises(RuntimeError, match=r"row 1: relabelling: the static sensor 'present\[0\]'"):
        agent.observe(obs, actions, moved, False)
    # Row 0 stepped; row 1's episode is abandoned, and a new one begins there.
    assert agent.steps == 1
    assert agent.in_episode
    assert agent.act(np.stack([moved[0], moved[1]])).shape == (2,)
