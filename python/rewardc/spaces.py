"""Gymnasium's spaces for rewardc's environments: Discrete, MultiDiscrete, Dict and Box.

When Gymnasium can be imported these are Gymnasium's own classes (gymnasium.spaces), so that
rewardc's environments pass Gymnasium's checks and wrappers. Otherwise they are the small
classes below, written to the same interface for the uses of an RL loop: ``n``, ``start``,
``nvec``, ``low``/``high``, ``shape``, ``dtype``, ``contains`` (and ``in``), ``sample``
from a generator seeded by ``seed``, ``np_random``, equality and ``repr``. They pickle.
"""

from __future__ import annotations

from collections import OrderedDict
from typing import Any, Iterator, Mapping, Optional, Sequence, Tuple, Union

import numpy as np

__all__ = ["Box", "Dict", "Discrete", "MultiDiscrete", "Space", "GYMNASIUM"]


class Space:
    """The base of rewardc's own spaces: a set of values with a seeded sampler.

    ``shape`` and ``dtype`` describe one value (None where a value has neither, as for
    a Dict); ``np_random`` is the numpy Generator ``sample`` draws from, seeded by
    ``seed`` (or, without a call to it, from fresh operating-system entropy, as
    Gymnasium does).
    """

    def __init__(self, shape: Optional[Tuple[int, ...]] = None, dtype: Any = None,
                 seed: Optional[int] = None) -> None:
        self._shape = None if shape is None else tuple(int(d) for d in shape)
        self.dtype = None if dtype is None else np.dtype(dtype)
        self._np_random: Optional[np.random.Generator] = None
        if seed is not None:
            self.seed(seed)

    @property
    def shape(self) -> Optional[Tuple[int, ...]]:
        """The shape of one value of the space (a tuple), or None."""
        return self._shape

    @property
    def np_random(self) -> np.random.Generator:
        """The numpy Generator that sample() draws from; made on first use if seed() was
        never called."""
        if self._np_random is None:
            self.seed()
        assert self._np_random is not None
        return self._np_random

    def seed(self, seed: Optional[int] = None) -> list:
        """Restarts the space's sampler from ``seed`` (an int, or None for fresh entropy),
        so that the same seed gives the same samples. Returns the seeds used, a list."""
        if seed is not None and (isinstance(seed, bool)
                                 or not isinstance(seed, (int, np.integer))):
            raise TypeError(f"seed: expected an int or None, not {type(seed).__name__}")
        self._np_random = np.random.default_rng(None if seed is None else int(seed))
        return [seed]

    def sample(self, mask: Any = None) -> Any:
        """A value drawn uniformly from the space with its np_random."""
        raise NotImplementedError

    def contains(self, x: Any) -> bool:
        """Whether ``x`` is a value of the space (of the right shape, kind and range)."""
        raise NotImplementedError

    def __contains__(self, x: Any) -> bool:
        return self.contains(x)

    def __getstate__(self) -> dict:
        """The space's state for pickling: a copy of its attributes, the sampler's generator
        (and so its position in the stream) included."""
        return dict(self.__dict__)

    def __setstate__(self, state: dict) -> None:
        """Pickling's rebuild from __getstate__'s state: the attributes restored, so that the
        copy samples what the original would next."""
        self.__dict__.update(state)

def _is_integer_scalar(x: Any) -> bool:
    if isinstance(x, (bool, np.bool_)):
        return False
    if isinstance(x, (int, np.integer)):
        return True
    return isinstance(x, np.ndarray) and x.shape == () and np.issubdtype(x.dtype, np.integer)

class Discrete(Space):
    """The integers ``start`` .. ``start + n - 1``: an action index, or the value of a
    one-slot observation. A value is an int or a numpy integer (a 0-d integer array
    too); ``sample()`` returns a numpy int64."""

    def __init__(self, n: int, seed: Optional[int] = None, start: int = 0) -> None:
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)):
            raise TypeError(f"n: expected an int, not {type(n).__name__}")
        if n < 1:
            raise ValueError(f"n {n}: a Discrete space has at least one value")
        if isinstance(start, bool) or not isinstance(start, (int, np.integer)):
            raise TypeError(f"start: expected an int, not {type(start).__name__}")
        self.n = np.int64(n)
        self.start = np.int64(start)
        super().__init__((), np.int64, seed)

    def sample(self, mask: Any = None) -> np.int64:
        """A value drawn uniformly from ``start`` .. ``start + n - 1`` (a numpy int64);
        ``mask`` (an int8 array of n zeros and ones, as Gymnasium's) restricts the draw to
        the values whose entry is 1, or gives ``start`` when none is."""
        if mask is not None:
            mask = np.asarray(mask)
            if mask.shape != (int(self.n),) or mask.dtype != np.int8:
                raise ValueError(f"mask: expected an int8 array of shape ({int(self.n)},)")
            allowed = np.flatnonzero(mask == 1)
            if allowed.size == 0:
                return self.start
            return np.int64(self.start + self.np_random.choice(allowed))
        return np.int64(self.start + self.np_random.integers(self.n))

    def contains(self, x: Any) -> bool:
        """Whether ``x`` is an integer (not a bool or a float) in start .. start + n - 1."""
        if not _is_integer_scalar(x):
            return False
        value = int(x)
        return int(self.start) <= value < int(self.start) + int(self.n)

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Discrete) and self.n == other.n
                and self.start == other.start)

    def __hash__(self) -> int:
        return hash(("Discrete", int(self.n), int(self.start)))

    def __repr__(self) -> str:
        if self.start != 0:
            return f"Discrete({int(self.n)}, start={int(self.start)})"
        return f"Discrete({int(self.n)})"

class MultiDiscrete(Space):
    """Arrays of integers, entry i in ``start[i]`` .. ``start[i] + nvec[i] - 1``: the
    observation of a spec's slots, one entry per slot with its domain. ``nvec`` and
    ``start`` are numpy arrays of the space's shape; ``sample()`` returns an array of the
    space's dtype (int64 unless given)."""

    def __init__(self, nvec: Union[Sequence[int], np.ndarray], dtype: Any = np.int64,
                 seed: Optional[int] = None,
                 start: Optional[Union[Sequence[int], np.ndarray]] = None) -> None:
        nvec_array = np.array(nvec)
        if nvec_array.size == 0 or not np.issubdtype(nvec_array.dtype, np.integer):
            raise TypeError("nvec: expected a non-empty array of ints")
        if (nvec_array < 1).any():
            raise ValueError("nvec: every entry counts the values of its slot: 1 or more")
        self.nvec = nvec_array.astype(dtype, copy=True)
        if start is None:
            self.start = np.zeros(self.nvec.shape, dtype=dtype)
        else:
            start_array = np.array(start)
            if start_array.shape != self.nvec.shape or not np.issubdtype(
                    start_array.dtype, np.integer):
                raise ValueError(
                    f"start: expected ints of nvec's shape {self.nvec.shape}, "
                    f"not {start_array.shape}")
            self.start = start_array.astype(dtype, copy=True)
        super().__init__(self.nvec.shape, dtype, seed)

    def sample(self, mask: Any = None) -> np.ndarray:
        """An array drawn uniformly, entry by entry, from the space (the space's dtype)."""
        if mask is not None:
            raise NotImplementedError("MultiDiscrete.sample: masks are not supported")
        draw = self.np_random.integers(0, self.nvec.astype(np.int64), size=self.nvec.shape)
        return (draw + self.start).astype(self.dtype)

    def contains(self, x: Any) -> bool:
        """Whether ``x`` (an array, or a sequence numpy reads as one) has the space's
        shape, integer entries and every entry in its range."""
        if isinstance(x, Sequence) and not isinstance(x, (str, bytes)):
            x = np.array(x)
        if not isinstance(x, np.ndarray) or x.shape != self.shape:
            return False
        if not (np.issubdtype(x.dtype, np.integer) or x.dtype == np.bool_):
            return False
        values = x.astype(np.int64)
        return bool(np.all(values >= self.start) and np.all(values - self.start < self.nvec))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, MultiDiscrete) and self.nvec.shape == other.nvec.shape
                and bool(np.all(self.nvec == other.nvec))
                and bool(np.all(self.start == other.start)))

    def __hash__(self) -> int:
        return hash(("MultiDiscrete", self.nvec.tobytes(), self.start.tobytes()))

    def __repr__(self) -> str:
        if np.any(self.start != 0):
            return f"MultiDiscrete({self.nvec}, start={self.start})"
        return f"MultiDiscrete({self.nvec})"

class Box(Space):
    """Arrays of the space's shape with every entry in [low, high] (bounds may be
    infinite): continuous observations, for completeness. ``low`` and ``high`` are
    numpy arrays of the space's shape and dtype (float32 unless given)."""

    def __init__(self, low: Any, high: Any, shape: Optional[Sequence[int]] = None,
                 dtype: Any = np.float32, seed: Optional[int] = None) -> None:
        dtype = np.dtype(dtype)
        if shape is None:
            for bound in (low, high):
                if np.ndim(bound) > 0:
                    shape = np.shape(bound)
                    break
            else:
                shape = (1,)
        shape = tuple(int(d) for d in shape)
        try:
            self.low = np.broadcast_to(np.asarray(low, dtype=np.float64), shape).astype(dtype)
            self.high = np.broadcast_to(np.asarray(high, dtype=np.float64), shape).astype(dtype)
        except ValueError as e:
            raise ValueError(
                f"low, high: not broadcastable to the shape {shape}: {e}") from None
        if np.any(self.low > self.high):
            raise ValueError("low, high: some low bound is above its high bound")
        super().__init__(shape, dtype, seed)

    def is_bounded(self, manner: str = "both") -> bool:
        """Whether every entry's range is finite below ("below"), above ("above") or on
        both sides ("both")."""
        below = bool(np.all(np.isfinite(self.low.astype(np.float64))))
        above = bool(np.all(np.isfinite(self.high.astype(np.float64))))
        if manner == "both":
            return below and above
        if manner == "below":
            return below
        if manner == "above":
            return above
        raise ValueError(f"manner {manner!r}: expected 'both', 'below' or 'above'")

    def sample(self, mask: Any = None) -> np.ndarray:
        """An array drawn from the space: uniform on a bounded entry's range (integers for
        an integer dtype), exponential beyond a single bound, normal without one."""
        if mask is not None:
            raise NotImplementedError("Box.sample: masks are not supported")
        low = self.low.astype(np.float64)
        high = self.high.astype(np.float64)
        rng = self.np_random
        if np.issubdtype(self.dtype, np.integer):
            high = high + 1
        out = np.empty(self.low.shape, dtype=np.float64)
        lower, upper = np.isfinite(low), np.isfinite(high)
        both = lower & upper
        out[both] = rng.uniform(low[both], high[both])
        only_low = lower & ~upper
        out[only_low] = low[only_low] + rng.exponential(size=int(only_low.sum()))
        only_high = ~lower & upper
        out[only_high] = high[only_high] - rng.exponential(size=int(only_high.sum()))
        neither = ~lower & ~upper
        out[neither] = rng.normal(size=int(neither.sum()))
        if np.issubdtype(self.dtype, np.integer):
            out = np.floor(out)
        return out.astype(self.dtype)

    def contains(self, x: Any) -> bool:
        """Whether ``x`` (an array, or what numpy reads as one) has the space's shape, a
        dtype that casts to the space's safely, and every entry within its bounds."""
        if not isinstance(x, np.ndarray):
            try:
                x = np.asarray(x, dtype=self.dtype)
            except (TypeError, ValueError):
                return False
        if x.shape != self.shape or not np.can_cast(x.dtype, self.dtype):
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, Box) and self.shape == other.shape
                and self.dtype == other.dtype
                and bool(np.all(self.low == other.low))
                and bool(np.all(self.high == other.high)))

    def __hash__(self) -> int:
        return hash(("Box", self.shape, str(self.dtype)))

    def __repr__(self) -> str:
        def bound(a: np.ndarray) -> str:
            return str(a.flat[0]) if np.all(a == a.flat[0]) else str(a)
        return f"Box({bound(self.low)}, {bound(self.high)}, {self.shape}, {self.dtype})"

class Dict(Space, Mapping):
    """Named subspaces: a value is a dict with one value of each subspace under its key.
    Built from a mapping (or pairs) and/or keyword arguments; a plain dict's keys are
    sorted, as Gymnasium sorts them, an OrderedDict keeps its order."""

    def __init__(self, spaces: Any = None, seed: Optional[int] = None,
                 **spaces_kwargs: Space) -> None:
        if isinstance(spaces, Mapping) and not isinstance(spaces, OrderedDict):
            try:
                spaces = dict(sorted(spaces.items()))
            except TypeError:
                spaces = dict(spaces.items())
        elif spaces is None:
            spaces = {}
        elif not isinstance(spaces, OrderedDict):
            spaces = dict(spaces)
        merged = dict(spaces)
        merged.update(spaces_kwargs)
        for key, space in merged.items():
            if not isinstance(space, Space):
                raise TypeError(
                    f"spaces[{key!r}]: expected a space, not {type(space).__name__}")
        self.spaces = merged
        super().__init__(None, None, None)
        if seed is not None:
            self.seed(seed)

    def seed(self, seed: Optional[int] = None) -> list:
        """Seeds this space and, with seeds drawn from ``seed``'s generator in key order,
        every subspace. Returns the seeds used: this space's first."""
        seeds = super().seed(seed)
        subseeds = self.np_random.integers(2 ** 31, size=len(self.spaces))
        for (key, space), subseed in zip(self.spaces.items(), subseeds):
            seeds += space.seed(int(subseed))
        return seeds

    def sample(self, mask: Any = None) -> dict:
        """A dict of one sample of each subspace, under its key."""
        if mask is not None:
            raise NotImplementedError("Dict.sample: masks are not supported")
        return {key: space.sample() for key, space in self.spaces.items()}

    def contains(self, x: Any) -> bool:
        """Whether ``x`` is a mapping with exactly the space's keys, each value contained
        in its subspace."""
        if not isinstance(x, Mapping) or set(x.keys()) != set(self.spaces.keys()):
            return False
        return all(space.contains(x[key]) for key, space in self.spaces.items())

    def __getitem__(self, key: str) -> Space:
        return self.spaces[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.spaces)

    def __len__(self) -> int:
        return len(self.spaces)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Dict) and self.spaces == other.spaces

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        inner = ", ".join(f"{key!r}: {space!r}" for key, space in self.spaces.items())
        return "Dict(" + inner + ")"


# Gymnasium's own classes when it is there, so that its checks and wrappers accept rewardc's
# environments; the classes above otherwise.
try:  # pragma: no cover - Gymnasium is not installable on the machines the tests run on
    from gymnasium.spaces import (  # type: ignore[assignment,no-redef]  # noqa: F811
        Box,
        Dict,
        Discrete,
        MultiDiscrete,
        Space,
    )

    GYMNASIUM = True
except ImportError:
    GYMNASIUM = False
