# Types of rewardc.spaces: Gymnasium's space classes when gymnasium imports, else classes of
# rewardc's own with the same interface, typed here (as rewardc's own classes are: Gymnasium
# is not installable where the stubs are checked).
from typing import Any, Dict as _Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
from numpy.typing import NDArray

# Whether the classes are Gymnasium's.
GYMNASIUM: bool

class Space:
    def __init__(
        self,
        shape: Optional[Sequence[int]] = None,
        dtype: Any = None,
        seed: Optional[int] = None,
    ) -> None: ...
    @property
    def shape(self) -> Optional[Tuple[int, ...]]: ...
    @property
    def np_random(self) -> np.random.Generator: ...
    # A numpy dtype, or None (a Dict's).
    dtype: Optional[np.dtype[Any]]
    # The seeds used (a list: a Dict's holds its subspaces' too; [None] for fresh entropy).
    def seed(self, seed: Optional[int] = None) -> List[Optional[int]]: ...
    def sample(self, mask: Any = None) -> Any: ...
    def contains(self, x: Any) -> bool: ...
    def __contains__(self, x: Any) -> bool: ...

class Discrete(Space):
    # numpy int64s, as Gymnasium's are: int(space.n) for a Python int.
    n: np.int64
    start: np.int64
    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0) -> None: ...
    def sample(self, mask: Any = None) -> np.int64: ...

class MultiDiscrete(Space):
    # Arrays of the space's dtype (int64 unless given); nvec may be 2-D (a batch space).
    nvec: NDArray[np.integer[Any]]
    start: NDArray[np.integer[Any]]
    def __init__(
        self,
        nvec: Union[Sequence[int], Sequence[Sequence[int]], NDArray[np.integer[Any]]],
        dtype: Any = ...,
        seed: Optional[int] = None,
        start: Union[Sequence[int], Sequence[Sequence[int]], NDArray[np.integer[Any]], None] = None,
    ) -> None: ...
    def sample(self, mask: Any = None) -> NDArray[np.integer[Any]]: ...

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
        # A mapping (a plain dict's keys sorted, as Gymnasium sorts them) or (key, space) pairs.
        spaces: Union[Mapping[str, Space], Sequence[Tuple[str, Space]], None] = None,
        seed: Optional[int] = None,
        **kwargs: Space,
    ) -> None: ...
    def sample(self, mask: Any = None) -> _Dict[str, Any]: ...
    def __getitem__(self, key: str) -> Space: ...
    def __iter__(self) -> Iterator[str]: ...
    def __len__(self) -> int: ...
