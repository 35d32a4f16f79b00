"""Replay buffer add and sample against SB3's ReplayBuffer (17-D observations, 6-D actions).

Ours adds whole episodes (GRI adds an episode at a time; n-step targets are computed on insert);
SB3 adds one transition per call, which is how SB3 fills it. Sampling is timed at batch 256 and
5120, uniform, both returning torch tensors on the CPU.

Run: .venv/bin/python benchmarks/replay.py --repeats 3 --json benchmarks/results/replay.json
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from common import spread, write_results

from trainers.replay import EpisodeArrays, ReplayBuffer

OBS, ACT, N, EPISODE = 17, 6, 100_000, 1000
cpu = torch.device("cpu")


def ours_add(rng: np.random.Generator) -> tuple[float, ReplayBuffer]:
    buffer = ReplayBuffer(N, OBS, (ACT,), np.float32, 0.99, 1)
    episodes = [
        EpisodeArrays(
            rng.normal(size=(EPISODE, OBS)).astype(np.float32),
            np.zeros(OBS, np.float32),
            rng.uniform(-1, 1, (EPISODE, ACT)).astype(np.float32),
            rng.normal(size=EPISODE).astype(np.float32),
            False,
            False,
        )
        for _ in range(N // EPISODE)
    ]
    start = time.perf_counter()
    for episode in episodes:
        buffer.add_episode(episode)
    return N / (time.perf_counter() - start), buffer


def sb3_add(rng: np.random.Generator) -> tuple[float, object]:
    from stable_baselines3.common.buffers import ReplayBuffer as Sb3Buffer

    space = gym.spaces.Box(-np.inf, np.inf, (OBS,), np.float32)
    buffer = Sb3Buffer(N, space, gym.spaces.Box(-1, 1, (ACT,), np.float32), device="cpu")
    obs = rng.normal(size=(N, 1, OBS)).astype(np.float32)
    actions = rng.uniform(-1, 1, (N, 1, ACT)).astype(np.float32)
    rewards = rng.normal(size=(N, 1)).astype(np.float32)
    done = np.zeros((N, 1), bool)
    start = time.perf_counter()
    for i in range(N):
        buffer.add(obs[i], obs[i], actions[i], rewards[i], done[i], [{}])
    return N / (time.perf_counter() - start), buffer


def sample_us(sample: object, batch: int, repeats: int = 200) -> float:
    start = time.perf_counter()
    for _ in range(repeats):
        sample(batch)  # type: ignore[operator]
    return 1e6 * (time.perf_counter() - start) / repeats


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rows: dict[str, list[float]] = {}
    for _ in range(args.repeats):
        rng = np.random.default_rng(0)
        add, ours = ours_add(rng)
        rows.setdefault("add transitions/s, gri-data (whole episodes)", []).append(add)
        add, theirs = sb3_add(rng)
        rows.setdefault("add transitions/s, SB3 (one per call)", []).append(add)
        for batch in (256, 5120):
            rows.setdefault(f"sample {batch} us, gri-data", []).append(
                sample_us(lambda b, buf=ours, g=rng: buf.sample(b, g, cpu), batch)
            )
            rows.setdefault(f"sample {batch} us, SB3", []).append(sample_us(theirs.sample, batch))  # type: ignore[attr-defined]
    results = {name: spread(values) for name, values in rows.items()}
    for name, value in results.items():
        print(f"{name:48s} median {value['median']:12.1f}  (min {value['min']:.1f}, max {value['max']:.1f})")
    write_results(args.json, results=results)


if __name__ == "__main__":
    main()
