"""rewardc.train and rewardc.GymAdapter on environments written in Python: observation
mappings, the layout check on the first step, and training equal to the C++ batch path."""

import types

import numpy as np
import pytest

import rewardc
from conftest import EXAMPLES

FRUIT = EXAMPLES / "fruit.rwd"
MAPPING = {
    "x": lambda o: o["position"][0],
    "y": lambda o: o["position"][1],
    "present": "fruit",
    "eaten": "eaten",
}


class DictFruit:
    """The built-in fruit world with dict observations, not in the spec's slot order."""

    action_space = types.SimpleNamespace(n=4)

    def __init__(self, names=None):
        self.env = rewardc.Environment("fruit", FRUIT)
        self.names = names or {"present": "fruit", "eaten": "eaten"}

    def observation(self, obs):
        return {
            "eaten": [bool(v) for v in obs[12:22]],
            "position": (int(obs[0]), int(obs[1])),
            "fruit": np.array(obs[2:12], dtype=bool),
        }

    def reset(self, seed=None, options=None):
        obs, info = self.env.reset(seed=seed)
        return self.observation(obs), info

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self.observation(obs), reward, terminated, truncated, info


def trained_bytes(agent, tmp_path, name):
    path = tmp_path / name
    agent.save(path)
    return path.read_bytes()


def test_dict_mapping_trains_as_the_batch_path(tmp_path):
    batch = rewardc.Agent(FRUIT, alpha=1, epsilon=0.3, seed=7)
    expected = rewardc.train(rewardc.Environment("fruit", FRUIT), batch, 15000)
    mapped = rewardc.Agent(FRUIT, alpha=1, epsilon=0.3, seed=7)
    got = rewardc.train(DictFruit(), mapped, 15000, observation=MAPPING)
    assert got == expected
    assert trained_bytes(mapped, tmp_path, "a") == trained_bytes(batch, tmp_path, "b")
    assert got["episodes"] > 0
    assert sum(got["lengths"]) + got["unfinished_steps"] == 15000
    assert got["returns"] == [float(r) for r in got["returns"]]


def test_callable_mapping_and_names_as_keys(tmp_path):
    def slots(o):
        return [o["position"][0], o["position"][1], *o["fruit"], *o["eaten"]]

    a = rewardc.Agent(FRUIT, seed=1)
    ra = rewardc.train(DictFruit(), a, 3000, observation=slots)

    class Named(DictFruit):
        def observation(self, obs):
            return {"x": obs[0], "y": obs[1], "present": obs[2:12], "eaten": obs[12:22]}

    b = rewardc.Agent(FRUIT, seed=1)
    rb = rewardc.train(Named(), b, 3000)  # a dict observation keyed by the sensors' names
    assert ra == rb
    assert trained_bytes(a, tmp_path, "a") == trained_bytes(b, tmp_path, "b")


def test_the_first_observation_is_checked_against_the_spec():
    agent = rewardc.Agent(FRUIT)
    short = dict(MAPPING, present=lambda o: o["fruit"][:5])
    with pytest.raises(ValueError, match="env.reset\\(\\) does not fit the spec 'fruit'.*sensor "
                                         "'present': 5 values; the spec declares 10 slots"):
        rewardc.train(DictFruit(), agent, 10, observation=short)
    with pytest.raises(ValueError, match="sensor 'present': the observation has no key 'fruits'"):
        rewardc.train(DictFruit(), agent, 10, observation=dict(MAPPING, present="fruits"))
    with pytest.raises(ValueError, match="obs: 3 values; the spec has 22 slots"):
        rewardc.train(DictFruit(), agent, 10, observation=lambda o: [0, 0, 0])
    with pytest.raises(ValueError, match=r"\(x\): 12 is outside the slot's domain 0 .. 9"):
        rewardc.train(DictFruit(), agent, 10, observation=dict(MAPPING, x=lambda o: 12))
    with pytest.raises(TypeError, match="sensor 'x': values of dtype float64"):
        rewardc.train(DictFruit(), agent, 10, observation=dict(MAPPING, x=lambda o: 1.5))
    with pytest.raises(ValueError, match="'z' is not a sensor of the spec 'fruit'"):
        rewardc.GymAdapter(DictFruit(), agent, dict(MAPPING, z="z"))
    with pytest.raises(ValueError, match="no mapping for the sensor 'eaten'"):
        rewardc.GymAdapter(DictFruit(), agent, {k: MAPPING[k] for k in ("x", "y", "present")})
    with pytest.raises(TypeError, match="observation: expected None, a callable or a dict"):
        rewardc.GymAdapter(DictFruit(), agent, 3)
    assert agent.steps == 0  # nothing learnt from a refused observation


def test_environments_that_do_not_fit_are_refused():
    agent = rewardc.Agent(FRUIT)

    class FiveActions(DictFruit):
        action_space = types.SimpleNamespace(n=5)

    with pytest.raises(ValueError, match="action space has 5 actions; the spec 'fruit' declares 4"):
        rewardc.train(FiveActions(), agent, 10, observation=MAPPING)
    with pytest.raises(TypeError, match="has no step\\(\\)"):
        rewardc.train(types.SimpleNamespace(reset=lambda seed=None: None), agent, 10)
    with pytest.raises(ValueError, match="steps -1: expected 0 or more"):
        rewardc.train(DictFruit(), agent, -1, observation=MAPPING)
    for steps in (1.5, True, "10"):
        with pytest.raises(TypeError, match="steps: .* expected an int"):
            rewardc.train(DictFruit(), agent, steps, observation=MAPPING)
    assert rewardc.train(DictFruit(), agent, np.int64(10), observation=MAPPING)["steps"] == 10
    for train_env, kwargs in ((rewardc.Environment("fruit", FRUIT), {}),
                              (DictFruit(), {"observation": MAPPING})):
        with pytest.raises(ValueError, match="seed -1: expected an int in 0 .. 2\\^64 - 1"):
            rewardc.train(train_env, agent, 10, seed=-1, **kwargs)
        with pytest.raises(TypeError, match="seed: 0.5 is not an int"):
            rewardc.train(train_env, agent, 10, seed=0.5, **kwargs)
    with pytest.raises(ValueError, match="world sometimes: expected fixed or random"):
        rewardc.train(DictFruit(), agent, 10, observation=MAPPING, world="sometimes")
    with pytest.raises(ValueError, match="world sometimes: expected fixed or random"):
        rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 10, world="sometimes")


def test_an_action_the_environment_refuses_surfaces():
    agent = rewardc.Agent(FRUIT)

    class Broken(DictFruit):
        def step(self, action):
            raise RuntimeError("the simulator crashed")

    with pytest.raises(RuntimeError, match="the simulator crashed"):
        rewardc.train(Broken(), agent, 10, observation=MAPPING)
    assert not agent.in_episode


def test_seeding_follows_the_world():
    seeds = []

    class Recording(DictFruit):
        def reset(self, seed=None, options=None):
            seeds.append(seed)
            return super().reset(seed=seed)

    agent = rewardc.Agent(FRUIT, seed=11)
    rewardc.train(Recording(), agent, 2000, observation=MAPPING, world="fixed")
    assert len(seeds) > 1 and set(seeds) == {11}
    seeds.clear()
    rewardc.train(Recording(), agent, 2000, observation=MAPPING)
    assert len(set(seeds)) == len(seeds) > 1  # random: a new seed per episode
    seeds.clear()
    rewardc.train(Recording(), agent, 1000, observation=MAPPING, world="fixed", seed=3)
    assert set(seeds) == {3}


def test_no_progress_line_off_a_terminal(capfd):
    agent = rewardc.Agent(FRUIT)
    rewardc.train(DictFruit(), agent, 3000, observation=MAPPING, progress=True)
    rewardc.train(rewardc.Environment("fruit", FRUIT), agent, 3000, progress=True)
    out, err = capfd.readouterr()
    assert out == "" and err == ""


def test_progress_line_on_a_terminal():
    """On a terminal (a pseudo-terminal here) both paths show the updating line and erase it."""
    import os
    import pty
    import subprocess
    import sys

    script = (
        "import rewardc, sys\n"
        "sys.path.insert(0, %r)\n"
        "from test_training import DictFruit, MAPPING\n"
        "spec = %r\n"
        "rewardc.train(rewardc.Environment('fruit', spec), rewardc.Agent(spec), 100000)\n"
        "sys.stderr.write('|between|')\n"
        "rewardc.train(DictFruit(), rewardc.Agent(spec), 5000, observation=MAPPING)\n"
    ) % (os.path.dirname(__file__), str(FRUIT))
    leader, follower = pty.openpty()
    process = subprocess.Popen([sys.executable, "-c", script], stderr=follower,
                               stdout=subprocess.DEVNULL)
    os.close(follower)
    output = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:
            break
        if not chunk:
            break
        output += chunk
    assert process.wait() == 0, output.decode(errors="replace")
    os.close(leader)
    batch, python = output.decode().split("|between|")
    for part in (batch, python):
        assert "\rrewardc.train: step " in part and "recent spec return" in part
        assert part.endswith("\r\033[K")  # erased at the end
        # The environment's return beside the spec's, on both paths.
        assert "episodes, recent return " in part and ", recent spec return " in part


def test_ctrl_c_stops_the_batch_path():
    """SIGINT during a long C++ training raises KeyboardInterrupt soon, the agent keeping its
    steps and no episode in progress."""
    import signal
    import subprocess
    import sys
    import time

    script = (
        "import rewardc, sys\n"
        "spec = %r\n"
        "agent = rewardc.Agent(spec)\n"
        "env = rewardc.Environment('fruit', spec)\n"
        "print('ready', flush=True)\n"
        "try:\n"
        "    rewardc.train(env, agent, 10 ** 12)\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted', agent.steps, agent.in_episode, flush=True)\n"
    ) % str(FRUIT)
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    assert process.stdout.readline() == "ready\n"
    time.sleep(0.5)
    sent = time.monotonic()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    assert time.monotonic() - sent < 30, "the interrupt took too long"
    assert process.returncode == 0, err
    words = out.split()
    assert words[0] == "interrupted" and int(words[1]) > 0 and words[2] == "False"
