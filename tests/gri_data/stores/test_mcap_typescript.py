"""The TypeScript MCAP reader and protobufjs, which Foxglove uses, read what we write."""

from __future__ import annotations

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from gri_data import create_writer
from tests.conftest import make_episode

INTEROP = Path(__file__).parents[2] / "interop"


@pytest.mark.skipif(shutil.which("node") is None, reason="Node.js is not installed")
def test_foxglove_libraries_read_our_episode(tmp_path: Path) -> None:
    if not (INTEROP / "node_modules" / "@mcap" / "core").is_dir():
        subprocess.run(["npm", "install", "--silent", "--prefix", str(INTEROP)], check=True, timeout=300)
    ep = make_episode(length=5, camera=True)
    with create_writer(tmp_path / "ds", "mcap") as writer:
        writer.add(ep)
    out = subprocess.run(
        ["node", str(INTEROP / "read_mcap.mjs"), str(tmp_path / "ds" / "episodes" / "episode_000000.mcap")],
        check=True,
        capture_output=True,
        text=True,
        timeout=120,
    )
    data = json.loads(out.stdout)
    assert data["counts"] == {"/step": 5, "/final_observation": 1, "/observation/images/front": 6}
    assert {s["name"] for s in data["schemas"]} == {
        "gri_data.Step",
        "gri_data.FinalObservation",
        "foxglove.RawImage",
    }
    assert data["metadata"][0]["name"] == "gri_data.episode"
    step = data["steps"][2]
    assert step["log_time"] == 400_000_000
    assert np.array_equal(np.float32(step["observation_state"]), ep.observations["observation.state"][2])
    assert np.float32(step["next_reward"]) == ep.reward[2]
    assert step["action_discrete"] == int(ep.action_discrete[2])  # type: ignore[index]
    assert step["next_done"] == bool(ep.terminated[2])
    image = data["images"][0]
    assert (image["width"], image["height"], image["encoding"]) == (48, 32, "rgb8")
    assert (
        image["bytes"] == 32 * 48 * 3
        and image["first"] == ep.observations["observation.images.front"][0, 0, 0, 0]
    )
