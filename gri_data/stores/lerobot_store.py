"""The LeRobot v3 store, written through lerobot's ``create / add_frame / save_episode / finalize``.

lerobot keeps per-step columns; what it has no place for lives beside its files under
``meta/gri_data/``, which lerobot neither reads nor deletes and ``push_to_hub`` uploads:

* ``meta/gri_data/info.json``: our feature spec (exact dtypes and shapes), fps and action grid;
* ``meta/gri_data/episodes.jsonl``: one metadata record per episode, in episode order;
* ``meta/gri_data/final_observation/episode_000000.npz``: the observation after the last step.

Scalar features (``next.reward``, ``next.done``, ``action.discrete``) are stored with shape (1,),
as lerobot requires, and squeezed back on reading. Cameras are ``video`` features by default,
because the Hugging Face LeRobot visualizer shows only video; video is lossy, so
``camera_storage="image"`` (PNG frames) is offered for bit-exact images.
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import threading
from pathlib import Path
from typing import Any, Literal

import numpy as np

from gri_data import features as F
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.errors import CorruptEpisodeError, DatasetError, DatasetNotFoundError, UnsafePathError
from gri_data.features import Feature, FeatureSpec
from gri_data.stores.base import DatasetInfo, DatasetReader, EpisodeWriter, WriteMode
from gri_data.stores.card import write_card

LEROBOT_INFO = "meta/info.json"
SIDECAR_DIR = "meta/gri_data"
SIDECAR_INFO = f"{SIDECAR_DIR}/info.json"
SIDECAR_EPISODES = f"{SIDECAR_DIR}/episodes.jsonl"
SIDECAR_FINAL = f"{SIDECAR_DIR}/final_observation"
DEFAULT_TASK = "expert demonstration"
CameraStorage = Literal["video", "image"]


def is_lerobot_dataset(path: Path) -> bool:
    """Whether ``path`` looks like a LeRobot v3 dataset root."""
    info = path / LEROBOT_INFO
    if not info.is_file():
        return False
    try:
        return str(json.loads(info.read_text()).get("codebase_version", "")).startswith("v3")
    except (OSError, ValueError):
        return False


def _repo_id(root: Path) -> str:
    return f"local/{root.name or 'dataset'}"


def _lerobot_feature(key: str, feat: Feature, camera_storage: CameraStorage) -> dict[str, Any]:
    if F.is_image_key(key):
        return {
            "dtype": camera_storage,
            "shape": feat.shape,
            "names": ["height", "width", "channels"],
        }
    shape = feat.shape or (1,)
    return {"dtype": feat.dtype, "shape": shape, "names": None}


class LeRobotWriter(EpisodeWriter):
    """Writes episodes into a LeRobot v3 dataset."""

    format = "lerobot"

    def __init__(
        self,
        root: str | Path,
        mode: WriteMode = "create",
        staged: bool = False,
        camera_storage: CameraStorage = "video",
        task: str = DEFAULT_TASK,
    ) -> None:
        """Prepare a writer.

        Args:
            root: The dataset root.
            mode: ``create``, ``append`` or ``overwrite``.
            staged: Publish the dataset only on ``finish`` (see ``EpisodeWriter``).
            camera_storage: ``video`` (lossy, shown by the HF visualizer) or ``image`` (PNG).
            task: The lerobot task string of every frame.
        """
        super().__init__(root, mode, staged)
        if camera_storage not in ("video", "image"):
            raise ValueError(f"camera_storage '{camera_storage}' is unknown; use video or image")
        self.camera_storage: CameraStorage = camera_storage
        self.task = task
        self._dataset: Any = None
        self._next_index = 0

    def _open_existing(self) -> DatasetInfo:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        reader = LeRobotReader(self.root)
        if not (self.root / SIDECAR_INFO).is_file():
            raise DatasetError(
                f"{self.root} has no {SIDECAR_INFO}; only gri-data datasets can be appended to"
            )
        with _quiet_lerobot():
            self._dataset = LeRobotDataset.resume(_repo_id(self.root), root=self.root)
        self._next_index = self.existing_episodes = len(reader)
        self.camera_storage = reader.camera_storage
        return reader.info

    def _create(self, info: DatasetInfo) -> None:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        if self.target.exists() and not any(self.target.iterdir()):
            self.target.rmdir()  # lerobot creates the root itself
        features = {k: _lerobot_feature(k, f, self.camera_storage) for k, f in info.features.features.items()}
        small = [k for k in info.features.image_keys if min(info.features.features[k].shape[:2]) < 32]
        if small and self.camera_storage == "video":
            raise DatasetError(
                f"cameras {small} are smaller than 32 px, which the AV1 video encoder cannot take; "
                "render larger frames or store them with camera_storage='image'"
            )
        if info.fps != int(info.fps):
            raise DatasetError(f"LeRobot needs an integer fps, got {info.fps}; record at an integer rate")
        with _quiet_lerobot():
            self._dataset = LeRobotDataset.create(
                _repo_id(self.root),
                fps=int(info.fps),
                features=features,
                root=self.target,
                use_videos=self.camera_storage == "video",
            )
        sidecar = {"camera_storage": self.camera_storage, **info.to_json()}
        (self.target / SIDECAR_FINAL).mkdir(parents=True, exist_ok=True)
        _write_text_atomic(self.target / SIDECAR_INFO, json.dumps(sidecar, indent=2, sort_keys=True))

    def _write(self, episode: Episode) -> None:
        columns = episode.columns()
        scalar = {k for k, v in columns.items() if v.ndim == 1}
        if any(F.is_image_key(k) for k in columns):
            # Frames go through add_frame, which writes them where lerobot's encoder expects them.
            for t in range(episode.length):
                frame: dict[str, Any] = {
                    k: (v[t : t + 1] if k in scalar else v[t]) for k, v in columns.items()
                }
                frame["task"] = self.task
                self._dataset.add_frame(frame)
            with _quiet_lerobot():
                self._dataset.save_episode()
        else:
            with _quiet_lerobot(), _without_image_embedding():
                self._dataset.save_episode(episode_data=self._episode_buffer(columns, scalar))
        index = self._next_index
        self._next_index += 1
        final_path = self.target / SIDECAR_FINAL / f"episode_{index:06d}.npz"
        with open(final_path, "wb") as stream:
            np.savez(stream, allow_pickle=False, **episode.final_observation)
        with open(self.target / SIDECAR_EPISODES, "a") as stream:
            stream.write(json.dumps({"episode_index": index, **episode.metadata_record()}) + "\n")

    def _episode_buffer(self, columns: dict[str, np.ndarray], scalar: set[str]) -> dict[str, Any]:
        """A whole state-only episode in the form ``save_episode(episode_data=...)`` takes.

        This is what ``add_frame`` would have accumulated frame by frame (lerobot validates each
        frame there; here the first frame is validated the same way and the rest share its dtypes
        and shapes), without the per-frame Python work.
        """
        from lerobot.datasets.feature_utils import validate_frame

        length = len(next(iter(columns.values())))
        first = {k: (v[0:1] if k in scalar else v[0]) for k, v in columns.items()}
        validate_frame({**first, "task": self.task}, self._dataset.meta.features)
        buffer: dict[str, Any] = {
            "size": length,
            "task": [self.task] * length,
            "episode_index": self._dataset.meta.total_episodes,
            "frame_index": np.arange(length, dtype=np.int64),
            "timestamp": np.arange(length) / self._dataset.meta.fps,
            "index": None,  # set by save_episode
            "task_index": None,  # set by save_episode
        }
        buffer.update({k: (v[:, None] if k in scalar else v) for k, v in columns.items()})
        return buffer

    def _close(self) -> None:
        if self._dataset is not None:
            with _quiet_lerobot():
                self._dataset.finalize()
        if self.info is not None and (self.target / SIDECAR_EPISODES).is_file():
            write_card(self.target, self.info, read_records(self.target))


def read_records(root: Path) -> list[dict[str, Any]]:
    """The per-episode metadata records of the sidecar, in episode order."""
    path = root / SIDECAR_EPISODES
    if not path.is_file():
        return []
    records = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return sorted(records, key=lambda r: int(r["episode_index"]))


def _numpy_column(column: Any, feat: Feature) -> np.ndarray:
    """An Arrow column (scalars or fixed-size lists, possibly nested) as a (T, *shape) array."""
    array = column.combine_chunks()
    while hasattr(array, "flatten") and hasattr(array.type, "value_type"):
        array = array.flatten()
    values = array.to_numpy(zero_copy_only=False)
    return values.astype(feat.dtype, copy=False).reshape(len(column), *feat.shape)


def _write_text_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text)
    os.replace(tmp, path)


def _without_image_embedding() -> Any:
    """Skip lerobot's image-embedding pass while saving an episode that holds no images.

    lerobot's ``save_episode`` runs ``embed_images`` on every episode: a ``datasets.map`` of
    ``embed_table_storage`` one row at a time, which only changes image columns. Without images
    it returns the table unchanged and costs ~0.5 ms per frame, most of the store's time. The
    result is identical (``tests/gri_data/stores/test_lerobot_bulk.py`` compares it with
    lerobot's own loop); if lerobot moves the function, this does nothing.
    """
    import lerobot.datasets.dataset_writer as writer_module

    original = getattr(writer_module, "embed_images", None)

    @contextlib.contextmanager
    def patched() -> Any:
        if original is None:
            yield
            return
        with _EMBED_LOCK:
            writer_module.embed_images = _unchanged
            try:
                yield
            finally:
                writer_module.embed_images = original

    return patched()


def _unchanged(dataset: Any) -> Any:
    return dataset


_EMBED_LOCK = threading.Lock()


@contextlib.contextmanager
def _quiet_lerobot() -> Any:
    """Lerobot logs every episode at INFO; keep our progress bars readable."""
    logger = logging.getLogger("lerobot")
    level = logger.level
    logger.setLevel(logging.WARNING)
    try:
        yield
    finally:
        logger.setLevel(level)


class LeRobotReader(DatasetReader):
    """Reads a LeRobot v3 dataset through lerobot, restoring gri-data's metadata when present."""

    def __init__(self, root: str | Path) -> None:
        """Open the dataset (lazily: arrays are read per episode).

        Raises:
            DatasetNotFoundError: if ``root`` is not a LeRobot v3 dataset.
        """
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.root = Path(root)
        if not is_lerobot_dataset(self.root):
            raise DatasetNotFoundError(f"{self.root} is not a LeRobot v3 dataset (no {LEROBOT_INFO})")
        with _quiet_lerobot():
            self.dataset = LeRobotDataset(_repo_id(self.root), root=self.root)
        self.meta = self.dataset.meta
        self.has_sidecar = (self.root / SIDECAR_INFO).is_file()
        if self.has_sidecar:
            sidecar = json.loads((self.root / SIDECAR_INFO).read_text())
            self.info = DatasetInfo.from_json("lerobot", sidecar)
            self.camera_storage: CameraStorage = sidecar.get("camera_storage", "video")
        else:
            self.info = DatasetInfo("lerobot", self._spec_from_lerobot(), float(self.meta.fps), None)
            self.camera_storage = "video"
        self._records = {int(r["episode_index"]): r for r in read_records(self.root)}

    def _spec_from_lerobot(self) -> FeatureSpec:
        """Our spec from lerobot's features: known keys only; (1,) scalars become ()."""
        out: dict[str, Feature] = {}
        for key, feat in self.meta.features.items():
            if not (key in F.FIXED_DTYPES or F.is_observation_key(key)):
                continue
            if feat["dtype"] in ("video", "image"):
                out[key] = Feature("uint8", tuple(feat["shape"]))
            elif key in (F.REWARD, F.DONE, F.TRUNCATED, F.ACTION_DISCRETE):
                out[key] = Feature(F.FIXED_DTYPES[key], ())
            else:
                out[key] = Feature(feat["dtype"], tuple(feat["shape"]))
        if F.ACTION not in out:
            raise DatasetError(f"{self.root} has no '{F.ACTION}' feature; gri-data needs actions")
        return FeatureSpec(out)

    def __len__(self) -> int:
        """Number of episodes."""
        return int(self.meta.total_episodes)

    def episode_lengths(self) -> list[int]:
        """Steps per episode, from lerobot's episode table."""
        return [int(n) for n in self.meta.episodes["length"]]

    def episode_metadata(self, index: int) -> EpisodeMetadata:
        """Our metadata record, or defaults from lerobot's info when there is none."""
        index = self._index(index)
        record = self._records.get(index)
        if record is not None:
            return EpisodeMetadata.from_json(record)
        return EpisodeMetadata(
            env_id="unknown",
            fps=float(self.meta.fps),
            source="expert",
            extra={"imported_from": "lerobot"},
        )

    def __getitem__(self, index: int) -> Episode:
        """Load one episode."""
        index = self._index(index)
        episode = self.meta.episodes[index]
        start, stop = int(episode["dataset_from_index"]), int(episode["dataset_to_index"])
        # Arrow, not lerobot's torch transform, which casts float64 to float32.
        table = self.dataset.hf_dataset.with_format("arrow")[start:stop]
        columns: dict[str, np.ndarray] = {}
        for key, feat in self.info.features.features.items():
            if F.is_image_key(key):
                columns[key] = self._camera(key, index, stop - start, table)
            elif key in table.column_names:
                columns[key] = _numpy_column(table.column(key), feat)
        self._fill_defaults(columns, stop - start)
        final = self._final_observation(index, columns)
        return Episode.from_columns(columns, final, self.episode_metadata(index))

    def _camera(self, key: str, index: int, length: int, table: Any) -> np.ndarray:
        if key in self.meta.video_keys:
            from lerobot.datasets.video_utils import decode_video_frames

            episode = self.meta.episodes[index]
            offset = float(episode[f"videos/{key}/from_timestamp"])
            path = (self.root / self.meta.get_video_file_path(index, key)).resolve()
            if self.root.resolve() not in path.parents:
                raise UnsafePathError(f"video path {path} escapes the dataset root {self.root}")
            times = [offset + t / self.meta.fps for t in range(length)]
            frames = decode_video_frames(path, times, 1e-4, "pyav", return_uint8=True)
            return np.ascontiguousarray(frames.numpy().transpose(0, 2, 3, 1))
        from PIL import Image

        images = table.column(key).to_pylist()
        return np.stack([np.asarray(Image.open(io.BytesIO(img["bytes"])).convert("RGB")) for img in images])

    @staticmethod
    def _fill_defaults(columns: dict[str, np.ndarray], length: int) -> None:
        """Defaults for a dataset recorded without rewards or end flags."""
        columns.setdefault(F.REWARD, np.zeros(length, np.float32))
        columns.setdefault(F.DONE, np.zeros(length, bool))
        if F.TRUNCATED not in columns:
            truncated = np.zeros(length, bool)
            truncated[-1:] = ~columns[F.DONE][-1:]
            columns[F.TRUNCATED] = truncated

    def _final_observation(self, index: int, columns: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
        path = self.root / SIDECAR_FINAL / f"episode_{index:06d}.npz"
        if path.is_file():
            try:
                with np.load(path, allow_pickle=False) as data:
                    return {k: data[k] for k in data.files}
            except (OSError, ValueError) as exc:
                raise CorruptEpisodeError(f"{path} does not load ({exc}); the file is damaged") from exc
        # Without our sidecar the observation after the last step is unknown; repeat the last one.
        return {k: v[-1].copy() for k, v in columns.items() if F.is_observation_key(k)}
