# Types of the extension rewardc._rewardc (python/src/*.cpp). Checked against the module by
# tests/python/test_typing.py (mypy's stubtest).
import inspect
import os
from typing import (
    Any,
    Callable,
    ClassVar,
    Dict,
    List,
    Mapping,
    Optional,
    Sequence,
    SupportsIndex,
    Tuple,
    TypedDict,
    Union,
    overload,
)

import numpy as np
from numpy.typing import NDArray

from .spaces import Discrete, MultiDiscrete

# A spec: a path (str or os.PathLike), or the spec's text (a str with a line break or a `;`).
_Spec = Union[str, "os.PathLike[str]"]
# -D overrides: const name -> a number, or a list of numbers for a const array.
_Defines = Mapping[str, Union[float, Sequence[float]]]
# One slot's value: an int (a bool too) or a numpy integer or bool. (Not SupportsIndex: a numpy
# array has __index__, which would make the overloads below overlap.)
_Value = Union[int, np.integer[Any], np.bool_]
# One observation as Python values: the slots' values in the spec's order, or (a one-slot
# spec) that single value.
_Values = Union[_Value, Sequence[_Value]]
# One observation, the slots in the spec's order: a 1-D array of an integer or bool dtype, a
# sequence of ints, or (a one-slot spec) a single int.
_Observation = Union[_Values, NDArray[np.integer[Any]], NDArray[np.bool_]]
# K observations (rows) as a Python sequence of rows, each a sequence or a 1-D array: always a
# batch, so the batch forms' results are typed precisely for it. A numpy array is a batch only
# when it is 2-D, which numpy's types do not say: its forms are typed Any (below).
_Rows = Sequence[Union[Sequence[_Value], NDArray[np.integer[Any]], NDArray[np.bool_]]]
_Flags = Union[bool, Sequence[bool], NDArray[np.bool_]]
_Actions = Union[Sequence[_Value], NDArray[np.integer[Any]]]
# An observation mapping, as rewardc.train takes it (rewardc._training.ObservationMap).
_ObservationMap = Union[None, Callable[..., Any], Mapping[str, Any]]
# A sensor's value for evaluate(): a bool, an int, a member's name, nested lists for arrays.
_SensorValue = Union[bool, int, str, Sequence[Any]]

# pybind11's metaclass (pybind11_builtins.pybind11_type): every class below has it.
class _pybind11_type(type): ...

class _CheckResult(TypedDict):
    task: str
    sensors: List[str]
    slots: List[str]
    actions: List[str]

def check(spec: _Spec, defines: Optional[_Defines] = None) -> _CheckResult: ...
def evaluate(
    spec: _Spec,
    observation: Union[Mapping[str, _SensorValue], _Observation, None] = None,
    action: Union[str, int, None] = None,
    defines: Optional[_Defines] = None,
    *,
    previous: Union[Mapping[str, _SensorValue], _Observation, None] = None,
) -> float: ...
def analyze(
    spec: _Spec,
    defines: Optional[_Defines] = None,
    *,
    arbiter: Optional[str] = None,
    max_states: Optional[int] = None,
    seed: int = 0,
    approximate: bool = False,
    fit_weights: List[str] = ...,
) -> Dict[str, Any]: ...
def compile(
    spec: _Spec,
    defines: Optional[_Defines] = None,
    *,
    namespace: str = "",
    arbiter: Optional[str] = None,
    learner: str = "q",
    max_states: Optional[int] = None,
    seed: int = 0,
    approximate: bool = False,
    fit_weights: List[str] = ...,
    relabel: bool = False,
    replay: int = 0,
) -> str: ...
def environment_names() -> List[str]: ...

class Environment(metaclass=_pybind11_type):
    # Its __init__'s signature without self (python/src/signatures.cpp).
    __signature__: ClassVar[inspect.Signature]
    def __init__(
        self,
        name: str,
        spec: Optional[_Spec] = None,
        defines: Optional[_Defines] = None,
        *,
        step_cap: int = 0,
        render_mode: Optional[str] = "ansi",
    ) -> None: ...
    def reset(
        self, *, seed: Optional[int] = None, options: Optional[Dict[str, Any]] = None
    ) -> Tuple[NDArray[np.int32], Dict[str, Any]]: ...
    # An action is an int or anything with __index__ (a numpy integer).
    def step(
        self, action: SupportsIndex
    ) -> Tuple[NDArray[np.int32], float, bool, bool, Dict[str, Any]]: ...
    @property
    def name(self) -> str: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    @property
    def description(self) -> str: ...
    @property
    def action_count(self) -> int: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def slot_names(self) -> List[str]: ...
    # Gymnasium's conventions.
    @property
    def action_space(self) -> Discrete: ...
    @property
    def observation_space(self) -> Union[MultiDiscrete, Discrete]: ...
    def close(self) -> None: ...
    # The grid as text; None when made with render_mode=None.
    def render(self) -> Optional[str]: ...
    # A class attribute, as Gymnasium's environments have it: {"render_modes": ["ansi"], ...}.
    metadata: ClassVar[Dict[str, Any]]
    @property
    def render_mode(self) -> Optional[str]: ...
    # Assignable, as Gymnasium's np_random is.
    @property
    def np_random(self) -> np.random.Generator: ...
    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None: ...
    @property
    def unwrapped(self) -> Environment: ...
    # Pickling and copying carry the environment whole (its episode in progress too).
    def __copy__(self) -> Environment: ...
    def __deepcopy__(self, memo: Dict[int, Any]) -> Environment: ...
    def __getstate__(self) -> Tuple[Any, ...]: ...
    def __setstate__(self, state: Tuple[Any, ...], /) -> None: ...

# K built-in environments in lockstep, Gymnasium 0.29's vector API with same-step autoreset.
class VectorEnvironment(metaclass=_pybind11_type):
    # Its __init__'s signature without self (python/src/signatures.cpp).
    __signature__: ClassVar[inspect.Signature]
    def __init__(
        self,
        name: str,
        spec: Optional[_Spec] = None,
        defines: Optional[_Defines] = None,
        *,
        num_envs: int,
        step_cap: int = 0,
        render_mode: Optional[str] = "ansi",
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def single_observation_space(self) -> Union[MultiDiscrete, Discrete]: ...
    @property
    def single_action_space(self) -> Discrete: ...
    # The batch spaces: observations of shape (num_envs, slots), num_envs actions.
    @property
    def observation_space(self) -> MultiDiscrete: ...
    @property
    def action_space(self) -> MultiDiscrete: ...
    def reset(
        self,
        *,
        seed: Union[int, Sequence[int], None] = None,
        options: Optional[Dict[str, Any]] = None,
    ) -> Tuple[NDArray[np.int32], Dict[str, Any]]: ...
    def step(
        self, actions: _Actions
    ) -> Tuple[
        NDArray[np.int32], NDArray[np.float64], NDArray[np.bool_], NDArray[np.bool_], Dict[str, Any]
    ]: ...
    def close(self) -> None: ...
    # Each lane's grid as text; None when made with render_mode=None.
    def render(self) -> Optional[Tuple[str, ...]]: ...
    # Gymnasium's vector environments have these two class attributes.
    metadata: ClassVar[Dict[str, Any]]
    is_vector_env: ClassVar[bool]
    @property
    def render_mode(self) -> Optional[str]: ...
    @property
    def unwrapped(self) -> VectorEnvironment: ...
    # One lane's, as Environment's.
    @property
    def name(self) -> str: ...
    @property
    def config(self) -> Dict[str, Any]: ...
    @property
    def description(self) -> str: ...
    @property
    def action_count(self) -> int: ...
    @property
    def action_names(self) -> List[str]: ...
    @property
    def slot_names(self) -> List[str]: ...
    def __copy__(self) -> VectorEnvironment: ...
    def __deepcopy__(self, memo: Dict[int, Any]) -> VectorEnvironment: ...
    def __getstate__(self) -> Tuple[Any, ...]: ...
    def __setstate__(self, state: Tuple[Any, ...], /) -> None: ...

class Agent(metaclass=_pybind11_type):
    # Its __init__'s signature without self (python/src/signatures.cpp).
    __signature__: ClassVar[inspect.Signature]
    def __init__(
        self,
        spec: _Spec,
        defines: Optional[_Defines] = None,
        *,
        arbiter: Optional[str] = None,
        learner: str = "q",
        alpha: Union[float, str] = 0.1,
        gamma: float = 0.9,
        epsilon: float = 0.1,
        seed: int = 0,
        max_states: Optional[int] = None,
        approximate: bool = False,
        fit_weights: List[str] = ...,
        merge: str = "off",
        max_merged_states: Optional[int] = None,
        arbitration_stats: bool = False,
        relevance: Optional[float] = None,
        loss_threshold: Optional[float] = None,
        surprise_threshold: Optional[float] = None,
        warmup: Optional[int] = None,
        preactivate: bool = False,
        relabel: bool = False,
        replay: int = 0,
    ) -> None: ...
    def begin_episode(self, obs: _Observation) -> int: ...
    # One observation gives an int; K rows an int32 array of shape (K,). A sequence of rows is
    # typed so; a numpy array may be either (1-D or 2-D, which its type does not say), so its
    # result is typed Any.
    @overload
    def act(self, obs: None = None) -> int: ...
    @overload
    def act(self, obs: _Values) -> int: ...
    @overload
    def act(self, obs: _Rows) -> NDArray[np.int32]: ...
    @overload
    def act(self, obs: NDArray[Any]) -> Any: ...
    # The next action (None once the episode ended); for K rows an int32 array of shape (K,),
    # -1 where a lane's episode ended. A numpy array's result is Any, as for act.
    @overload
    def observe(
        self, next_obs: _Values, terminated: bool = False, truncated: bool = False
    ) -> Optional[int]: ...
    @overload
    def observe(
        self, next_obs: _Rows, terminated: _Flags = False, truncated: _Flags = False
    ) -> NDArray[np.int32]: ...
    @overload
    def observe(
        self, next_obs: NDArray[Any], terminated: _Flags = False, truncated: _Flags = False
    ) -> Any: ...
    @overload
    def observe(
        self,
        obs: _Values,
        action: SupportsIndex,
        next_obs: _Values,
        terminated: bool,
        truncated: bool = False,
    ) -> Optional[int]: ...
    @overload
    def observe(
        self,
        obs: _Rows,
        action: _Actions,
        next_obs: _Rows,
        terminated: _Flags,
        truncated: _Flags = False,
    ) -> NDArray[np.int32]: ...
    @overload
    def observe(
        self,
        obs: NDArray[Any],
        action: Union[SupportsIndex, _Actions],
        next_obs: NDArray[Any],
        terminated: _Flags,
        truncated: _Flags = False,
    ) -> Any: ...
    def end_episode(self) -> None: ...
    def check_observation(self, obs: _Observation) -> NDArray[np.int32]: ...
    @overload
    def greedy(self, obs: _Values) -> int: ...
    @overload
    def greedy(self, obs: _Rows) -> NDArray[np.int32]: ...
    @overload
    def greedy(self, obs: NDArray[Any]) -> Any: ...
    # (modules, actions) for one observation, (K, modules, actions) for K rows.
    def q_values(self, obs: Union[_Observation, _Rows]) -> NDArray[np.float32]: ...
    def spec_reward(
        self, obs: _Observation, action: SupportsIndex, previous: Optional[_Observation] = None
    ) -> float: ...
    def save(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
    def load(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
    def evaluate(
        self,
        env: Any,
        episodes: int = 10,
        *,
        seed: Optional[int] = None,
        world: Optional[str] = None,
        deterministic: bool = True,
        # Any other environment than a built-in one, or a mapping, is evaluated in Python.
        observation: _ObservationMap = None,
        action: Any = None,
    ) -> Dict[str, Any]: ...
    def report(self) -> Dict[str, Any]: ...
    def _train_builtin(
        self,
        env: Environment,
        steps: int,
        seed: Optional[int],
        world: Optional[str],
        progress: bool,
    ) -> Dict[str, Any]: ...
    @property
    def steps(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def in_episode(self) -> bool: ...
    @property
    def reads_previous(self) -> bool: ...
    @property
    def task(self) -> str: ...
    @property
    def modules(self) -> List[str]: ...
    @property
    def slots(self) -> List[str]: ...
    @property
    def actions(self) -> List[str]: ...
    @property
    def table_entries(self) -> int: ...
    @property
    def arbiter(self) -> str: ...
    @property
    def learner(self) -> str: ...
    @property
    def relabel(self) -> bool: ...
    @property
    def replay(self) -> int: ...
    @property
    def merged_modules(self) -> List[Dict[str, Any]]: ...
    # Lanes, settings, ties, pickling, the C++ paths.
    @property
    def lanes(self) -> int: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def gamma(self) -> float: ...
    @property
    def alpha(self) -> Union[float, str]: ...
    def restart_ties(self, seed: Optional[int] = None) -> None: ...
    def _observe_scored(
        self, next_obs: _Observation, terminated: bool = False, truncated: bool = False
    ) -> Tuple[Optional[int], float]: ...
    def _train_lanes(
        self,
        envs: Sequence[Environment],
        steps: int,
        seed: Optional[int] = None,
        world: Optional[str] = None,
        progress: bool = False,
    ) -> Dict[str, Any]: ...
    def _train_vector(
        self,
        venv: VectorEnvironment,
        steps: int,
        seed: Optional[int] = None,
        world: Optional[str] = None,
        progress: bool = False,
    ) -> Dict[str, Any]: ...
    # An equal, independent agent, without the episodes in progress.
    def __copy__(self) -> Agent: ...
    def __deepcopy__(self, memo: Dict[int, Any]) -> Agent: ...
    def __getstate__(self) -> Tuple[Any, ...]: ...
    def __setstate__(self, state: Tuple[Any, ...], /) -> None: ...
