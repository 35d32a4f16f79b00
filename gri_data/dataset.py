"""``open_dataset`` and ``create_writer``: the one factory for each direction."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gri_data.errors import DatasetExistsError, DatasetNotFoundError
from gri_data.stores.base import DatasetReader, EpisodeWriter, WriteMode
from gri_data.stores.lerobot_store import LeRobotReader, LeRobotWriter, is_lerobot_dataset
from gri_data.stores.mcap_store import McapReader, McapWriter, is_mcap_dataset

FORMATS = ("lerobot", "mcap")


def detect_format(path: str | Path) -> str:
    """``mcap`` or ``lerobot``, from what is on disk.

    Raises:
        DatasetNotFoundError: if the path is missing, empty, or in no known format.
    """
    root = Path(path)
    if not root.exists():
        raise DatasetNotFoundError(f"{root} does not exist; check the path")
    if root.is_dir() and not any(root.iterdir()):
        raise DatasetNotFoundError(f"{root} is empty; record into it with record-demos first")
    if is_mcap_dataset(root):
        return "mcap"
    if is_lerobot_dataset(root):
        return "lerobot"
    raise DatasetNotFoundError(
        f"{root} is not a gri-data dataset: expected an MCAP dataset (gri_dataset.json) "
        "or a LeRobot v3 dataset (meta/info.json)"
    )


def open_dataset(path: str | Path) -> DatasetReader:
    """Open a dataset for reading, whatever its format.

    Args:
        path: An MCAP dataset directory or a LeRobot v3 dataset root.

    Returns:
        A reader that streams episodes and supports ``reader[i]``.

    Raises:
        DatasetNotFoundError: if ``path`` holds no dataset.
    """
    fmt = detect_format(path)
    return McapReader(path) if fmt == "mcap" else LeRobotReader(path)


def create_writer(path: str | Path, fmt: str, mode: WriteMode = "create", **options: Any) -> EpisodeWriter:
    """A writer for ``fmt`` (``mcap`` or ``lerobot``) at ``path``.

    Args:
        path: The dataset directory.
        fmt: ``mcap`` or ``lerobot``.
        mode: ``create`` (refuses existing data), ``append`` or ``overwrite``.
        **options: Store-specific options (``camera_storage`` for LeRobot, ``chunk_size`` for MCAP).

    Raises:
        ValueError: for an unknown format.
    """
    root = Path(path)
    if (
        mode == "overwrite"
        and root.is_dir()
        and any(root.iterdir())
        and not (is_mcap_dataset(root) or is_lerobot_dataset(root))
    ):
        raise DatasetExistsError(
            f"{root} holds files but no gri-data dataset; refusing to overwrite it "
            "(choose an empty or new folder)"
        )
    if fmt == "mcap":
        return McapWriter(path, mode, **options)
    if fmt == "lerobot":
        return LeRobotWriter(path, mode, **options)
    raise ValueError(f"format '{fmt}' is unknown; use one of {', '.join(FORMATS)}")
