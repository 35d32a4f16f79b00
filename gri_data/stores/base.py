"""The writer and reader interfaces shared by both stores, and the dataset-level info."""

from __future__ import annotations

import shutil
from abc import ABC, abstractmethod
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import Any, Literal, Self

from gri_data.action_grid import ActionGrid
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.errors import DatasetExistsError, DatasetNotFoundError, FeatureMismatchError
from gri_data.features import FeatureSpec

WriteMode = Literal["create", "append", "overwrite"]
WRITE_MODES: tuple[str, ...] = ("create", "append", "overwrite")
Format = Literal["mcap", "lerobot"]


@dataclass
class DatasetInfo:
    """What every episode of one dataset shares."""

    format: str
    features: FeatureSpec
    fps: float
    action_grid: ActionGrid | None

    @classmethod
    def from_episode(cls, fmt: str, episode: Episode) -> DatasetInfo:
        """The info a dataset gets from its first episode."""
        grid = episode.metadata.action_grid
        return cls(
            fmt,
            episode.feature_spec(),
            episode.metadata.fps,
            ActionGrid.from_json(grid) if grid else None,
        )

    def check(self, episode: Episode, where: str) -> None:
        """Raise if ``episode`` does not belong in this dataset.

        Raises:
            FeatureMismatchError: on a feature, fps or action-grid mismatch.
        """
        self.features.check(episode.feature_spec(), where)
        if episode.metadata.fps != self.fps:
            raise FeatureMismatchError(
                f"{where}: episode fps {episode.metadata.fps} differs from the dataset's {self.fps}"
            )
        grid = episode.metadata.action_grid
        theirs = ActionGrid.from_json(grid) if grid else None
        if theirs != self.action_grid:
            raise FeatureMismatchError(
                f"{where}: the episode's action grid differs from the dataset's; re-quantise it "
                "with convert-demos --actions or write a new dataset"
            )

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict."""
        return {
            "features": self.features.to_json(),
            "fps": self.fps,
            "action_grid": self.action_grid.to_json() if self.action_grid else None,
        }

    @classmethod
    def from_json(cls, fmt: str, data: dict[str, Any]) -> DatasetInfo:
        """Inverse of :meth:`to_json`."""
        grid = data.get("action_grid")
        return cls(
            fmt,
            FeatureSpec.from_json(data["features"]),
            float(data["fps"]),
            ActionGrid.from_json(grid) if grid else None,
        )


class EpisodeWriter(ABC):
    """``start -> add -> finish``, as a context manager; ``finish`` is idempotent.

    ``create`` refuses a non-empty target, ``append`` adds to an existing dataset of the same spec,
    and ``overwrite`` writes a complete new dataset beside the old one and swaps it in on
    ``finish``, so the old dataset survives any failure before that. ``staged=True`` does the same
    for ``create``: nothing appears at the root until ``finish`` (converters use it, so a failed
    conversion leaves no half-written output; recorders do not, so a crash keeps what was
    recorded).
    """

    format: str = ""

    def __init__(self, root: str | Path, mode: WriteMode = "create", staged: bool = False) -> None:
        """Prepare a writer; nothing touches the disk before :meth:`start`."""
        if mode not in WRITE_MODES:
            raise ValueError(f"write mode '{mode}' is unknown; use one of {', '.join(WRITE_MODES)}")
        self.root = Path(root)
        self.mode: WriteMode = mode
        self.staged = mode == "overwrite" or (staged and mode == "create")
        self.info: DatasetInfo | None = None
        self.episodes_written = 0
        self.existing_episodes = 0  # set by start() in append mode
        self._started = False
        self._finished = False

    @property
    def target(self) -> Path:
        """Where episodes are written now: the root, or a staging folder beside it."""
        if self.staged:
            return self.root.with_name(f".{self.root.name}.partial")
        return self.root

    def start(self) -> None:
        """Check the target against the mode.

        Raises:
            DatasetExistsError: for ``create`` into a non-empty folder.
            DatasetNotFoundError: for ``append`` to a missing dataset.
        """
        if self._started:
            return
        exists = self.root.exists() and any(self.root.iterdir())
        if self.mode == "create" and exists:
            raise DatasetExistsError(
                f"{self.root} already holds data; use append or overwrite mode "
                "(--append / --overwrite) or choose another path"
            )
        if self.mode == "append":
            if not exists:
                raise DatasetNotFoundError(f"{self.root}: nothing to append to; use create mode")
            self.info = self._open_existing()
        if self.staged and self.target.exists():
            shutil.rmtree(self.target)
        self._started = True

    def add(self, episode: Episode) -> None:
        """Write one episode.

        Raises:
            FeatureMismatchError: if it does not match the dataset's features, fps or grid.
        """
        if self._finished:
            raise RuntimeError("this writer is finished; open a new one with mode='append'")
        self.start()
        if self.info is None:
            self.info = DatasetInfo.from_episode(self.format, episode)
            self._create(self.info)
        else:
            self.info.check(episode, str(self.root))
        self._write(episode)
        self.episodes_written += 1

    def finish(self) -> None:
        """Flush everything and, when overwriting, swap the new dataset in. Idempotent."""
        if self._finished:
            return
        self._finished = True
        if not self._started:
            return
        self._close()
        if self.staged and self.target.exists():
            old = self.root.with_name(f".{self.root.name}.old")
            if self.root.exists():
                self.root.rename(old)  # an empty folder from create mode moves aside too
            self.target.rename(self.root)
            shutil.rmtree(old, ignore_errors=True)

    def abort(self) -> None:
        """Stop without publishing: an overwrite leaves the old dataset as it was."""
        self._finished = True
        self._abort()
        if self.staged:
            shutil.rmtree(self.target, ignore_errors=True)

    def __enter__(self) -> Self:
        """Start the writer."""
        self.start()
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        """Finish on success, abort on an exception."""
        if exc_type is None:
            self.finish()
        else:
            self.abort()

    @abstractmethod
    def _open_existing(self) -> DatasetInfo:
        """Read the info of the dataset being appended to."""

    @abstractmethod
    def _create(self, info: DatasetInfo) -> None:
        """Create an empty dataset at :attr:`target` for ``info``."""

    @abstractmethod
    def _write(self, episode: Episode) -> None:
        """Write one checked episode."""

    @abstractmethod
    def _close(self) -> None:
        """Flush and close; called once by :meth:`finish`."""

    def _abort(self) -> None:
        """Release resources after a failure (default: close)."""
        self._close()


class DatasetReader(ABC):
    """Episodes streamed one at a time, with random access by index."""

    root: Path
    info: DatasetInfo

    @abstractmethod
    def __len__(self) -> int:
        """Number of readable episodes."""

    @abstractmethod
    def __getitem__(self, index: int) -> Episode:
        """Load episode ``index`` (0-based; negative counts from the end)."""

    @abstractmethod
    def episode_metadata(self, index: int) -> EpisodeMetadata:
        """The metadata of one episode, without loading its arrays."""

    @abstractmethod
    def episode_lengths(self) -> list[int]:
        """The number of steps of every episode, without loading arrays."""

    @property
    def format(self) -> str:
        """``mcap`` or ``lerobot``."""
        return self.info.format

    @property
    def num_frames(self) -> int:
        """Total steps over all episodes."""
        return sum(self.episode_lengths())

    def __iter__(self) -> Iterator[Episode]:
        """Stream the episodes in order; only one is in memory at a time."""
        for i in range(len(self)):
            yield self[i]

    def _index(self, index: int) -> int:
        n = len(self)
        if not -n <= index < n:
            raise IndexError(f"episode {index} out of range: {self.root} has {n} episodes")
        return index % n
