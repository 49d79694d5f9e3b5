# Types of the extension rewardc._rewardc (python/src/*.cpp). Checked against the module by
# tests/python/test_typing.py (mypy's stubtest).
import inspect
import os
from typing import (
    Any,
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
# One observation, the slots in the spec's order: a 1-D array of an integer or bool dtype, a
# sequence of ints, or (a one-slot spec) a single int.
_Observation = Union[int, Sequence[int], NDArray[np.integer[Any]], NDArray[np.bool_]]
# A sequence of K observations (rows); a 2-D array is typed as any array, below.
_Rows = Sequence[Sequence[int]]
_Flags = Union[bool, Sequence[bool], NDArray[np.bool_]]
_Actions = Union[SupportsIndex, Sequence[int], NDArray[np.integer[Any]]]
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
    # From the shared interface (H2): Gymnasium's conventions.
    @property
    def action_space(self) -> Discrete: ...
    @property
    def observation_space(self) -> Union[MultiDiscrete, Discrete]: ...
    def close(self) -> None: ...
    def render(self) -> str: ...
    # A class attribute, as Gymnasium's environments have it: {"render_modes": ["ansi"], ...}.
    metadata: ClassVar[Dict[str, Any]]
    @property
    def render_mode(self) -> Optional[str]: ...
    @property
    def np_random(self) -> np.random.Generator: ...
    @property
    def unwrapped(self) -> Environment: ...

# From the shared interface (H2): K built-in environments in lockstep, Gymnasium 0.29's
# vector API with same-step autoreset.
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
    ) -> None: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def single_observation_space(self) -> Union[MultiDiscrete, Discrete]: ...
    @property
    def single_action_space(self) -> Discrete: ...
    @property
    def observation_space(self) -> Any: ...
    @property
    def action_space(self) -> Any: ...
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
    def render(self) -> Any: ...
    # Not in the shared interface's list, but Gymnasium's vector environments have them.
    metadata: ClassVar[Dict[str, Any]]
    @property
    def render_mode(self) -> Optional[str]: ...
    @property
    def unwrapped(self) -> VectorEnvironment: ...
    @property
    def name(self) -> str: ...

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
    ) -> None: ...
    def begin_episode(self, obs: _Observation) -> int: ...
    # One observation gives an int; K rows (a 2-D array, from the contract) an int32 array of
    # shape (K,). A numpy array may be either, so its result is typed Any.
    @overload
    def act(self, obs: None = None) -> int: ...
    @overload
    def act(self, obs: Union[int, Sequence[int]]) -> int: ...
    @overload
    def act(self, obs: Union[NDArray[Any], _Rows]) -> Any: ...
    # The next action (None once the episode ended); for K rows (from the contract) an int32
    # array of shape (K,), -1 where a lane's episode ended.
    @overload
    def observe(
        self, next_obs: Union[int, Sequence[int]], terminated: bool = False, truncated: bool = False
    ) -> Optional[int]: ...
    @overload
    def observe(
        self,
        next_obs: Union[NDArray[Any], _Rows],
        terminated: _Flags = False,
        truncated: _Flags = False,
    ) -> Any: ...
    @overload
    def observe(
        self,
        obs: Union[int, Sequence[int]],
        action: SupportsIndex,
        next_obs: Union[int, Sequence[int]],
        terminated: bool,
        truncated: bool = False,
    ) -> Optional[int]: ...
    @overload
    def observe(
        self,
        obs: Union[NDArray[Any], _Rows],
        action: _Actions,
        next_obs: Union[NDArray[Any], _Rows],
        terminated: _Flags,
        truncated: _Flags = False,
    ) -> Any: ...
    def end_episode(self) -> None: ...
    def check_observation(self, obs: _Observation) -> NDArray[np.int32]: ...
    @overload
    def greedy(self, obs: Union[int, Sequence[int]]) -> int: ...
    @overload
    def greedy(self, obs: Union[NDArray[Any], _Rows]) -> Any: ...
    # (modules, actions) for one observation, (K, modules, actions) for K rows.
    def q_values(self, obs: Union[_Observation, NDArray[Any], _Rows]) -> NDArray[np.float32]: ...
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
        # From the shared interface (H1):
        deterministic: bool = True,
        observation: Any = None,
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
    def merged_modules(self) -> List[Dict[str, Any]]: ...
    # From the shared interface (H1): lanes, settings, ties, pickling, the C++ paths.
    @property
    def lanes(self) -> int: ...
    @property
    def epsilon(self) -> float: ...
    @property
    def gamma(self) -> float: ...
    @property
    def alpha(self) -> Union[float, str]: ...
    def restart_ties(self, seed: int) -> None: ...
    def _observe_scored(
        self, next_obs: _Observation, terminated: bool, truncated: bool
    ) -> Tuple[Optional[int], float]: ...
    def _train_vector(
        self,
        venv: VectorEnvironment,
        steps: int,
        seed: Optional[int],
        world: Optional[str],
        progress: bool,
    ) -> Dict[str, Any]: ...
    def __getstate__(self) -> Any: ...
    def __setstate__(self, state: Any) -> None: ...
