from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from gri_data import Episode, create_writer, open_dataset
from tests.conftest import make_episode

# LeRobot's default camera storage is lossy video, so the exact round trip uses PNG frames.
STORES = [("mcap", {}), ("lerobot", {"camera_storage": "image"})]


def assert_same(a: Episode, b: Episode) -> None:
    ca, cb = a.columns(), b.columns()
    assert sorted(ca) == sorted(cb)
    for key in ca:
        assert ca[key].dtype == cb[key].dtype, key
        assert ca[key].shape == cb[key].shape, key
        assert np.array_equal(ca[key], cb[key]), key
    assert sorted(a.final_observation) == sorted(b.final_observation)
    for key, value in a.final_observation.items():
        got = b.final_observation[key]
        assert got.dtype == value.dtype and got.shape == value.shape and np.array_equal(got, value), key
    assert a.metadata == b.metadata


@pytest.mark.parametrize("camera", [False, True], ids=["state", "camera"])
@pytest.mark.parametrize(("fmt", "options"), STORES, ids=[s[0] for s in STORES])
def test_round_trip_is_bit_exact(tmp_path: Path, fmt: str, options: dict[str, str], camera: bool) -> None:
    episodes = [make_episode(length=8 + i, seed=i, camera=camera) for i in range(3)]
    with create_writer(tmp_path / "ds", fmt, **options) as writer:
        for ep in episodes:
            writer.add(ep)
    reader = open_dataset(tmp_path / "ds")
    assert reader.format == fmt
    assert len(reader) == 3
    assert reader.episode_lengths() == [8, 9, 10]
    assert reader.num_frames == 27
    assert reader.info.action_grid is not None and reader.info.action_grid.spec == "5x3"
    for original, loaded in zip(episodes, reader, strict=True):
        assert_same(original, loaded)
    assert_same(episodes[2], reader[-1])  # random access
    assert reader.episode_metadata(1).seed == 1


@pytest.mark.parametrize(("fmt", "options"), STORES, ids=[s[0] for s in STORES])
def test_continuous_only_episodes(tmp_path: Path, fmt: str, options: dict[str, str]) -> None:
    ep = make_episode(length=5, discrete=False, state_dim=3)
    with create_writer(tmp_path / "ds", fmt, **options) as writer:
        writer.add(ep)
    loaded = open_dataset(tmp_path / "ds")[0]
    assert loaded.action_discrete is None and loaded.action_expert is None
    assert_same(ep, loaded)


@pytest.mark.parametrize(("fmt", "options"), STORES, ids=[s[0] for s in STORES])
def test_append_adds_episodes(tmp_path: Path, fmt: str, options: dict[str, str]) -> None:
    root = tmp_path / "ds"
    with create_writer(root, fmt, **options) as writer:
        writer.add(make_episode(seed=0))
    with create_writer(root, fmt, mode="append", **options) as writer:
        writer.add(make_episode(seed=1, length=4))
    reader = open_dataset(root)
    assert reader.episode_lengths() == [12, 4]
    assert_same(make_episode(seed=1, length=4), reader[1])
    assert_same(make_episode(seed=0), reader[0])


def test_lerobot_video_cameras_decode_close(tmp_path: Path) -> None:
    """Video is lossy; frames must still decode to the right shape and roughly the right pixels."""
    ep = make_episode(length=6, camera=True)
    smooth = np.broadcast_to(np.linspace(0, 255, 48, dtype=np.uint8)[None, None, :, None], (6, 32, 48, 3))
    ep.observations["observation.images.front"] = np.ascontiguousarray(smooth)
    with create_writer(tmp_path / "ds", "lerobot") as writer:
        writer.add(ep)
    loaded = open_dataset(tmp_path / "ds")[0]
    frames = loaded.observations["observation.images.front"]
    assert frames.shape == (6, 32, 48, 3) and frames.dtype == np.uint8
    assert np.abs(frames.astype(int) - smooth.astype(int)).mean() < 12
    assert np.array_equal(loaded.observations["observation.state"], ep.observations["observation.state"])
