"""Gymnasium's habits in rewardc.train and rewardc.GymAdapter: an action mapping, an
observation mapping that reads info, reset options passed through, Discrete (scalar)
observations for a one-slot spec, and old-Gym environments refused with one clear TypeError.
The environments are small Gymnasium-style classes written here (Gymnasium is not needed)."""

import types

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"
MOVES = ("north", "south", "west", "east")  # the fruit world's up, down, left, right

# A one-slot spec: walk right along a line of five cells to the last.
LINE = """task line;
sensor pos : 0 .. 4;
action left, right;
reward = pos == 4;
terminates when pos == 4;
"""


def saved(agent, tmp_path, name):
    agent.save(tmp_path / name)
    return (tmp_path / name).read_bytes()


class NamedMoves:
    """The built-in fruit world taking its actions by name."""

    def __init__(self):
        self.env = rewardc.Environment("fruit", FRUIT)
        self.received = []

    def reset(self, seed=None, options=None):
        return self.env.reset(seed=seed)

    def step(self, action):
        self.received.append(action)
        return self.env.step(MOVES.index(action))


def test_an_action_mapping_trains_as_the_batch_path(tmp_path):
    batch = rewardc.Agent(FRUIT, epsilon=0.3, seed=5)
    expected = rewardc.train(rewardc.Environment("fruit", FRUIT), batch, 4000)
    for mapping in (list(MOVES), lambda a: MOVES[a]):
        env = NamedMoves()
        agent = rewardc.Agent(FRUIT, epsilon=0.3, seed=5)
        got = rewardc.train(env, agent, 4000, action=mapping)
        assert got["records"] == expected["records"]
        assert saved(agent, tmp_path, "a") == saved(batch, tmp_path, "b")
        assert len(env.received) == 4000 and set(env.received) == set(MOVES)
    # The adapter's own step maps too, and train takes the adapter with its mapping.
    agent = rewardc.Agent(FRUIT, epsilon=0.3, seed=5)
    adapter = rewardc.GymAdapter(NamedMoves(), agent, action=MOVES)
    adapter.reset(seed=0)
    adapter.step(3)
    assert adapter.env.received == ["east"]
    assert rewardc.train(adapter, agent, 4000)["records"] == expected["records"]
    with pytest.raises(ValueError, match="env is a GymAdapter, which maps them itself"):
        rewardc.train(adapter, agent, 10, action=MOVES)


def test_a_bad_action_mapping_is_refused():
    agent = rewardc.Agent(FRUIT)
    with pytest.raises(ValueError, match="action: 3 entries; the spec 'fruit' declares 4 actions"):
        rewardc.train(NamedMoves(), agent, 10, action=MOVES[:3])
    for bad in (5, "nsew", {0: "north"}):
        with pytest.raises(TypeError, match="action: expected None, a callable or a sequence"):
            rewardc.train(NamedMoves(), agent, 10, action=bad)
    assert agent.steps == 0

    class SixMoves(NamedMoves):
        action_space = types.SimpleNamespace(n=6)  # the environment has more actions than used

    assert rewardc.train(SixMoves(), agent, 10, action=MOVES)["steps"] == 10


class SlotsInInfo:
    """The built-in fruit world whose observation is an image-like placeholder; the slots come
    in info["slots"], so a mapping needs (obs, info)."""

    def __init__(self):
        self.env = rewardc.Environment("fruit", FRUIT)

    def reset(self, seed=None, options=None):
        obs, info = self.env.reset(seed=seed)
        return np.zeros((2, 2)), {"slots": obs}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return np.zeros((2, 2)), reward, terminated, truncated, {"slots": obs}


def test_an_observation_mapping_may_read_info(tmp_path):
    batch = rewardc.Agent(FRUIT, seed=2)
    expected = rewardc.train(rewardc.Environment("fruit", FRUIT), batch, 3000)
    agent = rewardc.Agent(FRUIT, seed=2)
    got = rewardc.train(SlotsInInfo(), agent, 3000, observation=lambda obs, info: info["slots"])
    assert got["records"] == expected["records"]
    assert saved(agent, tmp_path, "a") == saved(batch, tmp_path, "b")

    def from_info(obs, info, scale=1):  # a third parameter with a default: still (obs, info)
        return info["slots"]

    adapter = rewardc.GymAdapter(SlotsInInfo(), agent, observation=from_info)
    slots, _ = adapter.reset(seed=0)
    assert list(slots) == list(rewardc.Environment("fruit", FRUIT).reset(seed=0)[0])
    # One positional parameter: the observation alone, which does not fit.
    with pytest.raises(ValueError, match="env.reset\\(\\) does not fit the spec 'fruit'"):
        rewardc.train(SlotsInInfo(), agent, 10, observation=lambda obs: obs.reshape(-1))


def test_reset_options_are_passed_through():
    import sys
    sys.path.insert(0, str(EXAMPLES / "python"))
    from fruit_collection import OBSERVATION, FruitCollection

    seen = []

    class Recording(FruitCollection):
        def reset(self, seed=None, options=None):
            seen.append(options)
            return super().reset(seed=seed, options=options)

    options = {"fruit": [True] * 5 + [False] * 5, "position": (9, 9)}
    agent = rewardc.Agent(FRUIT, seed=1)
    result = rewardc.train(Recording(), agent, 2000, observation=OBSERVATION,
                           reset_options=options)
    assert len(seen) == result["episodes"] + 1 and all(o is options for o in seen)
    seen.clear()
    rewardc.train(Recording(), agent, 10, observation=OBSERVATION)
    assert seen == [None]  # without reset_options, reset gets no options

    adapter = rewardc.GymAdapter(Recording(), agent, OBSERVATION, reset_options=options)
    slots, _ = adapter.reset(seed=3)
    assert list(slots[:2]) == [9, 9] and list(slots[2:12]) == options["fruit"]
    slots, _ = adapter.reset(seed=3, options={"position": (0, 5)})  # a call's own options
    assert list(slots[:2]) == [0, 5]
    with pytest.raises(TypeError, match="reset_options: expected None or a dict"):
        rewardc.train(Recording(), agent, 10, observation=OBSERVATION, reset_options=[1])


class Line:
    """A Discrete observation: the position, a plain int (or a numpy one)."""

    def __init__(self, wrap=int):
        self.wrap = wrap
        self.action_space = types.SimpleNamespace(n=2)

    def reset(self, seed=None, options=None):
        self.rng = np.random.default_rng(seed)
        self.pos = int(self.rng.integers(4))
        self.t = 0
        return self.wrap(self.pos), {}

    def step(self, action):
        self.pos = max(0, min(4, self.pos + (1 if action == 1 else -1)))
        self.t += 1
        done = self.pos == 4
        return self.wrap(self.pos), float(done), done, self.t >= 50 and not done, {}


def test_discrete_observations_for_a_one_slot_spec(tmp_path):
    results, checkpoints = [], []
    for name, wrap in (("int", int), ("numpy", np.int64), ("list", lambda p: [p])):
        agent = rewardc.Agent(LINE, alpha=0.5, epsilon=0.2, seed=3)
        results.append(rewardc.train(Line(wrap), agent, 3000)["records"])
        checkpoints.append(saved(agent, tmp_path, name))
    assert results[0] == results[1] == results[2] and len(results[0]) > 10
    assert checkpoints[0] == checkpoints[1] == checkpoints[2]
    agent = rewardc.Agent(LINE, seed=3)
    rewardc.train(Line(), agent, 3000)
    evaluation = rewardc._training._evaluate_python(agent, Line(), 5)
    assert evaluation["terminated_rate"] == 1.0 and evaluation["mean_length"] <= 4
    assert agent.evaluate(Line(), 5) == evaluation  # Agent.evaluate takes any environment
    # A callable mapping may return a scalar too.
    agent = rewardc.Agent(LINE, alpha=0.5, epsilon=0.2, seed=3)
    assert rewardc.train(Line(), agent, 3000, observation=lambda o: o)["records"] == results[0]
    assert saved(agent, tmp_path, "mapped") == checkpoints[0]


def test_old_gym_environments_get_one_clear_error():
    agent = rewardc.Agent(FRUIT)

    class FourTuple(NamedMoves):
        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(MOVES.index(action))
            return obs, reward, terminated or truncated, info

    with pytest.raises(TypeError, match=r"env.step\(\) returned 4 values \(obs, reward, done, "
                                        r"info: old Gym's step\), not \(obs, reward, terminated, "
                                        r"truncated, info\): rewardc expects Gymnasium's API"):
        rewardc.train(FourTuple(), agent, 10, action=MOVES)
    assert agent.steps == 0 and not agent.in_episode

    class ObsOnlyReset(NamedMoves):
        def reset(self, seed=None):
            return self.env.reset(seed=seed)[0]

    with pytest.raises(TypeError, match=r"env.reset\(\) returned a ndarray, not \(obs, info\): "
                                        r"rewardc expects Gymnasium's API"):
        rewardc.train(ObsOnlyReset(), agent, 10, action=MOVES)

    class NoSeed(NamedMoves):
        def reset(self):
            return self.env.reset()

    with pytest.raises(TypeError, match=r"NoSeed.reset\(\) takes no seed=: rewardc expects"):
        rewardc.train(NoSeed(), agent, 10, action=MOVES)
    adapter = rewardc.GymAdapter(FourTuple(), agent, action=MOVES)
    adapter.reset(seed=0)
    with pytest.raises(TypeError, match="old Gym's step"):
        adapter.step(0)
    with pytest.raises(TypeError, match="old Gym"):
        rewardc._training._evaluate_python(agent, FourTuple(), 1, action=MOVES)
    assert agent.steps == 0 and not agent.in_episode


def test_numpy_scalars_from_the_environment(tmp_path):
    """A reward of np.float32 and ends of np.bool_, as numpy-based environments return them:
    the same training, and the records in Python floats and bools."""

    class NumpyScalars:
        def __init__(self):
            self.env = rewardc.Environment("fruit", FRUIT)

        def reset(self, seed=None, options=None):
            return self.env.reset(seed=seed)

        def step(self, action):
            obs, reward, terminated, truncated, info = self.env.step(action)
            return obs, np.float32(reward), np.bool_(terminated), np.bool_(truncated), info

    a, b = rewardc.Agent(FRUIT, seed=1), rewardc.Agent(FRUIT, seed=1)
    got = rewardc.train(NumpyScalars(), a, 3000)
    assert got == rewardc.train(rewardc.Environment("fruit", FRUIT), b, 3000)
    assert {type(r["return"]) for r in got["records"]} == {float}
    assert {type(r["terminated"]) for r in got["records"]} == {bool}
    assert saved(a, tmp_path, "a") == saved(b, tmp_path, "b")


def test_evaluate_takes_the_action_mapping():
    agent = rewardc.Agent(FRUIT, alpha=1, epsilon=0.3, seed=5)
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 20000)
    env = NamedMoves()
    got = agent.evaluate(env, 3, seed=2, world="fixed", action=MOVES)
    # The same greedy episodes as on the built-in world, with named actions sent to env.
    assert got == agent.evaluate(rewardc.Environment("fruit", FRUIT), 3, seed=2, world="fixed")
    assert env.received and set(env.received) <= set(MOVES)
