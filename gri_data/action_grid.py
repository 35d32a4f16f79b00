"""``ActionGrid``: a Cartesian grid over a continuous action space, and its gymnasium wrapper."""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, NamedTuple

import gymnasium as gym
import numpy as np

from gri_data.errors import ActionGridError

_SPEC = re.compile(r"^\d+(x\d+)*$")


class QuantisationError(NamedTuple):
    """Per-axis absolute error between actions and their nearest grid points."""

    mean: np.ndarray
    max: np.ndarray


@dataclass(frozen=True, eq=False)
class ActionGrid:
    """A set of values on each axis; the discrete actions are their Cartesian product.

    Index ``i`` enumerates the product in C order: the last axis varies fastest.

    Attributes:
        axes: Per-axis strictly increasing float32 values, in the action vector's axis order.
        names: One name per axis (for display and metadata).
        label: How users name the grid, e.g. ``27x4`` for the paper's steering x throttle set
            whose axes are (acceleration, steering) in highway-env's order; defaults to the
            per-axis counts.
    """

    axes: tuple[np.ndarray, ...]
    names: tuple[str, ...]
    label: str | None = None

    def __post_init__(self) -> None:
        """Validate the axes and freeze them as float32."""
        if not self.axes:
            raise ActionGridError("an action grid needs at least one axis")
        if len(self.names) != len(self.axes):
            raise ActionGridError(f"{len(self.axes)} axes but {len(self.names)} names")
        clean = []
        for name, values in zip(self.names, self.axes, strict=True):
            arr = np.asarray(values, dtype=np.float32).reshape(-1)
            if arr.size == 0 or not np.all(np.isfinite(arr)):
                raise ActionGridError(f"axis '{name}' needs one or more finite values")
            if np.any(np.diff(arr) <= 0):
                raise ActionGridError(f"axis '{name}' values must be strictly increasing: {arr}")
            arr.setflags(write=False)
            clean.append(arr)
        object.__setattr__(self, "axes", tuple(clean))

    @classmethod
    def from_values(
        cls,
        axes: Sequence[Sequence[float] | np.ndarray],
        names: Sequence[str] | None = None,
        label: str | None = None,
    ) -> ActionGrid:
        """Build from explicit per-axis values.

        Args:
            axes: Values of each axis, in the action vector's order.
            names: Axis names; ``a0, a1, ...`` by default.
            label: The name users know the grid by (see :attr:`label`).
        """
        names = tuple(names) if names is not None else tuple(f"a{i}" for i in range(len(axes)))
        return cls(tuple(np.asarray(a, dtype=np.float32) for a in axes), names, label)

    @classmethod
    def from_spec(
        cls,
        spec: str,
        low: Sequence[float] | np.ndarray,
        high: Sequence[float] | np.ndarray,
        names: Sequence[str] | None = None,
    ) -> ActionGrid:
        """Build evenly spaced axes from a spec such as ``"27x4"`` over the given bounds.

        Args:
            spec: Values per axis, ``x``-separated, in the action vector's order.
            low: Lower bound per axis.
            high: Upper bound per axis.
            names: Axis names.

        Raises:
            ActionGridError: if the spec is malformed or does not match the bounds.
        """
        if not _SPEC.match(spec.strip()):
            raise ActionGridError(f"action grid spec '{spec}' is malformed; write it like 27x4")
        counts = [int(c) for c in spec.strip().split("x")]
        low_a, high_a = (
            np.asarray(low, np.float64).reshape(-1),
            np.asarray(high, np.float64).reshape(-1),
        )
        if len(counts) != len(low_a) or len(low_a) != len(high_a):
            raise ActionGridError(
                f"action grid spec '{spec}' has {len(counts)} axes but the action space has "
                f"{len(low_a)}; give one count per action dimension"
            )
        if any(c < 1 for c in counts) or not np.all(np.isfinite(low_a) & np.isfinite(high_a)):
            raise ActionGridError(f"action grid '{spec}' needs counts >= 1 and finite bounds")
        axes = [
            np.array([(lo + hi) / 2]) if n == 1 else np.linspace(lo, hi, n)
            for n, lo, hi in zip(counts, low_a, high_a, strict=True)
        ]
        return cls.from_values(axes, names)

    @property
    def shape(self) -> tuple[int, ...]:
        """Values per axis."""
        return tuple(len(a) for a in self.axes)

    @property
    def n(self) -> int:
        """Number of discrete actions."""
        return int(np.prod(self.shape))

    @property
    def spec(self) -> str:
        """The grid's label, or its ``AxB`` per-axis counts."""
        return self.label or "x".join(str(s) for s in self.shape)

    def encode(self, actions: np.ndarray) -> np.ndarray:
        """Indices of the nearest grid points; exact at grid points.

        Args:
            actions: (A,) or (N, A) continuous actions.

        Returns:
            An int64 scalar array for (A,) input, else (N,) int64 indices.
        """
        arr = np.asarray(actions, dtype=np.float32)
        batch = np.atleast_2d(arr)
        if batch.shape[-1] != len(self.axes) or batch.ndim != 2:
            raise ActionGridError(f"actions of shape {arr.shape} do not fit a grid of {len(self.axes)} axes")
        per_axis = [_nearest(values, batch[:, i]) for i, values in enumerate(self.axes)]
        index = np.ravel_multi_index(per_axis, self.shape).astype(np.int64)
        return index[0] if arr.ndim == 1 else index

    def decode(self, indices: np.ndarray | int) -> np.ndarray:
        """The grid points of the given indices, float32 (A,) or (N, A)."""
        idx = np.asarray(indices, dtype=np.int64)
        if np.any(idx < 0) or np.any(idx >= self.n):
            raise ActionGridError(f"action index out of range [0, {self.n}): {idx}")
        parts = np.unravel_index(idx, self.shape)
        return np.stack([a[p] for a, p in zip(self.axes, parts, strict=True)], axis=-1)

    def quantise(self, actions: np.ndarray) -> np.ndarray:
        """The nearest grid points themselves."""
        return self.decode(self.encode(actions))

    def quantisation_error(self, actions: np.ndarray) -> QuantisationError:
        """Per-axis mean and max absolute error of quantising a batch of (N, A) actions."""
        batch = np.atleast_2d(np.asarray(actions, dtype=np.float32))
        if len(batch) == 0:
            zeros = np.zeros(len(self.axes))
            return QuantisationError(zeros, zeros)
        err = np.abs(self.quantise(batch).astype(np.float64) - batch)
        return QuantisationError(err.mean(axis=0), err.max(axis=0))

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict; float32 values survive the round trip exactly."""
        return {
            "names": list(self.names),
            "axes": [[float(v) for v in a] for a in self.axes],
            "spec": self.spec,
        }

    @classmethod
    def from_json(cls, data: dict[str, Any] | str) -> ActionGrid:
        """Inverse of :meth:`to_json`; accepts the dict or its JSON text."""
        obj = json.loads(data) if isinstance(data, str) else data
        try:
            return cls.from_values(obj["axes"], obj["names"], obj.get("spec"))
        except (KeyError, TypeError) as exc:
            raise ActionGridError(f"action grid JSON lacks 'axes' or 'names': {obj!r}") from exc

    def __eq__(self, other: object) -> bool:
        """Grids are equal when their names and values are."""
        if not isinstance(other, ActionGrid):
            return NotImplemented
        return (
            self.names == other.names
            and all(
                a.shape == b.shape and np.array_equal(a, b)
                for a, b in zip(self.axes, other.axes, strict=False)
            )
            and len(self.axes) == len(other.axes)
        )

    def __hash__(self) -> int:
        """Hash of the JSON form."""
        return hash(json.dumps(self.to_json(), sort_keys=True))


def _nearest(values: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Index of the nearest value for each x (ties go to the lower value)."""
    if len(values) == 1:
        return np.zeros(len(x), dtype=np.int64)
    right = np.clip(np.searchsorted(values, x), 1, len(values) - 1)
    left = right - 1
    take_right = np.abs(values[right] - x) < np.abs(x - values[left])
    return np.where(take_right, right, left).astype(np.int64)


class DiscreteActionWrapper(gym.ActionWrapper):
    """Gives a continuous-action env a ``Discrete(n)`` space over an ``ActionGrid``."""

    def __init__(self, env: gym.Env, grid: ActionGrid) -> None:
        """Wrap ``env``.

        Raises:
            ActionGridError: if the env's action space is not a Box with one value per grid axis.
        """
        super().__init__(env)
        space = env.action_space
        if not isinstance(space, gym.spaces.Box) or space.shape != (len(grid.axes),):
            raise ActionGridError(
                f"the env's action space {space} does not fit a grid of {len(grid.axes)} axes"
            )
        self.grid = grid
        self.action_space = gym.spaces.Discrete(grid.n)

    def action(self, action: Any) -> np.ndarray:
        """Decode a discrete index to its grid point."""
        return self.grid.decode(int(action))
