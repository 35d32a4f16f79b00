"""Streaming conversion between stores, Minari import, and (re-)quantisation onto a grid."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

from converters.minari_source import MinariSource, find_minari
from gri_data.action_grid import ActionGrid
from gri_data.dataset import create_writer, open_dataset
from gri_data.envs import EnvSpec, make_env
from gri_data.episode import Episode
from gri_data.errors import DatasetNotFoundError, FeatureMismatchError, GriDataError
from gri_data.grids import grid_for

FORMATS = ("lerobot", "mcap")


@dataclass
class ConvertConfig:
    """One conversion; validated on construction.

    Attributes:
        src: A dataset directory (MCAP or LeRobot), a Minari dataset path, or a local Minari id.
        dst: The output directory; it must not hold data unless ``overwrite``.
        to: ``lerobot`` or ``mcap``; None converts to the other format (Minari -> lerobot).
        actions: A grid spec to quantise onto (``27x4``): adds ``action.discrete`` to a dataset
            without one, or re-quantises one on another grid.
        overwrite: Replace ``dst`` once the new dataset is complete.
        camera_storage: LeRobot camera storage, ``video`` or ``image`` (lossless).
    """

    src: str
    dst: Path
    to: str | None = None
    actions: str | None = None
    overwrite: bool = False
    camera_storage: str = "video"

    def __post_init__(self) -> None:
        """Check the values."""
        self.dst = Path(self.dst)
        if self.to is not None and self.to not in FORMATS:
            raise ValueError(f"--to must be lerobot or mcap, got '{self.to}'")
        if self.camera_storage not in ("video", "image"):
            raise ValueError(f"--camera-storage must be video or image, got '{self.camera_storage}'")
        src, dst = Path(self.src).resolve(), self.dst.resolve()
        if src == dst or src in dst.parents or dst in src.parents:
            raise ValueError(f"source {src} and destination {dst} overlap; choose a DST outside the source")


@dataclass
class ConvertSummary:
    """What a conversion did."""

    source_format: str
    target_format: str
    episodes: int = 0
    frames: int = 0
    quantised: str | None = None
    notes: list[str] = dataclasses.field(default_factory=list)


def open_source(src: str) -> tuple[Iterable[Episode], str, int]:
    """The episodes of ``src``, its format, and its episode count.

    Raises:
        DatasetNotFoundError: if ``src`` is neither a dataset nor a local Minari dataset.
    """
    minari_path = find_minari(src)
    if minari_path is not None:
        source = MinariSource(minari_path)
        return source, "minari", len(source)
    if not Path(src).exists():
        raise DatasetNotFoundError(
            f"{src} is neither a dataset folder nor a Minari dataset id under MINARI_DATASETS_PATH"
        )
    reader = open_dataset(src)
    return reader, reader.format, len(reader)


def convert(config: ConvertConfig, on_episode: Callable[[Episode], None] | None = None) -> ConvertSummary:
    """Convert ``config.src`` into ``config.dst``, one episode in memory at a time.

    The output is staged beside ``dst`` and appears only when complete, so a failed conversion
    leaves nothing half-written (and, with ``overwrite``, the old dataset intact).

    Raises:
        GriDataError: for a missing source, an existing destination, or incompatible features.
    """
    episodes, source_format, _ = open_source(config.src)
    target = config.to or ("mcap" if source_format == "lerobot" else "lerobot")
    summary = ConvertSummary(source_format, target)
    options = {"camera_storage": config.camera_storage} if target == "lerobot" else {}
    writer = create_writer(
        config.dst, target, "overwrite" if config.overwrite else "create", staged=True, **options
    )
    requantiser: _Requantiser | None = None
    with writer:
        for episode in episodes:
            if config.actions is not None:
                if requantiser is None:
                    requantiser = _Requantiser.for_episode(episode, config.actions, summary)
                episode = requantiser(episode)
            writer.add(episode)
            summary.episodes += 1
            summary.frames += episode.length
            if on_episode is not None:
                on_episode(episode)
    if summary.episodes == 0:
        summary.notes.append("the source has no episodes; nothing was written")
    return summary


@dataclass
class _Requantiser:
    """Puts ``action.discrete`` on one grid, from the expert's command where it was recorded."""

    grid: ActionGrid

    @classmethod
    def for_episode(cls, episode: Episode, spec: str, summary: ConvertSummary) -> _Requantiser:
        env_id = episode.metadata.env_id
        try:
            env = make_env(EnvSpec(env_id, dict(episode.metadata.env_config)))
        except GriDataError as exc:
            raise FeatureMismatchError(f"--actions needs the dataset's env to choose a grid: {exc}") from exc
        grid = grid_for(env_id, env.action_space, spec)
        env.close()
        if grid is None:
            raise FeatureMismatchError(f"--actions {spec} gives no grid; leave --actions out instead")
        if len(grid.axes) != episode.action.shape[1]:
            raise FeatureMismatchError(
                f"grid {grid.spec} has {len(grid.axes)} axes but the actions have {episode.action.shape[1]}"
            )
        old = episode.metadata.action_grid
        if old is None:
            summary.notes.append(f"added action.discrete by quantising onto {grid.spec}")
        elif ActionGrid.from_json(old) != grid:
            summary.notes.append(
                f"re-quantised from {ActionGrid.from_json(old).spec} to {grid.spec}: action.discrete "
                "indices change; action (what was executed) stays as recorded"
            )
        summary.quantised = grid.spec
        return cls(grid)

    def __call__(self, episode: Episode) -> Episode:
        # the index must name what the env executed, or (s, a, s') would not match (noise steps)
        old = episode.metadata.action_grid
        extra = {
            **episode.metadata.extra,
            "quantised_after_recording": ActionGrid.from_json(old).spec if old else None,
        }
        metadata = dataclasses.replace(episode.metadata, action_grid=self.grid.to_json(), extra=extra)
        index = self.grid.encode(episode.action).reshape(-1)
        return dataclasses.replace(episode, action_discrete=index, metadata=metadata)
