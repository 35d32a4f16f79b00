"""Minari datasets as a stream of ``Episode``s (Minari's N+1 observations -> ours + final)."""

from __future__ import annotations

import json
import os
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from gri_data import features as F
from gri_data.action_grid import ActionGrid
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.errors import DatasetError, DatasetNotFoundError

DEFAULT_FPS = 30.0


def find_minari(source: str) -> Path | None:
    """The ``data`` directory of a Minari dataset given as a path or a local dataset id."""
    path = Path(source)
    for candidate in (path / "data", path):
        if (candidate / "metadata.json").is_file():
            return candidate
    root = Path(os.environ.get("MINARI_DATASETS_PATH", Path.home() / ".minari" / "datasets"))
    candidate = root / source / "data"
    return candidate if (candidate / "metadata.json").is_file() else None


class MinariSource:
    """Reads a local Minari dataset; no download is ever attempted."""

    format = "minari"

    def __init__(self, data_path: Path) -> None:
        """Open the dataset at its ``data`` directory.

        Raises:
            DatasetNotFoundError: if it does not open.
        """
        import minari

        self.root = data_path
        try:
            self.dataset = minari.MinariDataset(str(data_path))
        except Exception as exc:  # noqa: BLE001 - minari raises several types
            raise DatasetNotFoundError(f"{data_path} does not open as a Minari dataset: {exc}") from exc
        self.dataset_id = str(self.dataset.spec.dataset_id)
        self.env_spec = self.dataset.spec.env_spec
        self.grid = _discrete_grid(self.dataset.action_space)
        self.fps = self._fps()

    def _fps(self) -> float:
        if self.env_spec is None:
            return DEFAULT_FPS
        try:
            env = gym.make(self.env_spec)
        except Exception:  # noqa: BLE001 - the env may not be installed; fall back
            return DEFAULT_FPS
        from gri_data.envs import env_fps

        fps = env_fps(env)
        env.close()
        return fps

    def __len__(self) -> int:
        """Number of episodes."""
        return int(self.dataset.total_episodes)

    def __iter__(self) -> Iterator[Episode]:
        """Episodes in Minari's order."""
        for data in self.dataset.iterate_episodes():
            yield self._episode(data)

    def _metadata(self, index: int) -> EpisodeMetadata:
        env_id = self.env_spec.id if self.env_spec is not None else "unknown"
        kwargs = _jsonable(dict(self.env_spec.kwargs)) if self.env_spec is not None else {}
        return EpisodeMetadata(
            env_id=env_id,
            env_config=kwargs,
            seed=None,
            source="expert",
            expert=f"minari:{self.dataset_id}",
            expert_settings={"algorithm_name": getattr(self.dataset.spec, "algorithm_name", None)},
            action_grid=self.grid.to_json() if self.grid else None,
            fps=self.fps,
            extra={
                "imported_from": "minari",
                "minari_dataset_id": self.dataset_id,
                "minari_episode": index,
            },
        )

    def _episode(self, data: Any) -> Episode:
        observations, final = _split_observations(data.observations, self.dataset_id)
        actions = np.asarray(data.actions)
        discrete = None
        if self.grid is not None:
            discrete = actions.astype(np.int64).reshape(-1)
            actions = self.grid.decode(discrete)
        return Episode(
            observations=observations,
            final_observation=final,
            action=np.asarray(actions, np.float32).reshape(len(actions), -1),
            reward=np.asarray(data.rewards, np.float32),
            terminated=np.asarray(data.terminations, bool),
            truncated=np.asarray(data.truncations, bool),
            metadata=self._metadata(int(data.id)),
            action_discrete=discrete,
        )


def _discrete_grid(space: gym.Space) -> ActionGrid | None:
    """A Discrete(n) action space is a one-axis grid of its indices."""
    if isinstance(space, gym.spaces.Discrete):
        return ActionGrid.from_values([np.arange(space.n, dtype=np.float32) + space.start], ["index"])
    if not isinstance(space, gym.spaces.Box):
        raise DatasetError(f"Minari action space {space} is not supported; only Box and Discrete are")
    return None


def _split_observations(obs: Any, dataset_id: str) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Minari's T+1 observations -> T per-step rows and the final observation."""
    if isinstance(obs, dict):
        items = {f"{F.OBSERVATION_PREFIX}{k}": np.asarray(v) for k, v in obs.items()}
    else:
        arr = np.asarray(obs)
        key = F.IMAGES_PREFIX + "minari" if arr.ndim == 4 and arr.dtype == np.uint8 else F.STATE
        items = {key: arr}
    for key, value in items.items():
        if isinstance(value.dtype, np.dtypes.ObjectDType) or value.ndim < 2:
            raise DatasetError(f"Minari dataset {dataset_id}: observation '{key}' is not a numeric array")
    return {k: v[:-1] for k, v in items.items()}, {k: v[-1] for k, v in items.items()}


def _jsonable(value: Any) -> Any:
    """Keep only what survives JSON (env kwargs can hold callables)."""
    try:
        json.dumps(value)
        return value
    except TypeError:
        if isinstance(value, dict):
            return {str(k): _jsonable(v) for k, v in value.items() if _is_plain(v)}
        return str(value)


def _is_plain(value: Any) -> bool:
    try:
        json.dumps(value)
        return True
    except TypeError:
        return isinstance(value, dict)
