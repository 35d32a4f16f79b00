"""The MCAP store: one indexed, zstd-compressed ``.mcap`` file per episode, openable in Foxglove.

Layout of a dataset directory::

    ROOT/gri_dataset.json              format marker, feature spec, fps, action grid
    ROOT/episodes/episode_000000.mcap  one file per episode

Inside each file:

* ``/step`` (protobuf ``gri_data.Step``): one message per step holding every numeric feature
  (``observation_state``, ``action``, ``action_discrete``, ``next_reward``, ...), stamped at the
  dataset's fps so the file plays on a timeline and each field plots in Foxglove.
* ``/observation/images/<name>`` (``foxglove.RawImage``, ``rgb8``): one frame per step plus the
  final observation's frame.
* ``/final_observation`` (protobuf ``gri_data.FinalObservation``): the numeric observation after the
  last step.
* a metadata record ``gri_data.episode`` with the episode metadata as JSON.
"""

from __future__ import annotations

import json
import os
import re
import warnings
from pathlib import Path
from typing import IO, Any

import numpy as np
from foxglove_schemas_protobuf.RawImage_pb2 import RawImage
from mcap.reader import make_reader
from mcap.writer import CompressionType
from mcap.writer import Writer as McapFileWriter
from mcap_protobuf.schema import build_file_descriptor_set

from gri_data import features as F
from gri_data.episode import Episode, EpisodeMetadata
from gri_data.errors import CorruptEpisodeError, CorruptEpisodeWarning, DatasetNotFoundError
from gri_data.stores.base import DatasetInfo, DatasetReader, EpisodeWriter, WriteMode
from gri_data.stores.protowire import StepCodec
from gri_data.version import __version__

INFO_FILE = "gri_dataset.json"
EPISODES_DIR = "episodes"
EPISODE_PATTERN = re.compile(r"^episode_(\d{6,})\.mcap$")
STEP_TOPIC = "/step"
FINAL_TOPIC = "/final_observation"
METADATA_NAME = "gri_data.episode"
FORMAT_VERSION = 1


def episode_file_name(index: int) -> str:
    """The file name of episode ``index``."""
    return f"episode_{index:06d}.mcap"


def image_topic(key: str) -> str:
    """The topic of a camera: ``observation.images.front`` -> ``/observation/images/front``."""
    return "/" + key.replace(".", "/")


def is_mcap_dataset(path: Path) -> bool:
    """Whether ``path`` is an MCAP dataset directory written by this store."""
    return (path / INFO_FILE).is_file() and (path / EPISODES_DIR).is_dir()


def _write_json_atomic(path: Path, data: dict[str, Any]) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True))
    os.replace(tmp, path)


class _Codecs:
    """The step and final-observation codecs of one feature spec."""

    def __init__(self, spec: F.FeatureSpec) -> None:
        numeric = {k: f for k, f in spec.features.items() if not F.is_image_key(k)}
        self.step = StepCodec("gri_data.Step", numeric)
        self.final = StepCodec(
            "gri_data.FinalObservation",
            {k: f for k, f in numeric.items() if F.is_observation_key(k)},
        )
        self.images = spec.image_keys


class McapWriter(EpisodeWriter):
    """Writes episodes as MCAP files; each file is renamed into place only once complete."""

    format = "mcap"

    def __init__(
        self,
        root: str | Path,
        mode: WriteMode = "create",
        staged: bool = False,
        chunk_size: int = 4 * 1024 * 1024,
    ) -> None:
        """Prepare a writer.

        Args:
            root: The dataset directory.
            mode: ``create``, ``append`` or ``overwrite``.
            staged: Publish the dataset only on ``finish`` (see ``EpisodeWriter``).
            chunk_size: MCAP chunk size in bytes before compression.
        """
        super().__init__(root, mode, staged)
        self.chunk_size = chunk_size
        self._first_index = 0
        self._codecs: _Codecs | None = None

    def _open_existing(self) -> DatasetInfo:
        reader = McapReader(self.root)
        self._first_index = reader.next_index
        self.existing_episodes = len(reader)
        return reader.info

    def _create(self, info: DatasetInfo) -> None:
        (self.target / EPISODES_DIR).mkdir(parents=True, exist_ok=True)
        data = {"format": "gri-data-mcap", "format_version": FORMAT_VERSION, "writer": __version__}
        data.update(info.to_json())
        _write_json_atomic(self.target / INFO_FILE, data)

    def _write(self, episode: Episode) -> None:
        assert self.info is not None
        if self._codecs is None:
            self._codecs = _Codecs(self.info.features)
        name = episode_file_name(self._first_index + self.episodes_written)
        final = self.target / EPISODES_DIR / name
        tmp = final.with_name(f".{name}.tmp")
        try:
            with open(tmp, "wb") as stream:
                self._write_file(stream, episode, self._codecs)
            os.replace(tmp, final)
        finally:
            tmp.unlink(missing_ok=True)

    def _write_file(self, stream: IO[bytes], episode: Episode, codecs: _Codecs) -> None:
        assert self.info is not None
        writer = McapFileWriter(stream, chunk_size=self.chunk_size, compression=CompressionType.ZSTD)
        writer.start(profile="", library=f"gri-data {__version__}")
        columns = episode.columns()
        dt_ns = 1e9 / self.info.fps
        times = [round(t * dt_ns) for t in range(episode.length + 1)]

        step_channel = _register(
            writer, STEP_TOPIC, codecs.step.message_name, codecs.step.file_descriptor_set()
        )
        for t, row in enumerate(codecs.step.encode(columns)):
            writer.add_message(
                step_channel,
                log_time=times[t],
                data=row.tobytes(),
                publish_time=times[t],
                sequence=t,
            )
        if codecs.final.fields:
            channel = _register(
                writer, FINAL_TOPIC, codecs.final.message_name, codecs.final.file_descriptor_set()
            )
            final = {k: v[None] for k, v in episode.final_observation.items()}
            data = codecs.final.encode(final)[0].tobytes()
            writer.add_message(channel, log_time=times[-1], data=data, publish_time=times[-1], sequence=0)
        if codecs.images:
            schema = writer.register_schema(
                "foxglove.RawImage",
                "protobuf",
                build_file_descriptor_set(RawImage).SerializeToString(),
            )
            for key in codecs.images:
                self._write_camera(writer, schema, key, columns[key], episode.final_observation[key], times)
        writer.add_metadata(
            METADATA_NAME,
            {
                "episode": json.dumps(episode.metadata_record()),
                "format_version": str(FORMAT_VERSION),
            },
        )
        writer.finish()

    @staticmethod
    def _write_camera(
        writer: McapFileWriter,
        schema: int,
        key: str,
        frames: np.ndarray,
        final: np.ndarray,
        times: list[int],
    ) -> None:
        channel = writer.register_channel(image_topic(key), "protobuf", schema)
        for t, frame in enumerate([*frames, final]):
            height, width = frame.shape[:2]
            msg = RawImage(
                frame_id=F.camera_name(key),
                width=width,
                height=height,
                encoding="rgb8",
                step=width * 3,
                data=np.ascontiguousarray(frame).tobytes(),
            )
            msg.timestamp.FromNanoseconds(times[t])
            writer.add_message(
                channel,
                log_time=times[t],
                data=msg.SerializeToString(),
                publish_time=times[t],
                sequence=t,
            )

    def _close(self) -> None:
        pass


def _register(writer: McapFileWriter, topic: str, name: str, schema: bytes) -> int:
    schema_id = writer.register_schema(name, "protobuf", schema)
    return writer.register_channel(topic, "protobuf", schema_id)


class McapReader(DatasetReader):
    """Reads an MCAP dataset directory; unreadable files are skipped with a warning."""

    def __init__(self, root: str | Path) -> None:
        """Open the dataset and index its readable episode files.

        Raises:
            DatasetNotFoundError: if ``root`` is not an MCAP dataset.
        """
        self.root = Path(root)
        if not is_mcap_dataset(self.root):
            raise DatasetNotFoundError(f"{self.root} is not an MCAP dataset (no {INFO_FILE})")
        data = json.loads((self.root / INFO_FILE).read_text())
        self.info = DatasetInfo.from_json("mcap", data)
        self._codecs = _Codecs(self.info.features)
        self.files: list[Path] = []
        self._lengths: list[int] = []
        self.next_index = 0
        numbered = [
            (EPISODE_PATTERN.match(p.name), p) for p in (self.root / EPISODES_DIR).iterdir() if p.is_file()
        ]
        for match, path in sorted(((m, p) for m, p in numbered if m), key=lambda mp: int(mp[0].group(1))):
            self.next_index = max(self.next_index, int(match.group(1)) + 1)
            length = self._probe(path)
            if length is not None:
                self.files.append(path)
                self._lengths.append(length)

    @staticmethod
    def _probe(path: Path) -> int | None:
        """The step count from the file's summary, or None (with a warning) if it is unreadable."""
        try:
            with open(path, "rb") as stream:
                summary = make_reader(stream).get_summary()
            if summary is None or summary.statistics is None:
                raise CorruptEpisodeError("no summary section")
            channel = next(c.id for c in summary.channels.values() if c.topic == STEP_TOPIC)
            return int(summary.statistics.channel_message_counts.get(channel, 0))
        except Exception as exc:  # noqa: BLE001 - any decode failure means "skip this file"
            warnings.warn(
                f"skipping unreadable episode file {path} ({type(exc).__name__}: {exc}); "
                "the other episodes are kept",
                CorruptEpisodeWarning,
                stacklevel=3,
            )
            return None

    def __len__(self) -> int:
        """Number of readable episodes."""
        return len(self.files)

    def episode_lengths(self) -> list[int]:
        """Steps per episode, from the files' summaries."""
        return list(self._lengths)

    def episode_metadata(self, index: int) -> EpisodeMetadata:
        """The metadata record of one episode."""
        with open(self.files[self._index(index)], "rb") as stream:
            return self._metadata(make_reader(stream), self.files[index])

    @staticmethod
    def _metadata(reader: Any, path: Path) -> EpisodeMetadata:
        for record in reader.iter_metadata():
            if record.name == METADATA_NAME:
                return EpisodeMetadata.from_json(json.loads(record.metadata["episode"]))
        raise CorruptEpisodeError(f"{path} has no '{METADATA_NAME}' metadata record")

    def __getitem__(self, index: int) -> Episode:
        """Load one episode, bit-exactly as written."""
        path = self.files[self._index(index)]
        topics: dict[str, list[bytes]] = {}
        with open(path, "rb") as stream:
            reader = make_reader(stream)
            metadata = self._metadata(reader, path)
            for _, channel, message in reader.iter_messages(log_time_order=True):
                topics.setdefault(channel.topic, []).append(message.data)
        columns = self._codecs.step.decode(topics.get(STEP_TOPIC, []), str(path))
        final: dict[str, np.ndarray] = {}
        if self._codecs.final.fields:
            if len(topics.get(FINAL_TOPIC, [])) != 1:
                raise CorruptEpisodeError(f"{path} lacks its {FINAL_TOPIC} message")
            final = {k: v[0] for k, v in self._codecs.final.decode(topics[FINAL_TOPIC], str(path)).items()}
        for key in self._codecs.images:
            frames = [_decode_image(m, path) for m in topics.get(image_topic(key), [])]
            shape = self.info.features.features[key].shape
            if len(frames) != len(columns[F.REWARD]) + 1:
                raise CorruptEpisodeError(f"{path}: camera '{key}' has {len(frames)} frames")
            stacked = np.stack(frames) if frames else np.zeros((0, *shape), np.uint8)
            columns[key], final[key] = stacked[:-1], stacked[-1]
        return Episode.from_columns(columns, final, metadata)


def _decode_image(data: bytes, path: Path) -> np.ndarray:
    msg = RawImage.FromString(data)
    if msg.encoding != "rgb8":
        raise CorruptEpisodeError(f"{path}: image encoding '{msg.encoding}' is not rgb8")
    return np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.width, 3)
