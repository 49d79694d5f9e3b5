"""The module used as a practitioner would, with type annotations: test_typing.py checks it with
`mypy --strict` against the package's stubs, and runs it, so that the stubs describe what the
module does. `python3 typed_usage.py SOURCE_DIR`."""

from __future__ import annotations

import copy
import pathlib
import pickle
import sys
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

import rewardc


class Corridor:
    """A Gymnasium-style environment in plain Python: walk right along a corridor of cells."""

    def __init__(self, cells: int) -> None:
        self.cells = cells
        self.x = 0

    def reset(self, *, seed: Optional[int] = None,
              options: Optional[Dict[str, Any]] = None) -> Tuple[List[int], Dict[str, Any]]:
        self.x = 0
        return [self.x], {}

    def step(self, action: int) -> Tuple[List[int], float, bool, bool, Dict[str, Any]]:
        self.x = max(0, min(self.cells - 1, self.x + (1 if action == 1 else -1)))
        done = self.x == self.cells - 1
        return [self.x], 1.0 if done else 0.0, done, False, {}


CORRIDOR = """task corridor;
const N = 5;
sensor x : 0 .. N - 1;
action left, right;
reward = if x == N - 1 then 1 else 0;
terminates when x == N - 1;
"""


def compiler(examples: pathlib.Path) -> None:
    spec = examples / "fruit.rwd"
    checked = rewardc.check(spec)
    slots: List[str] = checked["slots"]
    assert checked["task"] == "fruit" and slots
    reward: float = rewardc.evaluate(spec, {"eaten": [True, True, True]}, "up",
                                     previous={"eaten": [False, False, False]})
    assert reward == 3.0
    report: Dict[str, Any] = rewardc.analyze(spec, seed=1)
    assert report["modules"]
    header: str = rewardc.compile(spec, namespace="fruit_agent")
    assert "fruit_agent" in header
    try:
        rewardc.check("task t; sensor b : bool; action go; reward = c;")
    except rewardc.SpecError as e:
        first: rewardc.Diagnostic = e.diagnostics[0]
        assert first.line == 1 and first.severity == "error"
    else:
        raise AssertionError("no SpecError")


def builtin(examples: pathlib.Path, steps: int) -> None:
    spec = examples / "gridworld_latched.rwd"
    agent = rewardc.Agent(spec, {"N": 3}, alpha=1, epsilon=0.3, seed=1)
    env = rewardc.Environment("gridworld", spec, {"N": 3})
    result: Dict[str, Any] = rewardc.train(env, agent, steps, seed=2)
    returns: List[float] = result["returns"]
    assert result["steps"] == steps and len(returns) == result["episodes"]
    summary = agent.evaluate(env, 3)
    assert summary["episodes"] == 3
    obs, info = env.reset(seed=3)
    observation: NDArray[np.int32] = obs
    action: int = agent.greedy(observation)
    q: NDArray[np.float32] = agent.q_values(observation)
    assert q.shape == (len(agent.modules), len(agent.actions)) and 0 <= action < env.action_count
    names: List[str] = env.action_names
    assert names == agent.actions
    # A numpy integer is an action too (anything with __index__).
    _, reward, terminated, truncated, _ = env.step(np.int64(action))
    assert isinstance(reward, float) and isinstance(terminated, bool)


def by_hand(steps: int) -> None:
    """The loop train() runs, written out: begin_episode, then observe to each next state."""
    agent = rewardc.Agent(CORRIDOR, alpha=0.5, epsilon=0.2, seed=4, replay=1)
    passes: int = agent.replay
    assert passes == 1
    env = Corridor(5)
    episodes = 0
    obs, _ = env.reset(seed=0)
    action: Optional[int] = agent.begin_episode(obs)
    for _ in range(steps):
        assert action is not None
        obs, _, terminated, truncated, _ = env.step(action)
        action = agent.observe(obs, terminated, truncated)
        if action is None:
            episodes += 1
            obs, _ = env.reset()
            action = agent.begin_episode(obs)
    agent.end_episode()
    assert episodes > 0 and agent.steps == steps
    trained = rewardc.train(Corridor(5), agent, steps, observation=lambda o: o)
    assert trained["episodes"] > 0
    first: int = agent.act([0])
    assert first in (0, 1)


def batches(examples: pathlib.Path) -> None:
    """K observations at once (the batch forms): a 2-D array's results are typed Any (numpy's
    types do not say an array's ndim), a list of rows' precisely."""
    spec = examples / "gridworld_latched.rwd"
    agent = rewardc.Agent(spec, {"N": 3}, seed=5)
    env = rewardc.Environment("gridworld", spec, {"N": 3})
    rows = np.stack([env.reset(seed=s)[0] for s in range(4)])
    actions: NDArray[np.int32] = agent.act(rows)
    assert actions.shape == (4,)
    agent.restart_ties(1)  # greedy's ties from a restarted stream: the same calls agree
    greedy: NDArray[np.int32] = agent.greedy(rows)
    assert greedy.shape == (4,)
    q: NDArray[np.float32] = agent.q_values(rows)
    assert q.shape == (4, len(agent.modules), len(agent.actions))
    agent.end_episode()
    listed: List[NDArray[np.int32]] = [row for row in rows]
    agent.restart_ties(1)
    from_list: NDArray[np.int32] = agent.greedy(listed)
    assert (from_list == greedy).all()
    # K transitions, one per lane: -1 where a lane's episode ended.
    acted: NDArray[np.int32] = agent.act(listed)
    moved = np.stack([env.reset(seed=s)[0] for s in range(4)])
    following = agent.observe(rows, acted, moved, False)
    assert following.shape == (4,)
    agent.end_episode()
    lanes: int = agent.lanes
    assert lanes >= 4


def vectorized(examples: pathlib.Path, steps: int) -> None:
    """A built-in vector environment: Gymnasium's vector API, trained in C++."""
    spec = examples / "fruit.rwd"
    venv = rewardc.VectorEnvironment("fruit", spec, num_envs=4)
    obs, _ = venv.reset(seed=[1, 2, 3, 4])
    assert obs.shape == (venv.num_envs, len(venv.slot_names)) and venv.num_envs == 4
    space: rewardc.spaces.Discrete = venv.single_action_space
    n = int(space.n)
    assert n == venv.action_count and venv.is_vector_env
    batch: rewardc.spaces.MultiDiscrete = venv.action_space
    assert batch.contains(np.zeros(4, dtype=np.int64))
    obs, rewards, terminated, truncated, info = venv.step(np.zeros(4, dtype=np.int64) % n)
    typed_rewards: NDArray[np.float64] = rewards
    ended: NDArray[np.bool_] = terminated | truncated
    assert typed_rewards.shape == ended.shape == (4,) and isinstance(info, dict)
    frames: Optional[Tuple[str, ...]] = venv.render()
    assert frames is not None and len(frames) == 4
    agent = rewardc.Agent(spec, alpha=1, epsilon=0.3)
    result = rewardc.train(venv, agent, steps)
    assert result["steps"] >= steps


def gymnasium_conventions(examples: pathlib.Path) -> None:
    """Spaces, reset options, render, np_random on a built-in environment."""
    spec = examples / "fruit.rwd"
    env = rewardc.Environment("fruit", spec, render_mode="ansi")
    actions: rewardc.spaces.Discrete = env.action_space
    observations: Union[rewardc.spaces.MultiDiscrete, rewardc.spaces.Discrete] = (
        env.observation_space)
    obs, _ = env.reset(seed=7, options={})
    assert observations.contains(obs) and int(actions.n) == env.action_count
    actions.seed(1)
    sampled = actions.sample()
    assert actions.contains(sampled)
    env.step(sampled)
    frame: Optional[str] = env.render()
    assert frame is not None and "@" in frame
    draw: float = env.np_random.random()
    assert 0.0 <= draw < 1.0 and env.unwrapped is env
    env.close()
    quiet = rewardc.Environment("fruit", spec, render_mode=None)
    assert quiet.render() is None


def monitored(examples: pathlib.Path, steps: int) -> None:
    """train with a callback (early stopping) and periodic evaluation; evaluate deterministic and
    not, on a built-in environment and on a Python one; pickle and copies."""
    spec = examples / "fruit.rwd"
    agent = rewardc.Agent(spec, alpha=1, epsilon=0.3, seed=6)
    env = rewardc.Environment("fruit", spec)
    seen: List[int] = []

    def callback(info: Dict[str, Any]) -> Optional[bool]:
        if info["event"] == "episode":
            seen.append(int(info["record"]["length"]))
        return len(seen) < 3  # False: stop after the third episode

    result = rewardc.train(env, agent, steps, callback=callback,
                           eval_env=rewardc.Environment("fruit", spec), eval_every=steps // 2,
                           eval_episodes=2)
    assert result["stopped_early"] and len(result["records"]) == len(seen) == 3
    first = agent.evaluate(env, 2, deterministic=True)
    again = agent.evaluate(env, 2, deterministic=True)
    assert first == again
    explored: Dict[str, Any] = agent.evaluate(env, 2, seed=1, deterministic=False)
    assert explored["episodes"] == 2
    corridor = rewardc.Agent(CORRIDOR, alpha=0.5, epsilon=0.2, seed=4)
    rewardc.train(Corridor(5), corridor, steps)
    on_python = corridor.evaluate(Corridor(5), 2, world="fixed")
    assert on_python["mean_length"] >= 4.0
    clone: rewardc.Agent = pickle.loads(pickle.dumps(agent))
    assert clone.steps == agent.steps and not clone.in_episode
    assert copy.deepcopy(agent).table_entries == agent.table_entries
    env.reset(seed=3)
    env_copy: rewardc.Environment = copy.deepcopy(env)
    assert env_copy.step(0)[0].tolist() == env.step(0)[0].tolist()


def main(argv: List[str]) -> int:
    examples = pathlib.Path(argv[1] if len(argv) > 1 else ".") / "examples"
    compiler(examples)
    builtin(examples, 3000)
    by_hand(2000)
    batches(examples)
    vectorized(examples, 2000)
    gymnasium_conventions(examples)
    monitored(examples, 2000)
    print("typed usage ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
