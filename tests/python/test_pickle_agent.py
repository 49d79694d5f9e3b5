"""rewardc.Agent pickles and copies: the copy is an equal, independent agent (spec text and
name, defines, settings, tables, steps, merged modules, both streams), and training it goes on
bit for bit as training the original would, in another process too."""

import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"
GRID_ALL = EXAMPLES / "gridworld_all.rwd"


def probes(env, count=8):
    return np.stack([np.asarray(env.reset(seed=s)[0], dtype=np.int32) for s in range(count)])


def same_agent(a, b, env):
    """Everything observable agrees, bit for bit, and so does what each does next."""
    obs = probes(env)
    assert a.steps == b.steps
    assert a.q_values(obs).tobytes() == b.q_values(obs).tobytes()
    assert a.merged_modules == b.merged_modules
    assert (a.seed, a.epsilon, a.gamma, a.alpha, a.arbiter, a.learner, a.relabel, a.replay) == (
        b.seed, b.epsilon, b.gamma, b.alpha, b.arbiter, b.learner, b.relabel, b.replay)
    assert a.evaluate(env, 5) == b.evaluate(env, 5)
    # The tie stream and the exploration stream: greedy calls, then a short training.
    assert [a.greedy(o) for o in obs] == [b.greedy(o) for o in obs]
    ra = rewardc.train(env, a, 500)
    rb = rewardc.train(env, b, 500)
    assert ra == rb
    assert a.q_values(obs).tobytes() == b.q_values(obs).tobytes()


def train_in_worker(data, steps):
    """In a spawned process: the agent unpickled, trained on the built-in fruit world, pickled."""
    agent = pickle.loads(data)
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, steps)
    return pickle.dumps(agent)


def test_an_agent_trained_in_a_worker_process_equals_one_trained_at_home():
    env = rewardc.Environment("fruit", FRUIT)
    home = rewardc.Agent(FRUIT, seed=4, epsilon=0.2)
    rewardc.train(env, home, 3000)
    data = pickle.dumps(home)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        back = pickle.loads(pool.apply(train_in_worker, (data, 20000)))
    rewardc.train(env, home, 20000)
    same_agent(home, back, env)


@pytest.mark.parametrize("kwargs", [
    {},
    dict(learner="sarsa", arbiter="nearest_neighbor", alpha="1/n"),
    dict(merge="auto", warmup=0, loss_threshold=0.01),
    dict(replay=2),
], ids=["q", "sarsa", "merging", "replay"])
@pytest.mark.parametrize("how", ["pickle", "copy", "deepcopy"])
def test_a_copy_mid_training_goes_on_as_the_original(how, kwargs):
    env = rewardc.Environment("fruit", FRUIT)
    original = rewardc.Agent(FRUIT, seed=6, **kwargs)
    straight = rewardc.Agent(FRUIT, seed=6, **kwargs)
    rewardc.train(env, original, 1000)
    rewardc.train(env, straight, 1000)
    for o in probes(env):
        original.greedy(o)
        straight.greedy(o)
    twin = {"pickle": lambda a: pickle.loads(pickle.dumps(a)), "copy": copy.copy,
            "deepcopy": copy.deepcopy}[how](original)
    assert twin is not original
    rewardc.train(env, twin, 1000)
    rewardc.train(env, straight, 1000)
    # The original did not move with its copy.
    assert original.steps == 1000
    same_agent(twin, straight, env)
    assert twin.replay == kwargs.get("replay", 0)
    if "merge" in kwargs:
        assert twin.merged_modules


def test_the_copy_keeps_the_spec_name_and_defines_and_no_episode(tmp_path):
    spec = tmp_path / "grid.rwd"
    spec.write_text(GRID_ALL.read_text())

    class Three:
        """A number-like object pickle cannot carry (a local class): defines keep its value."""

        def __float__(self):
            return 3.0

    agent = rewardc.Agent(spec, {"N": Three()}, seed=2)
    env = rewardc.Environment("gridworld", spec, {"N": 3})
    obs, _ = env.reset(seed=0)
    agent.act(obs)
    assert agent.in_episode
    twin = pickle.loads(pickle.dumps(agent))
    assert not twin.in_episode and agent.in_episode
    assert twin.table_entries == agent.table_entries
    assert twin.slots == agent.slots
    # The source's name came along: the copy too refuses to overwrite its spec.
    spec.unlink()
    with pytest.raises(ValueError, match="is the input"):
        twin.save(spec)
    assert twin.report()["task"] == agent.report()["task"]


def test_a_state_of_something_else_is_refused():
    agent = rewardc.Agent(FRUIT)
    state = agent.__getstate__()

    def rebuild(state):
        fresh = rewardc.Agent.__new__(rewardc.Agent)
        fresh.__setstate__(state)
        return fresh

    assert rebuild(state).steps == 0
    # Replay is in the settings; a state pickled before replay has no such key, and its agent
    # did not replay.
    replaying = rewardc.Agent(FRUIT, replay=2).__getstate__()
    assert replaying[4]["replay"] == 2 and rebuild(replaying).replay == 2
    older = dict(replaying[4])
    del older["replay"]
    assert rebuild(tuple(replaying[:4]) + (older,) + tuple(replaying[5:])).replay == 0
    with pytest.raises(ValueError, match="not the state of this version's Agent"):
        rebuild((99,) + tuple(state[1:]))
    damaged = bytearray(state[5])
    damaged[-1] ^= 0xFF
    with pytest.raises(rewardc.CheckpointError, match="rewardc.Agent state.*corrupted"):
        rebuild(tuple(state[:5]) + (bytes(damaged),) + tuple(state[6:]))
    other = rewardc.Agent(EXAMPLES / "gridworld.rwd").__getstate__()
    with pytest.raises(rewardc.CheckpointError, match="another spec"):
        rebuild(tuple(state[:5]) + (other[5],) + tuple(state[6:]))
    # The state is the agent's copy: changing it changes no agent.
    state[4]["seed"] = 77
    assert agent.__getstate__()[4]["seed"] == 0


class LockedFruit:
    """A Python environment that holds a lock, which pickle refuses: it cannot go to a worker."""

    def __init__(self):
        import threading
        self.env = rewardc.Environment("fruit", FRUIT)
        self.lock = threading.Lock()

    def reset(self, seed=None, options=None):
        return self.env.reset(seed=seed)

    def step(self, action):
        return self.env.step(action)


def train_on_in_worker(agent, env, steps):
    rewardc.train(env, agent, steps)
    return agent


def test_an_unpicklable_environment_is_refused_by_name_and_the_agent_is_unchanged():
    agent = rewardc.Agent(FRUIT, seed=2)
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 1000)
    before = pickle.dumps(agent)
    with multiprocessing.get_context("spawn").Pool(1) as pool:
        with pytest.raises(TypeError, match="cannot pickle '_thread.lock' object"):
            pool.apply(train_on_in_worker, (agent, LockedFruit(), 1000))
        # The same call with a picklable environment trains there, as at home.
        back = pool.apply(train_on_in_worker, (agent, rewardc.Environment("fruit", FRUIT), 1000))
    assert pickle.dumps(agent) == before and agent.steps == 1000
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 1000)
    assert pickle.dumps(back) == pickle.dumps(agent)
