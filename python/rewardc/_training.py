"""Training a rewardc.Agent on any environment with Gymnasium's reset/step signatures, or on a
built-in one in C++ (docs/python.md, "Training")."""

from __future__ import annotations

import operator
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Union

import numpy as np

from . import _rewardc

Observation = Any
ObservationMap = Union[None, Callable[[Observation], Any], Mapping[str, Any]]


def _sensors(slots: List[str]) -> List[tuple]:
    """The sensors in declaration order with their slot counts, from the slot names."""
    sensors: List[list] = []
    for slot in slots:
        name = slot.split("[", 1)[0]
        if sensors and sensors[-1][0] == name:
            sensors[-1][1] += 1
        else:
            sensors.append([name, 1])
    return [tuple(s) for s in sensors]


def _describe(slots: List[str]) -> str:
    parts = []
    for name, count in _sensors(slots):
        parts.append(name if count == 1 else f"{name} ({count} slots)")
    return ", ".join(parts)


class GymAdapter:
    """An environment with Gymnasium's API seen in the spec's terms.

    `env` is any object with `reset(seed=...) -> (obs, info)` and
    `step(action) -> (obs, reward, terminated, truncated, info)`. `observation` maps the
    environment's observations to the spec's slots:

    - None: the observation already is the slots in the spec's order (an array or a
      sequence), or, for a dict observation, a dict whose keys are the sensors' names;
    - a callable: `observation(obs)` returns the slots in the spec's order;
    - a dict `{sensor: key_or_callable}`: for a dict observation, each sensor's value is
      `obs[key]` (or `callable(obs)`): a scalar, or a sequence of the sensor's slots, nested
      lists and arrays flattened in row-major order.

    The first observation is checked against the agent's layout, with an error that names
    the sensor that does not fit.
    """

    def __init__(self, env, agent: _rewardc.Agent, observation: ObservationMap = None):
        for method in ("reset", "step"):
            if not callable(getattr(env, method, None)):
                raise TypeError(
                    f"env: {type(env).__name__} has no {method}(); an environment needs "
                    "Gymnasium's reset(seed=...) and step(action)")
        self.env = env
        self.agent = agent
        self._slots = agent.slots
        self._sensors = _sensors(self._slots)
        if observation is not None and not callable(observation) and not isinstance(
                observation, Mapping):
            raise TypeError("observation: expected None, a callable or a dict of sensor names")
        if isinstance(observation, Mapping):
            names = [name for name, _ in self._sensors]
            unknown = [k for k in observation if k not in names]
            if unknown:
                raise ValueError(f"observation: {unknown[0]!r} is not a sensor of the spec "
                                 f"'{agent.task}'; its sensors are {', '.join(names)}")
            missing = [n for n in names if n not in observation]
            if missing:
                raise ValueError(f"observation: no mapping for the sensor {missing[0]!r}; "
                                 f"the spec '{agent.task}' senses {_describe(self._slots)}")
        self._map = observation
        self._checked = False
        space = getattr(env, "action_space", None)
        n = getattr(space, "n", None)
        if n is not None and int(n) != len(agent.actions):
            raise ValueError(
                f"env: its action space has {int(n)} actions; the spec '{agent.task}' declares "
                f"{len(agent.actions)} ({', '.join(agent.actions)})")

    def _from_dict(self, obs: Mapping, mapping: Mapping) -> np.ndarray:
        parts: List[np.ndarray] = []
        for name, count in self._sensors:
            source = mapping[name] if mapping is not None else name
            if callable(source):
                value = source(obs)
            else:
                if source not in obs:
                    raise ValueError(
                        f"sensor {name!r}: the observation has no key {source!r}; its keys are "
                        f"{', '.join(map(str, obs.keys()))}")
                value = obs[source]
            flat = np.asarray(value).reshape(-1)
            if flat.size != count:
                raise ValueError(f"sensor {name!r}: {flat.size} values; the spec declares "
                                 f"{count} slot{'s' if count != 1 else ''}")
            if flat.dtype.kind not in "biu":
                raise TypeError(f"sensor {name!r}: values of dtype {flat.dtype}; observations "
                                "are integers or bools")
            parts.append(flat)
        # int64 first: a value outside int32 must reach the domain check, not wrap around.
        return np.concatenate(parts).astype(np.int64)

    def slots_of(self, obs: Observation, where: str = "env.step()"):
        """The observation mapped to the spec's slots, as the mapping gives them (an array or a
        sequence). The first is checked against the layout here, with an error that says
        where it came from; the agent checks every one it is given."""
        try:
            if callable(self._map):
                slots = self._map(obs)
            elif isinstance(self._map, Mapping) or (self._map is None and isinstance(obs, Mapping)):
                slots = self._from_dict(obs, self._map)
            else:
                slots = obs
            if not self._checked:
                self.agent.check_observation(slots)
                self._checked = True
            return slots
        except (TypeError, ValueError) as e:
            raise type(e)(f"the observation from {where} does not fit the spec "
                          f"'{self.agent.task}' ({_describe(self._slots)}): {e}") from None

    def reset(self, seed: Optional[int] = None):
        obs, info = self.env.reset(seed=seed)
        return self.slots_of(obs, "env.reset()"), info

    def step(self, action: int):
        obs, reward, terminated, truncated, info = self.env.step(action)
        return self.slots_of(obs), float(reward), bool(terminated), bool(truncated), info


class _Progress:
    """One updating line on a terminal (stderr), erased at the end; silent otherwise."""

    def __init__(self, enabled: Optional[bool], steps: int):
        stream = sys.stderr
        tty = hasattr(stream, "isatty") and stream.isatty()
        self.enabled = tty if enabled is None else (bool(enabled) and tty)
        self.steps = max(steps, 1)
        self.last = 0.0
        self.shown = False

    def update(self, step: int, episodes: int, recent: float) -> None:
        now = time.monotonic()
        if now - self.last < 0.1:
            return
        self.last = now
        self.shown = True
        sys.stderr.write(f"\rrewardc.train: step {step}/{self.steps} "
                         f"({step * 100 // self.steps}%), {episodes} episodes, "
                         f"recent spec return {recent:.3f}\033[K")
        sys.stderr.flush()

    def finish(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def train(env, agent: _rewardc.Agent, steps: int, *, observation: ObservationMap = None,
          seed: Optional[int] = None, world: Optional[str] = None,
          progress: Optional[bool] = None) -> Dict[str, Any]:
    """Trains `agent` for `steps` steps on `env` and returns what the episodes earned.

    A built-in rewardc.Environment (without an observation mapping) trains in C++, exactly as
    `rewardc run` does; any other environment is stepped from Python through a GymAdapter.
    Either way each episode begins with `env.reset(seed=...)`: in a "fixed" world always
    `seed`, in a "random" one a seed mixed from `seed` and the agent's step count, as
    `rewardc run --world` draws them. `seed` defaults to the agent's, `world` to "fixed" for
    the built-in grid world and "random" otherwise. Every call starts a new episode; the one
    the steps end inside is left unfinished. `progress`: a progress line on a terminal
    (None: when stderr is one).

    Returns a dict: steps, episodes, and per finished episode its environment return
    (`returns`), spec return (`spec_returns`), length (`lengths`) and whether it terminated
    (`terminated`); `unfinished_steps`.
    """
    if isinstance(steps, bool) or not hasattr(steps, "__index__"):
        raise TypeError(f"steps: {steps!r} is a {type(steps).__name__}; expected an int")
    steps = operator.index(steps)
    if steps < 0:
        raise ValueError(f"steps {steps}: expected 0 or more")
    if isinstance(env, _rewardc.Environment) and observation is None:
        return agent._train_builtin(env, steps, seed, world, progress is not False)
    builtin_fixed = isinstance(env, _rewardc.Environment) and env.name in ("gridworld", "key_door")
    if world is None:
        world = "fixed" if builtin_fixed else "random"
    if world not in ("fixed", "random"):
        raise ValueError(f"world {world}: expected fixed or random")
    fixed = world == "fixed"
    if seed is None:
        seed = agent.seed
    elif isinstance(seed, bool) or not hasattr(seed, "__index__"):
        raise TypeError(f"seed: {seed!r} is not an int")
    seed = operator.index(seed)
    if not 0 <= seed < 2 ** 64:
        raise ValueError(f"seed {seed}: expected an int in 0 .. 2^64 - 1")
    adapter = env if isinstance(env, GymAdapter) else GymAdapter(env, agent, observation)
    bar = _Progress(progress, steps)
    returns: List[float] = []
    spec_returns: List[float] = []
    lengths: List[int] = []
    terminated_list: List[bool] = []
    start = agent.steps
    length = 0
    spec_return = 0.0
    env_return = 0.0
    action = None
    spec_reward = agent.spec_reward
    observe = agent.observe
    # The observation before each step, for a reward that reads it (prev, became): a new array
    # (check_observation copies), since an environment may change its own in place.
    keeps_previous = agent.reads_previous
    before = None
    try:
        for step in range(steps):
            if bar.enabled and (step & 1023) == 0:
                recent = spec_returns[-100:]
                bar.update(step, len(lengths), sum(recent) / len(recent) if recent else 0.0)
            if length == 0:
                obs, _ = adapter.reset(seed=_rewardc._training_seed(seed, agent.steps, fixed))
                action = agent.begin_episode(obs)
                if keeps_previous:
                    before = agent.check_observation(obs)
            obs, reward, terminated, truncated, _ = adapter.step(action)
            spec_return += spec_reward(obs, action, before)
            if keeps_previous:
                before = agent.check_observation(obs)
            env_return += reward
            length += 1
            action = observe(obs, terminated, truncated)
            if terminated or truncated:
                returns.append(env_return)
                spec_returns.append(spec_return)
                lengths.append(length)
                terminated_list.append(terminated)
                length = 0
                spec_return = 0.0
                env_return = 0.0
    finally:
        bar.finish()
        # Each call starts its own episodes: the one in progress (unfinished, or broken off by
        # an exception from the environment) is abandoned.
        agent.end_episode()
    return {
        "steps": agent.steps - start,
        "episodes": len(lengths),
        "returns": returns,
        "spec_returns": spec_returns,
        "lengths": lengths,
        "terminated": terminated_list,
        "unfinished_steps": length,
    }
