# Types of rewardc._training (train, GymAdapter and the Python evaluation).
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple, Union

from ._rewardc import Agent

Observation = Any
# None, obs -> slots, (obs, info) -> slots (a callable of two positional parameters), or
# {sensor: key or callable}.
ObservationMap = Union[None, Callable[..., Any], Mapping[str, Any]]
# An agent's action index -> the environment's action: a callable, or a sequence with one entry
# per action of the spec.
ActionMap = Union[None, Callable[[int], Any], Sequence[Any]]

class GymAdapter:
    env: Any
    agent: Agent
    reset_options: Optional[Mapping[str, Any]]
    def __init__(
        self,
        env: Any,
        agent: Agent,
        observation: ObservationMap = None,
        action: ActionMap = None,
        reset_options: Optional[Mapping[str, Any]] = None,
    ) -> None: ...
    def slots_of(
        self, obs: Observation, where: str = "env.step()", info: Optional[Mapping[str, Any]] = None
    ) -> Any: ...
    def env_action(self, action: int) -> Any: ...
    def reset(
        self,
        seed: Optional[int] = None,
        options: Optional[Mapping[str, Any]] = None,
    ) -> Tuple[Any, Dict[str, Any]]: ...
    def step(self, action: int) -> Tuple[Any, float, bool, bool, Dict[str, Any]]: ...

def train(
    env: Any,
    agent: Agent,
    steps: int,
    *,
    observation: ObservationMap = None,
    action: ActionMap = None,
    seed: Optional[int] = None,
    world: Optional[str] = None,
    progress: Optional[bool] = None,
    # Given the info dict of each finished episode and evaluation; False stops the training.
    callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
    eval_env: Any = None,
    eval_every: Optional[int] = None,
    eval_episodes: int = 10,
    reset_options: Optional[Mapping[str, Any]] = None,
) -> Dict[str, Any]: ...

# Agent.evaluate on an environment that is not a built-in one (or with a mapping).
def _evaluate_python(
    agent: Agent,
    env: Any,
    episodes: int = 10,
    seed: Optional[int] = None,
    world: Optional[str] = None,
    deterministic: bool = True,
    observation: ObservationMap = None,
    action: ActionMap = None,
) -> Dict[str, Any]: ...
