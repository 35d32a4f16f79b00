"""The LeRobot store's whole-episode path writes what lerobot's own add_frame loop writes."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pyarrow.parquet as pq

from gri_data import create_writer
from gri_data.stores.lerobot_store import _lerobot_feature
from tests.conftest import make_episode


def _add_frame_loop(root: Path, episodes: list[Any], task: str) -> None:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    spec = episodes[0].feature_spec()
    features = {k: _lerobot_feature(k, f, "video") for k, f in spec.features.items()}
    dataset = LeRobotDataset.create("local/ref", fps=5, features=features, root=root, use_videos=True)
    for episode in episodes:
        for t in range(episode.length):
            frame = {k: (v[t : t + 1] if v.ndim == 1 else v[t]) for k, v in episode.columns().items()}
            dataset.add_frame({**frame, "task": task})
        dataset.save_episode()
    dataset.finalize()


def test_state_only_episodes_match_lerobots_add_frame_loop(tmp_path: Path) -> None:
    episodes = [make_episode(length=9, seed=0), make_episode(length=14, seed=1)]
    ours, ref = tmp_path / "ours", tmp_path / "ref"
    with create_writer(ours, "lerobot") as writer:
        for episode in episodes:
            writer.add(episode)
        task = writer.task  # type: ignore[attr-defined]
    _add_frame_loop(ref, episodes, task)

    ours_table = pq.read_table(next((ours / "data").rglob("*.parquet")))
    ref_table = pq.read_table(next((ref / "data").rglob("*.parquet")))
    assert ours_table.schema == ref_table.schema
    assert ours_table.equals(ref_table)
    assert json.loads((ours / "meta" / "stats.json").read_text()) == json.loads(
        (ref / "meta" / "stats.json").read_text()
    )
    ours_info = json.loads((ours / "meta" / "info.json").read_text())
    ref_info = json.loads((ref / "meta" / "info.json").read_text())
    assert ours_info["features"] == ref_info["features"]
    assert (ours_info["total_episodes"], ours_info["total_frames"]) == (2, 23)
