# Types of rewardc._training (train and GymAdapter). The keywords marked below are the
# shared interface of the parallel branches (H4).
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

from ._rewardc import Agent

Observation = Any
# None, obs -> slots, (obs, info) -> slots (from the contract), or {sensor: key or callable}.
ObservationMap = Union[None, Callable[..., Any], Mapping[str, Any]]
# From the contract: an agent's action index -> the environment's action.
_ActionMap = Union[None, Callable[[int], Any], Sequence[Any]]

class GymAdapter:
    env: Any
    agent: Agent
    def __init__(
        self,
        env: Any,
        agent: Agent,
        observation: ObservationMap = None,
        action: _ActionMap = None,  # from the contract
    ) -> None: ...
    def slots_of(self, obs: Observation, where: str = "env.step()") -> Any: ...
    def reset(
        self,
        seed: Optional[int] = None,
        options: Optional[Dict[str, Any]] = None,  # from the contract
    ) -> Tuple[Any, Dict[str, Any]]: ...
    def step(self, action: int) -> Tuple[Any, float, bool, bool, Dict[str, Any]]: ...

def train(
    env: Any,
    agent: Agent,
    steps: int,
    *,
    observation: ObservationMap = None,
    action: _ActionMap = None,  # this and those below callback are from the contract
    seed: Optional[int] = None,
    world: Optional[str] = None,
    progress: Optional[bool] = None,
    callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
    eval_env: Any = None,
    eval_every: Optional[int] = None,
    eval_episodes: int = 10,
) -> Dict[str, Any]: ...

# From the contract: Agent.evaluate on an environment that is not a built-in one.
def _evaluate_python(
    agent: Agent,
    env: Any,
    episodes: int,
    seed: Optional[int],
    world: Optional[str],
    deterministic: bool,
    observation: ObservationMap,
) -> Dict[str, Any]: ...
