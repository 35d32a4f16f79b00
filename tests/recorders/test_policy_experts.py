from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from gri_data import open_dataset
from recorders.experts.idm import ExpertError
from recorders.record import RecordConfig, record
from trainers.checkpoint import export_policy, save_checkpoint

ENV = "HalfCheetah-v5"  # 17-D observation, 6-D action


def mlp() -> torch.nn.Module:
    torch.manual_seed(0)
    return torch.nn.Sequential(
        torch.nn.Linear(17, 32), torch.nn.Tanh(), torch.nn.Linear(32, 6), torch.nn.Tanh()
    )


def record_with(tmp_path: Path, expert: str, **kwargs: object) -> RecordConfig:
    cfg = RecordConfig(
        env_id=ENV,
        expert=expert,
        episodes=2,
        out=tmp_path / "ds",
        format="mcap",
        max_steps=25,
        **kwargs,
    )  # type: ignore[arg-type]
    record(cfg)
    return cfg


def test_gri_checkpoint_policy(tmp_path: Path) -> None:
    net = mlp()
    save_checkpoint(
        tmp_path / "checkpoint.pt",
        {"config": "{}", "policy": export_policy(net, "continuous", torch.zeros(1, 17))},
    )
    record_with(tmp_path, f"policy:{tmp_path}")  # a run directory works too
    reader = open_dataset(tmp_path / "ds")
    ep = reader[0]
    assert reader.info.action_grid is None and ep.action_discrete is None and ep.action_expert is None
    with torch.no_grad():
        expected = net(torch.as_tensor(ep.observations["observation.state"])).numpy()
    assert np.allclose(ep.action, expected, atol=1e-6)
    assert ep.metadata.expert_settings["loader"] == "gri-data-checkpoint"
    assert ep.metadata.fps == 20.0


def test_discrete_checkpoint_policy_on_highway(tmp_path: Path) -> None:
    from gri_data.grids import highway_grid

    grid = highway_grid()
    net = torch.nn.Linear(25, grid.n)
    save_checkpoint(
        tmp_path / "checkpoint.pt",
        {"config": "{}", "policy": export_policy(net, "discrete", torch.zeros(1, 25), grid)},
    )
    cfg = RecordConfig(
        env_id="highway-fast-v0",
        expert=f"policy:{tmp_path / 'checkpoint.pt'}",
        episodes=1,
        out=tmp_path / "ds",
        format="mcap",
        max_steps=5,
    )
    record(cfg)
    ep = open_dataset(tmp_path / "ds")[0]
    with torch.no_grad():
        greedy = net(torch.as_tensor(ep.observations["observation.state"])).argmax(1).numpy()
    assert np.array_equal(ep.action_discrete, greedy)


def test_torchscript_file(tmp_path: Path) -> None:
    path = tmp_path / "policy.ts"
    torch.jit.save(torch.jit.script(mlp()), str(path))
    record_with(tmp_path, f"policy:{path}")
    ep = open_dataset(tmp_path / "ds")[0]
    assert ep.metadata.expert_settings["loader"] == "torchscript"
    assert np.abs(ep.action).max() <= 1.0 and ep.action.std() > 0


def test_module_function(tmp_path: Path) -> None:
    record_with(tmp_path, "policy:tests.recorders.policies:half_throttle")
    ep = open_dataset(tmp_path / "ds")[0]
    assert np.all(ep.action == 0.5)


def test_sb3_zip_needs_trust(tmp_path: Path) -> None:
    import gymnasium as gym
    from stable_baselines3 import SAC

    model = SAC(
        "MlpPolicy",
        gym.make(ENV),
        learning_starts=10,
        buffer_size=500,
        policy_kwargs={"net_arch": [16]},
        seed=0,
    )
    model.learn(30)
    model.save(tmp_path / "sac.zip")
    with pytest.raises(ExpertError, match="--trust-pickles"):
        record_with(tmp_path, f"policy:{tmp_path / 'sac.zip'}")
    record_with(tmp_path, f"policy:{tmp_path / 'sac.zip'}", trust_pickles=True)
    ep = open_dataset(tmp_path / "ds")[0]
    expected, _ = model.predict(ep.observations["observation.state"][3], deterministic=True)
    assert np.allclose(ep.action[3], expected, atol=1e-5)
    assert ep.metadata.expert_settings["loader"] == "sb3-sac"


def test_bad_sources(tmp_path: Path) -> None:
    with pytest.raises(ExpertError, match="neither a file"):
        record_with(tmp_path, "policy:/no/such/file")
    (tmp_path / "junk.pt").write_bytes(b"not a checkpoint")
    with pytest.raises(ExpertError, match="does not load"):
        record_with(tmp_path, f"policy:{tmp_path / 'junk.pt'}")


def test_mujoco_camera(tmp_path: Path) -> None:
    record_with(tmp_path, "policy:tests.recorders.policies:half_throttle", camera=True)
    ep = open_dataset(tmp_path / "ds")[0]
    frames = ep.observations["observation.images.render"]
    assert frames.shape == (25, 128, 128, 3) and frames.std() > 5
