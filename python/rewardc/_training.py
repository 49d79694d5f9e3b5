"""Training a rewardc.Agent on any environment with Gymnasium's reset/step signatures, or on a
built-in one in C++; greedy evaluation on any such environment (docs/python.md, "Training")."""

from __future__ import annotations

import inspect
import itertools
import operator
import re
import sys
import time
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Union

import numpy as np

from . import _rewardc

_VectorEnvironment = _rewardc.VectorEnvironment

Observation = Any
ObservationMap = Union[None, Callable[..., Any], Mapping[str, Any]]
ActionMap = Union[None, Callable[[int], Any], Sequence[Any]]

# Gymnasium's API in one line, for the errors that old-Gym environments get.
_EXPECTED_API = ("rewardc expects Gymnasium's API: reset(seed=..., options=...) -> (obs, info) "
                 "and step(action) -> (obs, reward, terminated, truncated, info); an old Gym "
                 "environment (gym < 0.26) needs a compatibility wrapper "
                 "(gymnasium.wrappers.EnvCompatibility, or shimmy's)")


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


def _takes_info(function: Callable) -> bool:
    """Whether an observation mapping takes (obs, info): two or more positional parameters
    without defaults. A callable whose signature cannot be read takes obs alone."""
    try:
        parameters = inspect.signature(function).parameters.values()
    except (TypeError, ValueError):
        return False
    positional = (inspect.Parameter.POSITIONAL_ONLY, inspect.Parameter.POSITIONAL_OR_KEYWORD)
    required = [p for p in parameters if p.kind in positional and p.default is p.empty]
    return len(required) >= 2


def _accepts_keyword(function: Callable, name: str) -> bool:
    try:
        parameters = inspect.signature(function).parameters
    except (TypeError, ValueError):
        return True  # a builtin without a readable signature: assume Gymnasium's
    return name in parameters or any(p.kind is inspect.Parameter.VAR_KEYWORD
                                     for p in parameters.values())


def _scalar(value) -> bool:
    """A Discrete observation: a Python or numpy integer (or bool), not a sequence."""
    return np.ndim(value) == 0 and not isinstance(value, (str, bytes, Mapping))


def _one(value):
    return (value,)


def _check_reset(result, where: str = "env.reset()"):
    if not (isinstance(result, tuple) and len(result) == 2 and isinstance(result[1], Mapping)):
        raise TypeError(f"{where} returned {_what(result)}, not (obs, info): {_EXPECTED_API}")
    return result


def _check_step(result, where: str = "env.step()"):
    if not (isinstance(result, tuple) and len(result) == 5):
        if isinstance(result, tuple) and len(result) == 4:
            got = "4 values (obs, reward, done, info: old Gym's step)"
        else:
            got = _what(result)
        raise TypeError(f"{where} returned {got}, not (obs, reward, terminated, truncated, "
                        f"info): {_EXPECTED_API}")
    return result


def _what(value) -> str:
    if isinstance(value, tuple):
        return f"a tuple of {len(value)} values"
    return f"a {type(value).__name__}"


def _action_map(action: ActionMap, agent: _rewardc.Agent) -> Optional[Callable[[int], Any]]:
    """None, or a function from the agent's action index to the environment's action."""
    if action is None:
        return None
    if callable(action):
        return action
    if isinstance(action, (str, bytes, Mapping)) or not hasattr(action, "__getitem__") \
            or not hasattr(action, "__len__"):
        raise TypeError("action: expected None, a callable or a sequence of the environment's "
                        "actions, one per action of the spec")
    if len(action) != len(agent.actions):
        raise ValueError(f"action: {len(action)} entries; the spec '{agent.task}' declares "
                         f"{len(agent.actions)} actions ({', '.join(agent.actions)})")
    return tuple(action).__getitem__


class GymAdapter:
    """An environment with Gymnasium's API seen in the spec's terms.

    `env` is any object with `reset(seed=..., options=...) -> (obs, info)` and
    `step(action) -> (obs, reward, terminated, truncated, info)` (an old-Gym environment, with
    a 4-tuple step or an obs-only reset, is refused with a TypeError saying so).
    `observation` maps the environment's observations to the spec's slots:

    - None: the observation already is the slots in the spec's order (an array or a
      sequence; a scalar int, a Discrete observation, for a spec of one slot), or, for a
      dict observation, a dict whose keys are the sensors' names;
    - a callable: `observation(obs)` returns the slots in the spec's order; a callable of two
      positional parameters is called `observation(obs, info)`;
    - a dict `{sensor: key_or_callable}`: for a dict observation, each sensor's value is
      `obs[key]` (or `callable(obs)`): a scalar, or a sequence of the sensor's slots, nested
      lists and arrays flattened in row-major order.

    `action` maps the agent's action index to the environment's action: a callable, or a
    sequence with one entry per action of the spec (None: the index itself).
    `reset_options` is passed to every `env.reset` as `options=` (None: not passed).

    The first observation is checked against the agent's layout, with an error that names
    the sensor that does not fit.
    """

    def __init__(self, env, agent: _rewardc.Agent, observation: ObservationMap = None,
                 action: ActionMap = None, reset_options: Optional[Mapping] = None):
        for method in ("reset", "step"):
            if not callable(getattr(env, method, None)):
                raise TypeError(
                    f"env: {type(env).__name__} has no {method}(); an environment needs "
                    "Gymnasium's reset(seed=...) and step(action)")
        if not _accepts_keyword(env.reset, "seed"):
            raise TypeError(f"env: {type(env).__name__}.reset() takes no seed=: "
                            f"{_EXPECTED_API}")
        if reset_options is not None and not isinstance(reset_options, Mapping):
            raise TypeError("reset_options: expected None or a dict")
        self.env = env
        self.agent = agent
        self.reset_options = reset_options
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
        self._with_info = callable(observation) and not isinstance(observation, Mapping) \
            and _takes_info(observation)
        self._action = _action_map(action, agent)
        # Decided by the first observation: how each one is mapped (see _mappers).
        self._map1: Optional[Callable] = None
        self._map2: Optional[Callable] = None
        self._checked = False
        space = getattr(env, "action_space", None)
        n = getattr(space, "n", None)
        if action is None and n is not None and int(n) != len(agent.actions):
            raise ValueError(
                f"env: its action space has {int(n)} actions; the spec '{agent.task}' declares "
                f"{len(agent.actions)} ({', '.join(agent.actions)})")

    def _from_dict(self, obs: Mapping, mapping: Optional[Mapping] = None) -> np.ndarray:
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

    def _dict_plan(self, obs: Mapping, mapping: Optional[Mapping]) -> Callable:
        """A fast mapping of dict observations shaped as `obs` (already checked by
        _from_dict): a list of the slots' values, each sensor read as its first value was
        (a scalar appended, a flat sequence extended, an array's values listed). The agent
        checks every observation it is given (length, types, domains)."""
        plan = []
        for name, count in self._sensors:
            source = mapping[name] if mapping is not None else name
            get = source if callable(source) else operator.itemgetter(source)
            value = get(obs)
            if np.ndim(value) == 0:
                kind = 0  # a scalar
            elif isinstance(value, np.ndarray):
                kind = 1 if value.ndim == 1 else 3
            elif isinstance(value, (list, tuple)) and all(np.ndim(v) == 0 for v in value):
                kind = 2  # a flat sequence of scalars
            else:
                kind = 3  # nested: flattened by numpy
            plan.append((get, kind))
        plan = tuple(plan)

        def slots(o):
            out: List[Any] = []
            for get, kind in plan:
                value = get(o)
                if kind == 0:
                    out.append(value)
                elif kind == 1:
                    out.extend(value.tolist())
                elif kind == 2:
                    out.extend(value)
                else:
                    out.extend(np.asarray(value).reshape(-1).tolist())
            return out

        return slots

    def _decide(self, obs, info):
        """The mapping of every observation, decided on the first: (map1, map2), at most one
        of them a function, map1 called with obs, map2 with (obs, info); both None when the
        observation is the slots already."""
        one_slot = len(self._slots) == 1
        m = self._map
        if callable(m) and not isinstance(m, Mapping):
            if self._with_info:
                if one_slot and _scalar(m(obs, info)):
                    return None, lambda o, i: (m(o, i),)
                return None, m
            if one_slot and _scalar(m(obs)):
                return lambda o: (m(o),), None
            return m, None
        if isinstance(m, Mapping) or (m is None and isinstance(obs, Mapping)):
            self._from_dict(obs, m)  # the first observation checked, with its sensors named
            return self._dict_plan(obs, m), None
        if one_slot and _scalar(obs):
            return _one, None  # a Discrete observation: the one slot's value
        return None, None

    def _first(self, obs, info, where: str):
        """Maps the first observation, checks it against the layout (an error that says where
        it came from) and fixes how the later ones are mapped."""
        try:
            map1, map2 = self._decide(obs, info)
            slots = map1(obs) if map1 is not None else map2(obs, info) if map2 is not None \
                else obs
            self.agent.check_observation(slots)
        except (TypeError, ValueError) as e:
            raise type(e)(f"the observation from {where} does not fit the spec "
                          f"'{self.agent.task}' ({_describe(self._slots)}): {e}") from None
        self._map1, self._map2 = map1, map2
        self._checked = True
        return slots

    def slots_of(self, obs: Observation, where: str = "env.step()", info: Optional[Mapping] = None):
        """The observation mapped to the spec's slots, as the mapping gives them (an array or a
        sequence). The first is checked against the layout here, with an error that says
        where it came from; the agent checks every one it is given."""
        if not self._checked:
            return self._first(obs, {} if info is None else info, where)
        if self._map1 is not None:
            return self._map1(obs)
        if self._map2 is not None:
            return self._map2(obs, {} if info is None else info)
        return obs

    def env_action(self, action: int):
        """The environment's action for the agent's action index `action`."""
        return action if self._action is None else self._action(action)

    def reset(self, seed: Optional[int] = None, options: Optional[Mapping] = None):
        """Resets the environment and returns (slots, info): the first observation mapped to
        the spec's slots (as slots_of gives them) and the environment's info dict.

        Calls `env.reset(seed=seed, options=options)`; `options` (a dict) defaults to the
        adapter's reset_options, and without either is not passed. Raises TypeError when
        env.reset does not return Gymnasium's (obs, info) (an old-Gym reset returns obs
        alone), and TypeError or ValueError, naming the sensor, when the first observation
        does not fit the spec."""
        if options is None:
            options = self.reset_options
        if options is None:
            result = self.env.reset(seed=seed)
        else:
            result = self.env.reset(seed=seed, options=options)
        obs, info = _check_reset(result)
        return self.slots_of(obs, "env.reset()", info), info

    def step(self, action: int):
        """Steps the environment with the agent's action index `action` (mapped to the
        environment's action by the adapter's action mapping) and returns (slots, reward,
        terminated, truncated, info): the next observation mapped to the spec's slots, the
        environment's reward as a float, the two ends as bools and its info dict.

        Raises TypeError when env.step does not return Gymnasium's 5 values (an old-Gym step
        returns 4: obs, reward, done, info)."""
        obs, reward, terminated, truncated, info = _check_step(
            self.env.step(self.env_action(action)))
        return self.slots_of(obs, "env.step()", info), float(reward), bool(terminated), \
            bool(truncated), info


class _Progress:
    """One updating line on a terminal (stderr), erased at the end; silent otherwise."""

    def __init__(self, enabled: Optional[bool], steps: int):
        stream = sys.stderr
        tty = hasattr(stream, "isatty") and stream.isatty()
        self.enabled = tty if enabled is None else (bool(enabled) and tty)
        self.steps = max(steps, 1)
        self.last = 0.0
        self.shown = False

    def update(self, step: int, records: List[dict]) -> None:
        now = time.monotonic()
        if now - self.last < 0.1:
            return
        self.last = now
        self.shown = True
        recent = records[-100:]
        n = max(len(recent), 1)
        env_return = sum(r["return"] for r in recent) / n
        spec_return = sum(r["spec_return"] for r in recent) / n
        sys.stderr.write(f"\rrewardc.train: step {step}/{self.steps} "
                         f"({step * 100 // self.steps}%), {len(records)} episodes, "
                         f"recent return {env_return:.3f}, recent spec return "
                         f"{spec_return:.3f}\033[K")
        sys.stderr.flush()

    def finish(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


def _steps_argument(steps) -> int:
    if isinstance(steps, bool) or not hasattr(steps, "__index__"):
        raise TypeError(f"steps: {steps!r} is a {type(steps).__name__}; expected an int")
    steps = operator.index(steps)
    if steps < 0:
        raise ValueError(f"steps {steps}: expected 0 or more")
    return steps


def _seed_argument(seed, agent) -> int:
    if seed is None:
        return agent.seed
    if isinstance(seed, bool) or not hasattr(seed, "__index__"):
        raise TypeError(f"seed: {seed!r} is not an int")
    seed = operator.index(seed)
    if not 0 <= seed < 2 ** 64:
        raise ValueError(f"seed {seed}: expected an int in 0 .. 2^64 - 1")
    return seed


def _world_argument(world, env) -> bool:
    """Whether the world is fixed: by default for the built-in grid world and keys and
    doors, random for everything else."""
    if world is None:
        builtin = (_rewardc.Environment,) + ((_VectorEnvironment,) if _VectorEnvironment else ())
        return isinstance(env, builtin) and env.name in ("gridworld", "key_door")
    if world not in ("fixed", "random"):
        raise ValueError(f"world {world}: expected fixed or random")
    return world == "fixed"


def _result(steps_made: int, records: List[dict], unfinished: int, evaluations: List[dict],
            stopped: bool) -> Dict[str, Any]:
    return _result_of_lists(steps_made, records, [r["return"] for r in records],
                            [r["spec_return"] for r in records], [r["length"] for r in records],
                            [r["terminated"] for r in records], unfinished, evaluations, stopped)


def _result_of_lists(steps_made: int, records: List[dict], returns: List[float],
                     spec_returns: List[float], lengths: List[int], terminated: List[bool],
                     unfinished: int, evaluations: List[dict], stopped: bool) -> Dict[str, Any]:
    return {
        "steps": steps_made,
        "episodes": len(records),
        "returns": returns,
        "spec_returns": spec_returns,
        "lengths": lengths,
        "terminated": terminated,
        "unfinished_steps": unfinished,
        "records": records,
        "evaluations": evaluations,
        "stopped_early": stopped,
        "stopped_at": steps_made if stopped else None,
    }


def _result_of_cpp(result: Dict[str, Any]) -> Dict[str, Any]:
    """train's result from the C++ path's: its lists and records as they are."""
    return _result_of_lists(result["steps"], result["records"], result["returns"],
                            result["spec_returns"], result["lengths"], result["terminated"],
                            result["unfinished_steps"], [], False)


def _count_argument(name: str, value) -> int:
    if isinstance(value, bool) or not hasattr(value, "__index__"):
        raise TypeError(f"{name}: {value!r} is a {type(value).__name__}; expected an int")
    value = operator.index(value)
    if value < 1:
        raise ValueError(f"{name} {value}: expected an int, 1 or more")
    return value


class _Monitor:
    """The callback and the periodic evaluation of one train call."""

    def __init__(self, agent, env, steps, callback, eval_env, eval_every, eval_episodes,
                 observation, action):
        if callback is not None and not callable(callback):
            raise TypeError("callback: expected None or a callable taking one dict")
        if (eval_env is None) != (eval_every is None):
            raise ValueError("eval_env and eval_every: give both (evaluate eval_env every "
                             "eval_every steps) or neither")
        if eval_env is not None:
            if eval_env is env:
                raise ValueError("eval_env: the training environment itself; an evaluation "
                                 "would reset its episode in progress: give another instance")
            eval_every = _count_argument("eval_every", eval_every)
            eval_episodes = _count_argument("eval_episodes", eval_episodes)
        self.agent, self.env, self.steps = agent, env, steps
        self.callback = callback
        self.eval_env, self.eval_every = eval_env, eval_every
        self.eval_episodes = eval_episodes
        self.observation, self.action = observation, action
        self.evaluations: List[dict] = []
        self.records: List[dict] = []
        self.stopped = False

    @property
    def active(self) -> bool:
        return self.callback is not None or self.eval_env is not None

    def next_evaluation(self, made: int) -> int:
        """The step count (steps made in this call) of the next evaluation, or -1."""
        if self.eval_env is None:
            return -1
        return (made // self.eval_every + 1) * self.eval_every

    def _call(self, event: str, made: int, **what) -> bool:
        """Calls the callback; False when it asks to stop."""
        if self.callback is None:
            return True
        info = {"event": event, "step": made, "steps": self.steps, "agent": self.agent,
                "env": self.env, "episodes": len(self.records), "records": self.records,
                "evaluations": self.evaluations, "record": None, "evaluation": None}
        info.update(what)
        if self.callback(info) is False:
            self.stopped = True
            return False
        return True

    def episode(self, made: int, record: dict) -> bool:
        self.records.append(record)
        return self._call("episode", made, record=record)

    def evaluate(self, made: int) -> bool:
        evaluation = _evaluate(self.agent, self.eval_env, self.eval_episodes, self.observation,
                               self.action)
        evaluation = dict(step=made, **evaluation)
        self.evaluations.append(evaluation)
        return self._call("evaluation", made, evaluation=evaluation)


def _evaluate(agent, env, episodes, observation=None, action=None):
    """agent.evaluate in C++ on a built-in environment read as it is; else the Python one."""
    if isinstance(env, _rewardc.Environment) and observation is None and action is None:
        return agent.evaluate(env, episodes)
    return _evaluate_python(agent, env, episodes, None, None, True, observation, action)


def train(env, agent: _rewardc.Agent, steps: int, *, observation: ObservationMap = None,
          action: ActionMap = None, seed: Optional[int] = None, world: Optional[str] = None,
          progress: Optional[bool] = None, callback: Optional[Callable[[dict], Any]] = None,
          eval_env=None, eval_every: Optional[int] = None, eval_episodes: int = 10,
          reset_options: Optional[Mapping] = None) -> Dict[str, Any]:
    """Trains `agent` for `steps` steps on `env` and returns what the episodes earned.

    A built-in rewardc.Environment (without an observation or action mapping, callback or
    evaluation) trains in C++, exactly as `rewardc run` does; any other environment, or a
    built-in one with any of those, is stepped from Python through a GymAdapter (the same
    loop: on a built-in environment the same training, bit for bit, only slower). A
    Gymnasium-style vector environment (`num_envs`, batched reset/step with same-step
    autoreset) trains one agent on all its sub-environments, one lane each; a built-in
    rewardc.VectorEnvironment in C++.

    Each episode begins with `env.reset(seed=...)` (and `options=reset_options` when given):
    in a "fixed" world always `seed`, in a "random" one a seed mixed from `seed` and the
    agent's step count, as `rewardc run --world` draws them. `seed` defaults to the agent's,
    `world` to "fixed" for the built-in grid world and keys and doors and "random" otherwise.
    Every call starts a new episode; the one the steps end inside is left unfinished.
    `progress`: a progress line on a terminal (None: when stderr is one).

    `callback(info)` is called after every finished episode (info["event"] == "episode",
    info["record"] its record) and after every evaluation ("evaluation",
    info["evaluation"]); info also holds "step" (steps made in this call), "steps",
    "episodes", "records", "evaluations", "agent" and "env". Returning False stops the
    training there. `eval_env` is evaluated (greedy, `eval_episodes` episodes, through the
    same mappings) after every `eval_every` steps.

    Returns a dict: steps, episodes, per finished episode its environment return
    (`returns`), spec return (`spec_returns`), length (`lengths`) and whether it terminated
    (`terminated`), the same as `records` (one dict per episode: step, length, return,
    spec_return, terminated); `unfinished_steps`; `evaluations` (dicts: step and what
    evaluate returns); `stopped_early` and `stopped_at` (the step count, or None).
    """
    steps = _steps_argument(steps)
    monitor = _Monitor(agent, env, steps, callback, eval_env, eval_every, eval_episodes,
                       observation, action)
    if isinstance(env, _rewardc.Environment) and observation is None and action is None \
            and reset_options is None and not monitor.active:
        return _result_of_cpp(agent._train_builtin(env, steps, seed, world, progress is not False))
    if isinstance(env, _VectorEnvironment) and observation is None and action is None \
            and reset_options is None and not monitor.active:
        # C++ lockstep training of lanes 0 .. K-1 (Agent._train_vector, the agent's episode
        # lanes), seeds and worlds as _train_builtin takes them.
        return _result_of_cpp(agent._train_vector(env, steps, seed, world, progress is not False))
    fixed = _world_argument(world, env)
    seed = _seed_argument(seed, agent)
    if not isinstance(env, GymAdapter) and hasattr(env, "num_envs"):
        return _train_vector(env, agent, steps, observation, action, seed, fixed, progress,
                             monitor, reset_options)
    if isinstance(env, GymAdapter):
        if observation is not None or action is not None:
            raise ValueError("observation, action: env is a GymAdapter, which maps them "
                             "itself; give the mappings to the adapter")
        adapter = env
        if reset_options is None:
            reset_options = adapter.reset_options
    else:
        adapter = GymAdapter(env, agent, observation, action, reset_options)
    return _train_python(adapter, agent, steps, seed, fixed, progress, monitor, reset_options)


def _train_python(adapter: GymAdapter, agent, steps: int, seed: int, fixed: bool, progress,
                  monitor: _Monitor, reset_options) -> Dict[str, Any]:
    """The Python loop: one env.step and one agent call per step, nothing else that can be
    avoided (the mapping decided on the first observation, the spec reward computed in the
    agent's observe when the build has _observe_scored)."""
    bar = _Progress(progress, steps)
    env = adapter.env
    reset, step = env.reset, env.step
    reset_kwargs = {} if reset_options is None else {"options": reset_options}
    env_action = adapter._action
    records = monitor.records
    begin = agent.begin_episode
    training_seed = _rewardc._training_seed
    # Agent._observe_scored(next_obs, terminated, truncated) -> (next action or None, the
    # transition's spec reward): one call per step instead of observe and spec_reward, and no
    # copy of the previous observation kept here.
    scored = agent._observe_scored
    callback = monitor.callback
    next_eval = monitor.next_evaluation(0)
    bar_on = bar.enabled
    first_step = True  # the first env.step of the call is checked for Gymnasium's 5-tuple
    start = agent.steps
    length = 0
    spec_return = 0.0
    env_return = 0.0
    act = None
    made = 0
    try:
        while made < steps:
            if bar_on and (made & 1023) == 0:
                bar.update(made, records)
            if length == 0:
                obs, info = _check_reset(reset(seed=training_seed(seed, agent.steps, fixed),
                                               **reset_kwargs))
                if adapter._checked:
                    if adapter._map1 is not None:
                        obs = adapter._map1(obs)
                    elif adapter._map2 is not None:
                        obs = adapter._map2(obs, info)
                else:
                    obs = adapter._first(obs, info, "env.reset()")
                map1, map2 = adapter._map1, adapter._map2
                act = begin(obs)
            if first_step:
                obs, reward, terminated, truncated, info = _check_step(
                    step(act if env_action is None else env_action(act)))
                first_step = False
            elif env_action is None:
                obs, reward, terminated, truncated, info = step(act)
            else:
                obs, reward, terminated, truncated, info = step(env_action(act))
            if map1 is not None:
                obs = map1(obs)
            elif map2 is not None:
                obs = map2(obs, info)
            made += 1
            length += 1
            env_return += reward
            act, r = scored(obs, terminated, truncated)
            spec_return += r
            if act is None:
                record = {"step": made, "length": length, "return": float(env_return),
                          "spec_return": spec_return, "terminated": bool(terminated)}
                length = 0
                spec_return = 0.0
                env_return = 0.0
                if callback is None:
                    records.append(record)
                elif not monitor.episode(made, record):
                    break
            if made == next_eval:
                next_eval = monitor.next_evaluation(made)
                if not monitor.evaluate(made):
                    break
    finally:
        bar.finish()
        # Each call starts its own episodes: the one in progress (unfinished, broken off by an
        # exception from the environment or the callback, or by an early stop) is abandoned.
        agent.end_episode()
    return _result(agent.steps - start, records, length, monitor.evaluations, monitor.stopped)


def _train_vector(venv, agent, steps: int, observation, action, seed: int, fixed: bool,
                  progress, monitor: _Monitor, reset_options) -> Dict[str, Any]:
    """A vector environment: K sub-environments in lockstep, lane k of the agent playing
    sub-environment k. `steps` counts transitions (every lane's), rounded up to a multiple of
    K. The sub-environments reset themselves (Gymnasium 0.29's same-step autoreset: the ended
    episode's last observation in info["final_observation"], masked by
    info["_final_observation"]); the first reset is `venv.reset(seed=...)` with the seed of
    the training episode at the agent's step count (sub-environment k: that plus k, as
    Gymnasium seeds them)."""
    if observation is not None and (isinstance(observation, Mapping) or not callable(observation)):
        raise TypeError("observation: a vector environment takes None or a callable mapping "
                        "the batch of observations to a (num_envs, slots) array")
    k = int(venv.num_envs)
    if k < 1:
        raise ValueError(f"env: num_envs {k}: expected 1 or more")
    amap = _action_map(action, agent)
    if amap is not None and not callable(action):
        table = np.asarray(action)
        amap = table.__getitem__  # index the table with the batch of actions
    elif amap is not None:
        function = amap
        amap = lambda actions: np.asarray([function(int(a)) for a in actions])  # noqa: E731
    with_info = observation is not None and _takes_info(observation)

    def mapped(obs, info):
        if observation is None:
            return obs
        return observation(obs, info) if with_info else observation(obs)

    bar = _Progress(progress, steps)
    records = monitor.records
    callback = monitor.callback
    spec_reward = agent.spec_reward
    reads_previous = agent.reads_previous
    next_eval = monitor.next_evaluation(0)
    start = agent.steps
    lengths = np.zeros(k, dtype=np.int64)
    env_returns = np.zeros(k)
    spec_returns = [0.0] * k
    made = 0
    kwargs = {} if reset_options is None else {"options": reset_options}
    try:
        obs, info = _check_reset(venv.reset(seed=_rewardc._training_seed(seed, agent.steps, fixed),
                                            **kwargs), "env.reset()")
        obs = np.asarray(mapped(obs, info))
        if obs.ndim != 2 or obs.shape[0] != k:
            raise ValueError(f"env: reset() gave observations of shape {obs.shape}; a vector "
                             f"environment of {k} sub-environments gives ({k}, slots)")
        for row in range(k):
            try:
                agent.check_observation(obs[row])
            except (TypeError, ValueError) as e:
                raise type(e)(f"the observation of sub-environment {row} from env.reset() does "
                              f"not fit the spec '{agent.task}' ({_describe(agent.slots)}): "
                              f"{e}") from None
        before = obs.copy() if reads_previous else None
        stop = False
        while made < steps and not stop:
            if bar.enabled:
                bar.update(made, records)
            actions = agent.act(obs)
            result = _check_step(venv.step(actions if amap is None else amap(actions)),
                                 "env.step()")
            next_obs, rewards, terminated, truncated, info = result
            next_obs = np.asarray(mapped(next_obs, info))
            terminated = np.asarray(terminated, dtype=bool)
            truncated = np.asarray(truncated, dtype=bool)
            ended = terminated | truncated
            final = next_obs
            if ended.any():
                mask = info.get("_final_observation")
                finals = info.get("final_observation")
                if mask is None or finals is None:
                    raise ValueError("env: a sub-environment's episode ended but info has no "
                                     "final_observation/_final_observation: rewardc expects "
                                     "Gymnasium 0.29's same-step autoreset")
                final = next_obs.copy()
                for row in np.flatnonzero(mask):
                    final[row] = np.asarray(mapped(finals[row], {}))
            for row in range(k):
                spec_returns[row] += spec_reward(final[row], int(actions[row]),
                                                 before[row] if reads_previous else None)
            agent.observe(final, terminated, truncated)
            made += k
            lengths += 1
            env_returns += np.asarray(rewards, dtype=np.float64)
            for row in np.flatnonzero(ended):
                record = {"step": made, "length": int(lengths[row]),
                          "return": float(env_returns[row]), "spec_return": spec_returns[row],
                          "terminated": bool(terminated[row])}
                lengths[row] = 0
                env_returns[row] = 0.0
                spec_returns[row] = 0.0
                if callback is None or stop:
                    records.append(record)  # after a stop, the batch's other ends, uncalled
                elif not monitor.episode(made, record):
                    stop = True
            obs = next_obs
            if reads_previous:
                before = obs.copy()
            if not stop and next_eval >= 0 and made >= next_eval:
                next_eval = monitor.next_evaluation(made)
                stop = not monitor.evaluate(made)
    finally:
        bar.finish()
        agent.end_episode()
    return _result(agent.steps - start, records, int(lengths.sum()), monitor.evaluations,
                   monitor.stopped)


def _achievement_groups(agent) -> List[List[int]]:
    """The slots of each achievement group, as the C++ evaluation counts goals reached: per
    family (or lone module) with an achievement sensor, its members' achievement slots."""
    slots = {name: i for i, name in enumerate(agent.slots)}
    groups: List[List[int]] = []
    for module in agent.report()["modules"]:
        if not module.get("achievement"):
            continue
        sensor = module.get("achievement_sensor")
        binders = module.get("binders") or []
        ranges = [range(b["lo"], b["hi"] + 1) for b in binders]
        group = []
        for values in itertools.product(*ranges):
            name = sensor
            for b, v in zip(binders, values):
                name = re.sub(r"\b%s\b" % re.escape(b["name"]), str(v), name)
            name = re.sub(r"\[([0-9+\-* ]+)\]", lambda m: f"[{eval(m.group(1))}]", name)
            if name in slots:
                group.append(slots[name])
        groups.append(group)
    return groups


def _evaluate_python(agent, env, episodes=10, seed=None, world=None, deterministic=True,
                     observation=None, action=None) -> Dict[str, Any]:
    """Greedy episodes of `agent` on any Gymnasium-style environment, learning nothing: the
    dict Agent.evaluate returns (episodes, mean_spec_return, mean_environment_return,
    mean_length, terminated_rate, goals_reached).

    In a random world (the default but for the built-in grid world and keys and doors) the
    episodes reset with seeds 0 .. episodes - 1, in a fixed one with `seed` (default the
    agent's). Greedy ties restart from `seed` at each call (Agent.restart_ties), so that two
    calls agree. deterministic=False: epsilon-greedy with the agent's epsilon, the draws from
    numpy.random.default_rng(seed)."""
    if isinstance(episodes, bool) or not hasattr(episodes, "__index__"):
        raise TypeError(f"episodes: {episodes!r} is not an int")
    episodes = operator.index(episodes)
    if episodes < 1:
        raise ValueError(f"episodes {episodes}: expected at least 1")
    seed = _seed_argument(seed, agent)
    fixed = _world_argument(world, env)
    adapter = env if isinstance(env, GymAdapter) else GymAdapter(env, agent, observation, action)
    # The tie stream restarted from the evaluation's seed: the same evaluation twice agrees.
    agent.restart_ties(seed)
    rng = None
    if not deterministic:
        epsilon = agent.epsilon
        rng = np.random.default_rng(seed)
        count = len(agent.actions)
    groups = _achievement_groups(agent)
    greedy, spec_reward, check = agent.greedy, agent.spec_reward, agent.check_observation
    reads_previous = agent.reads_previous
    total_spec = total_env = total_length = terminated_count = 0.0
    reached = [0.0] * len(groups)
    for e in range(episodes):
        obs, _ = adapter.reset(seed=seed if fixed else e)
        before = check(obs) if reads_previous else None
        spec_return = env_return = 0.0
        length = 0
        while True:
            if rng is not None and rng.random() < epsilon:
                act = int(rng.integers(count))
            else:
                act = greedy(obs)
            obs, reward, terminated, truncated, _ = adapter.step(act)
            spec_return += spec_reward(obs, act, before)
            if reads_previous:
                before = check(obs)
            env_return += reward
            length += 1
            if terminated or truncated:
                break
        total_spec += spec_return
        total_env += env_return
        total_length += length
        terminated_count += 1.0 if terminated else 0.0
        last = check(obs)
        for g, group in enumerate(groups):
            reached[g] += float(sum(1 for slot in group if last[slot] != 0))
    return {
        "episodes": episodes,
        "mean_spec_return": total_spec / episodes,
        "mean_environment_return": total_env / episodes,
        "mean_length": total_length / episodes,
        "terminated_rate": terminated_count / episodes,
        "goals_reached": [r / episodes for r in reached],
    }
