"""The in-memory episode: per-step columns, the final observation, and per-episode metadata."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gri_data import features as F
from gri_data.errors import (
    EpisodeDtypeError,
    EpisodeError,
    EpisodeLengthError,
    NaNRewardError,
    UnknownSourceError,
)
from gri_data.version import __version__

SOURCES: tuple[str, ...] = ("expert", "exploration")


@dataclass
class EpisodeMetadata:
    """What one episode was recorded from. Everything here is plain JSON.

    Attributes:
        env_id: The gymnasium id, e.g. ``highway-fast-v0``.
        env_config: Keyword config the env was built with (highway-env's ``config``).
        seed: The reset seed of this episode, or None.
        source: ``expert`` or ``exploration``.
        expert: The expert's name (``idm``, ``policy:...``), or None.
        expert_settings: The expert's settings (noise, execute mode, ...).
        action_grid: The ``ActionGrid`` JSON, or None when there is no discrete set.
        fps: Steps per second of the recorded data (the env's policy frequency).
        package_version: The gri-data version that wrote the episode.
        extra: Free-form JSON for anything else.
    """

    env_id: str = "unknown"
    env_config: dict[str, Any] = field(default_factory=dict)
    seed: int | None = None
    source: str = "expert"
    expert: str | None = None
    expert_settings: dict[str, Any] = field(default_factory=dict)
    action_grid: dict[str, Any] | None = None
    fps: float = 10.0
    package_version: str = __version__
    extra: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        """Validate the source and the fps."""
        if self.source not in SOURCES:
            raise UnknownSourceError(
                f"episode source '{self.source}' is unknown; use one of {', '.join(SOURCES)}"
            )
        if not self.fps > 0:
            raise EpisodeError(f"fps must be positive, got {self.fps}")

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return dataclasses.asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeMetadata:
        """Build from a dict, ignoring keys this version does not know.

        Derived keys written beside the metadata (``episode_return``, ``length``) are dropped
        because the episode recomputes them.
        """
        names = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in names})


@dataclass
class Episode:
    """T steps of one episode, stored column by column.

    Attributes:
        observations: ``observation.*`` keys to (T, ...) arrays.
        final_observation: The same keys to the observation after the last step (no time axis).
        action: float32 (T, A), the command the env executed.
        reward: float32 (T,), the env's true reward.
        terminated: bool (T,), ``next.done``.
        truncated: bool (T,), ``next.truncated``.
        metadata: Per-episode metadata.
        action_expert: float32 (T, A), what the expert asked for, when it differs from ``action``.
        action_discrete: int64 (T,), the grid index, when the dataset has a discrete set.
    """

    observations: dict[str, np.ndarray]
    final_observation: dict[str, np.ndarray]
    action: np.ndarray
    reward: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    metadata: EpisodeMetadata = field(default_factory=EpisodeMetadata)
    action_expert: np.ndarray | None = None
    action_discrete: np.ndarray | None = None

    def __post_init__(self) -> None:
        """Validate lengths, dtypes, observations and rewards."""
        columns = self.columns()
        length = len(self.reward)
        for key, value in columns.items():
            _check_dtype(key, value)
            if len(value) != length:
                raise EpisodeLengthError(
                    f"'{key}' has {len(value)} steps but '{F.REWARD}' has {length}; "
                    "every per-step array needs one row per step"
                )
        if not self.observations:
            raise EpisodeError(f"an episode needs at least one '{F.OBSERVATION_PREFIX}*' key")
        self._check_final_observation()
        if not np.all(np.isfinite(self.reward)):
            bad = int(np.flatnonzero(~np.isfinite(self.reward))[0])
            raise NaNRewardError(f"reward at step {bad} is {self.reward[bad]}; rewards must be finite")

    def _check_final_observation(self) -> None:
        if set(self.final_observation) != set(self.observations):
            raise EpisodeError(
                f"final_observation keys {sorted(self.final_observation)} differ from "
                f"observation keys {sorted(self.observations)}"
            )
        for key, obs in self.observations.items():
            final = self.final_observation[key]
            if final.shape != obs.shape[1:] or final.dtype != obs.dtype:
                raise EpisodeDtypeError(
                    f"final_observation '{key}' is {final.dtype}{list(final.shape)}, expected "
                    f"{obs.dtype}{list(obs.shape[1:])} like the per-step observations"
                )

    @property
    def length(self) -> int:
        """Number of steps T."""
        return len(self.reward)

    @property
    def episode_return(self) -> float:
        """Sum of the true rewards, accumulated in float64."""
        return float(np.sum(self.reward, dtype=np.float64))

    @property
    def crashed(self) -> bool:
        """Whether the episode ended in a crash (or a fall, on MuJoCo).

        highway-env reports crashes in its info, which the rollout keeps as
        ``metadata.extra["crashed"]``; merge-v0 also terminates on success. Without that record, a
        termination counts as a crash.
        """
        if "crashed" in self.metadata.extra:
            return bool(self.metadata.extra["crashed"])
        return bool(self.length and self.terminated[-1])

    def columns(self) -> dict[str, np.ndarray]:
        """Every per-step array keyed by its feature name."""
        cols = dict(self.observations)
        cols[F.ACTION] = self.action
        cols[F.REWARD] = self.reward
        cols[F.DONE] = self.terminated
        cols[F.TRUNCATED] = self.truncated
        if self.action_expert is not None:
            cols[F.ACTION_EXPERT] = self.action_expert
        if self.action_discrete is not None:
            cols[F.ACTION_DISCRETE] = self.action_discrete
        return cols

    def feature_spec(self) -> F.FeatureSpec:
        """The feature spec of this episode."""
        return F.FeatureSpec.from_columns(self.columns())

    def metadata_record(self) -> dict[str, Any]:
        """Metadata plus the derived return and length, as written to disk."""
        record = self.metadata.to_json()
        record["episode_return"] = self.episode_return
        record["length"] = self.length
        record["max_reward"] = float(self.reward.max()) if self.length else None
        record["crashed"] = self.crashed
        return record

    @classmethod
    def from_columns(
        cls,
        columns: Mapping[str, np.ndarray],
        final_observation: Mapping[str, np.ndarray],
        metadata: EpisodeMetadata,
    ) -> Episode:
        """Build an episode from feature-keyed columns (the inverse of :meth:`columns`).

        Raises:
            EpisodeError: if a required key is missing or a key is unknown.
        """
        missing = [k for k in F.REQUIRED_KEYS if k not in columns]
        if missing:
            raise EpisodeError(f"columns lack the required keys {missing}")
        known = set(F.FIXED_DTYPES)
        unknown = [k for k in columns if k not in known and not F.is_observation_key(k)]
        if unknown:
            raise EpisodeError(f"unknown feature keys {unknown}; see gri_data.features")
        return cls(
            observations={k: v for k, v in columns.items() if F.is_observation_key(k)},
            final_observation=dict(final_observation),
            action=columns[F.ACTION],
            reward=columns[F.REWARD],
            terminated=columns[F.DONE],
            truncated=columns[F.TRUNCATED],
            metadata=metadata,
            action_expert=columns.get(F.ACTION_EXPERT),
            action_discrete=columns.get(F.ACTION_DISCRETE),
        )


def _check_dtype(key: str, value: np.ndarray) -> None:
    if not isinstance(value, np.ndarray):
        raise EpisodeDtypeError(f"'{key}' must be a numpy array, got {type(value).__name__}")
    dtype = str(value.dtype)
    if key in F.FIXED_DTYPES:
        expected = F.FIXED_DTYPES[key]
        rank = 2 if key in (F.ACTION, F.ACTION_EXPERT) else 1
        if dtype != expected or value.ndim != rank:
            raise EpisodeDtypeError(
                f"'{key}' must be {expected} with {rank} dims, got {dtype} with {value.ndim}; "
                f"convert it with .astype(np.{expected})"
            )
    elif F.is_image_key(key):
        if dtype != "uint8" or value.ndim != 4 or value.shape[-1] != 3:
            raise EpisodeDtypeError(
                f"camera '{key}' must be uint8 (T, H, W, 3), got {dtype}{list(value.shape)}"
            )
    elif dtype not in F.NUMERIC_DTYPES or value.ndim < 1:
        raise EpisodeDtypeError(
            f"observation '{key}' has dtype {dtype}; use one of {', '.join(F.NUMERIC_DTYPES)}"
        )
