"""Other readers open what we write: lerobot, HF datasets, and a plain protobuf decoder."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from gri_data import create_writer
from tests.conftest import make_episode


def test_lerobot_output_loads_with_lerobot_and_datasets(tmp_path: Path) -> None:
    import datasets
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = tmp_path / "ds"
    episodes = [make_episode(length=5 + i, seed=i, camera=True) for i in range(2)]
    with create_writer(root, "lerobot") as writer:
        for ep in episodes:
            writer.add(ep)
    ds = LeRobotDataset("local/ds", root=root)
    assert ds.num_episodes == 2 and ds.num_frames == 11
    assert "observation.images.front" in ds.meta.video_keys
    frame = ds[6]  # the second frame of episode 1
    assert int(frame["episode_index"]) == 1
    assert np.allclose(frame["observation.state"].numpy(), episodes[1].observations["observation.state"][1])
    assert tuple(frame["observation.images.front"].shape) == (3, 32, 48)

    table = datasets.load_dataset("parquet", data_files=str(root / "data/*/*.parquet"), split="train")
    assert table.num_rows == 11
    assert np.allclose(np.asarray(table[0]["action"], np.float32), episodes[0].action[0])
    assert np.isclose(np.ravel(table[5]["next.reward"])[0], episodes[1].reward[0])


def test_mcap_decodes_with_the_embedded_protobuf_schema(tmp_path: Path) -> None:
    """Decode through google.protobuf from the schema in the file, as Foxglove does."""
    ep = make_episode(length=4, camera=True)
    with create_writer(tmp_path / "ds", "mcap") as writer:
        writer.add(ep)
    path = tmp_path / "ds" / "episodes" / "episode_000000.mcap"
    with open(path, "rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.chunk_indexes  # indexed
        assert all(c.compression == "zstd" for c in summary.chunk_indexes)
        decoded = list(reader.iter_decoded_messages())
    steps = [m for _, ch, _, m in decoded if ch.topic == "/step"]
    images = [(msg, m) for _, ch, msg, m in decoded if ch.topic == "/observation/images/front"]
    assert len(steps) == 4 and len(images) == 5  # the final observation's frame too
    assert np.array_equal(
        np.array(steps[2].observation_state, np.float32), ep.observations["observation.state"][2]
    )
    assert steps[1].next_reward == ep.reward[1]
    assert steps[3].next_done == bool(ep.terminated[3])
    assert steps[0].action_discrete == ep.action_discrete[0]
    raw, img = images[1]
    assert img.encoding == "rgb8" and (img.width, img.height) == (48, 32)
    pixels = np.frombuffer(img.data, np.uint8).reshape(32, 48, 3)
    assert np.array_equal(pixels, ep.observations["observation.images.front"][1])
    assert raw.log_time == 200_000_000  # 5 fps timeline
