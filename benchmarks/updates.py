"""Gradient updates per second: our DQN and SAC against SB3's, same network, batch and buffer.

Both sides sample from a replay buffer filled with the same random transitions and run N
gradient steps; nothing else (no env) is timed. Torch uses one thread on both sides.

Run: .venv/bin/python benchmarks/updates.py --repeats 3 --json benchmarks/results/updates.json
"""

from __future__ import annotations

import argparse
import time
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from common import spread, write_results

from trainers.backbones import DiscreteBackbone, DiscreteSettings
from trainers.continuous import ContinuousBackbone, ContinuousSettings
from trainers.replay import EpisodeArrays, ReplayBuffer

FILL = 20_000


def ours_dqn(steps: int, variant: str) -> float:
    rainbow = variant == "double+dueling+PER+3-step"
    backbone = DiscreteBackbone(
        "dqn", 25, 108, DiscreteSettings(double=rainbow, dueling=rainbow), torch.device("cpu")
    )
    buffer = ReplayBuffer(100_000, 25, (), np.int64, 0.95, 3 if rainbow else 1, prioritized=rainbow)
    return _time_ours(backbone, buffer, steps, 64, discrete=True)


def ours_sac(steps: int) -> float:
    low, high = -np.ones(3, np.float32), np.ones(3, np.float32)
    backbone = ContinuousBackbone("sac", 11, low, high, ContinuousSettings(), torch.device("cpu"))
    buffer = ReplayBuffer(100_000, 11, (3,), np.float32, 0.99, 1)
    return _time_ours(backbone, buffer, steps, 256, discrete=False)


def _time_ours(backbone: Any, buffer: ReplayBuffer, steps: int, batch: int, discrete: bool) -> float:
    rng = np.random.default_rng(0)
    dim = buffer.obs.shape[1]
    for _ in range(FILL // 200):
        actions = rng.integers(0, 108, 200) if discrete else rng.uniform(-1, 1, (200, 3)).astype(np.float32)
        buffer.add_episode(
            EpisodeArrays(
                rng.normal(size=(200, dim)).astype(np.float32),
                np.zeros(dim, np.float32),
                actions,
                rng.normal(size=200).astype(np.float32),
                False,
                False,
            )
        )
    for _ in range(20):  # warm-up
        batch_data = buffer.sample(batch, rng, torch.device("cpu"))
        backbone.update(batch_data)
    start = time.perf_counter()
    for _ in range(steps):
        batch_data = buffer.sample(batch, rng, torch.device("cpu"))
        _, td = backbone.update(batch_data)
        buffer.update_priorities(batch_data.indices, td)
    return steps / (time.perf_counter() - start)


def sb3(algo: str, steps: int) -> float:
    from stable_baselines3 import DQN, SAC

    if algo == "dqn":
        env = gym.make("CartPole-v1")  # only its spaces matter; replaced below
        env.observation_space = gym.spaces.Box(-np.inf, np.inf, (25,), np.float32)
        env.action_space = gym.spaces.Discrete(108)
        model: Any = DQN(
            "MlpPolicy",
            env,
            batch_size=64,
            buffer_size=100_000,
            learning_starts=0,
            policy_kwargs={"net_arch": [256, 256]},
            device="cpu",
        )
    else:
        env = gym.make("Hopper-v5")
        model = SAC(
            "MlpPolicy",
            env,
            batch_size=256,
            buffer_size=100_000,
            learning_starts=0,
            policy_kwargs={"net_arch": [256, 256]},
            device="cpu",
        )
    model.set_logger(
        __import__("stable_baselines3.common.logger", fromlist=["configure"]).configure(None, [""])
    )
    rng = np.random.default_rng(0)
    obs_dim = env.observation_space.shape[0]
    for _ in range(FILL):
        action = rng.integers(108) if algo == "dqn" else rng.uniform(-1, 1, 3).astype(np.float32)
        model.replay_buffer.add(
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            rng.normal(size=(1, obs_dim)).astype(np.float32),
            np.array([action]),
            np.array([rng.normal()]),
            np.array([False]),
            [{}],
        )
    model.train(gradient_steps=20, batch_size=model.batch_size)
    start = time.perf_counter()
    model.train(gradient_steps=steps, batch_size=model.batch_size)
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps", type=int, default=1000)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    torch.set_num_threads(1)
    cases = {
        "DQN, gri-data (vanilla: no double/dueling/PER, 1-step)": lambda: ours_dqn(args.steps, "vanilla"),
        "DQN, gri-data (double+dueling+PER+3-step, the default)": lambda: ours_dqn(
            args.steps, "double+dueling+PER+3-step"
        ),
        "DQN, SB3": lambda: sb3("dqn", args.steps),
        "SAC, gri-data": lambda: ours_sac(args.steps),
        "SAC, SB3": lambda: sb3("sac", args.steps),
    }
    results = {}
    for name, run in cases.items():
        values = [run() for _ in range(args.repeats)]
        results[name] = spread(values)
        print(
            f"{name:58s} {results[name]['median']:7.0f} updates/s  (min {results[name]['min']:.0f}, "
            f"max {results[name]['max']:.0f})",
            flush=True,
        )
    write_results(args.json, steps=args.steps, results=results)


if __name__ == "__main__":
    main()
