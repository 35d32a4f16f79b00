"""Recording throughput: ``record()`` (what ``record-demos`` runs) against the bare env+expert loop.

For each workload, the bare loop steps the same env with the same expert on the same seeds and
stores nothing: reset, expert, grid quantisation (where there is a grid), step, and ``render()``
when the workload has a camera (the frames have to be produced either way). ``record()`` runs the
same episodes with one worker and writes them (writer thread, MCAP or LeRobot). The ratio
``recorded steps/s / bare steps/s`` is the fraction of the bare loop's speed that recording keeps.

Workloads:
  * ``highway-fast-v0`` with the ``idm`` autopilot on the 27x4 grid (the main job);
  * ``HalfCheetah-v5`` with a TorchScript MLP policy (256x256, random weights: throughput only),
    where the env is fast and the store's per-step cost shows. Its camera runs are truncated at
    --camera-steps (100) per episode: offscreen MuJoCo rendering on a CPU-only machine is slow.

Each repeat runs the bare loop, then ``record()``, after one untimed warm-up episode.

Run: .venv/bin/python benchmarks/recording.py --repeats 3 --json benchmarks/results/recording.json
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
from common import spread, write_results

from gri_data.cli import quiet_third_party_logs
from gri_data.envs import env_fps, make_env
from gri_data.grids import grid_for
from recorders.record import RecordConfig, build_expert, record


def torchscript_policy(path: Path, obs_dim: int, act_dim: int) -> str:
    """A random-weight TorchScript MLP policy file; returns the ``policy:`` source."""
    import torch

    torch.manual_seed(0)
    net = torch.nn.Sequential(
        torch.nn.Linear(obs_dim, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, 256),
        torch.nn.ReLU(),
        torch.nn.Linear(256, act_dim),
        torch.nn.Tanh(),
    )
    torch.jit.save(torch.jit.script(net), str(path))
    return f"policy:{path}"


def bare_loop(config: RecordConfig) -> tuple[int, float]:
    """Steps and seconds of the same episodes with nothing recorded."""
    spec = config.env_spec()
    env = make_env(spec)
    if spec.env_config:
        spec.env_config["policy_frequency"] = env_fps(env)
    grid = grid_for(config.env_id, env.action_space, config.grid_spec())
    expert = build_expert(config)
    steps = 0
    start = time.perf_counter()
    for i in range(config.episodes):
        obs, _ = env.reset(seed=config.seed + i)
        expert.reset(env, config.seed + i)
        if config.camera:
            env.render()
        done, length = False, 0
        while not done and (config.max_steps is None or length < config.max_steps):
            command = expert(obs)
            action = grid.quantise(command) if grid is not None else command
            obs, _, terminated, truncated, _ = env.step(action)
            if config.camera:
                env.render()
            steps, length = steps + 1, length + 1
            done = terminated or truncated
    return steps, time.perf_counter() - start


def recorded(config: RecordConfig, tmp: Path) -> tuple[int, float]:
    """Steps and seconds of ``record()`` writing the same episodes."""
    summary = record(dataclasses.replace(config, out=tmp / config.format))
    return summary.frames, summary.seconds


def workloads(episodes: int, mujoco_episodes: int, tmp: Path) -> list[tuple[str, RecordConfig]]:
    """(name, config) of each workload, without camera."""
    policy = torchscript_policy(tmp / "halfcheetah_policy.pt", 17, 6)
    base: dict[str, Any] = {"out": tmp / "unused", "workers": 1, "seed": 0}
    return [
        ("highway-fast-v0, idm, 27x4", RecordConfig("highway-fast-v0", "idm", episodes, **base)),
        ("HalfCheetah-v5, MLP policy", RecordConfig("HalfCheetah-v5", policy, mujoco_episodes, **base)),
    ]


def with_camera(config: RecordConfig, camera: bool, store: str, camera_steps: int) -> RecordConfig:
    """The workload's config for one store, with or without camera."""
    changes: dict[str, Any] = {"camera": camera, "format": store}
    if camera and config.env_id.startswith("HalfCheetah"):
        changes["max_steps"] = camera_steps
    return dataclasses.replace(config, **changes)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=3, help="highway-fast-v0 episodes per run")
    parser.add_argument("--mujoco-episodes", type=int, default=5, help="HalfCheetah-v5 episodes per run")
    parser.add_argument(
        "--camera-steps", type=int, default=100, help="HalfCheetah-v5 steps per camera episode"
    )
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    quiet_third_party_logs()
    results: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as scratch:
        jobs = workloads(args.episodes, args.mujoco_episodes, Path(scratch))
        for name, base in jobs:
            for camera in (False, True):
                for store in ("mcap", "lerobot"):
                    config = with_camera(base, camera, store, args.camera_steps)
                    bare_loop(dataclasses.replace(config, episodes=1))  # warm-up
                    bare, rec = [], []
                    for _ in range(args.repeats):
                        steps, seconds = bare_loop(config)
                        bare.append(steps / seconds)
                        with tempfile.TemporaryDirectory() as tmp:
                            steps_rec, seconds_rec = recorded(config, Path(tmp))
                        assert steps_rec == steps, (steps_rec, steps)
                        rec.append(steps_rec / seconds_rec)
                    ratios = [r / b for r, b in zip(rec, bare, strict=True)]
                    row = {
                        "workload": name,
                        "camera": camera,
                        "store": store,
                        "steps": steps,
                        "bare_steps_per_s": spread(bare),
                        "record_steps_per_s": spread(rec),
                        "ratio": spread(ratios),
                    }
                    results.append(row)
                    print(
                        f"{name:27s} camera={camera!s:5s} {store:7s} bare {np.median(bare):8.0f}/s  "
                        f"recorded {np.median(rec):8.0f}/s  ratio {np.median(ratios):.2f}",
                        flush=True,
                    )
    write_results(args.json, repeats=args.repeats, results=results)


if __name__ == "__main__":
    main()
