# Types of rewardc.spaces, all from the shared interface (H2): Gymnasium's space classes when
# gymnasium imports, else classes of rewardc's own with the same interface, typed here.
from typing import Any, Dict as _Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

class Space:
    @property
    def shape(self) -> Optional[Tuple[int, ...]]: ...
    @property
    def np_random(self) -> np.random.Generator: ...
    dtype: Any
    def seed(self, seed: Optional[int] = None) -> List[int]: ...
    def sample(self, mask: Any = None) -> Any: ...
    def contains(self, x: Any) -> bool: ...
    def __contains__(self, x: Any) -> bool: ...

class Discrete(Space):
    n: int
    start: int
    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0) -> None: ...
    def sample(self, mask: Any = None) -> np.int64: ...

class MultiDiscrete(Space):
    nvec: NDArray[np.int64]
    def __init__(
        self,
        nvec: Union[Sequence[int], NDArray[np.integer[Any]]],
        dtype: Any = ...,
        seed: Optional[int] = None,
    ) -> None: ...
    def sample(self, mask: Any = None) -> NDArray[np.int64]: ...

class Box(Space):
    low: NDArray[Any]
    high: NDArray[Any]
    def __init__(
        self,
        low: Any,
        high: Any,
        shape: Optional[Sequence[int]] = None,
        dtype: Any = ...,
        seed: Optional[int] = None,
    ) -> None: ...
    def is_bounded(self, manner: str = "both") -> bool: ...
    def sample(self, mask: Any = None) -> NDArray[Any]: ...

class Dict(Space, Mapping[str, Space]):
    spaces: _Dict[str, Space]
    def __init__(
        self,
        spaces: Optional[Mapping[str, Space]] = None,
        seed: Optional[int] = None,
        **kwargs: Space,
    ) -> None: ...
    def sample(self, mask: Any = None) -> _Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Space: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
