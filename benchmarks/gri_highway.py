"""GRI-DQN vs DQN vs SQIL (and SB3's DQN) on highway-fast-v0, 3 seeds each, at equal env steps.

Every run is a real ``train-from-dataset`` process (SB3 runs in this script's own worker) and
evaluates greedy episodes on the same fixed seeds at the same env-step marks. Results: one JSON
with every run's metrics, and ``gri_highway.png`` with mean and min/max band per method.

Run: .venv/bin/python benchmarks/gri_highway.py --dataset DEMOS --steps 30000 --out /work/bench/gri
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from common import machine

METHODS = {
    "GRI-DQN (p_demo 0.25)": ["--p-demo", "0.25"],
    "DQN (p_demo 0)": ["--p-demo", "0"],
    "SQIL": ["--sqil", "--p-demo", "0.25"],
}


def ours(method: str, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    out = Path(args.out) / f"{method.split()[0].lower()}-seed{seed}"
    if not (out / "checkpoint.pt").exists():
        exe = Path(sys.executable).with_name("train-from-dataset")
        cmd = [
            str(exe),
            "--env",
            args.env,
            "--algo",
            "dqn",
            "--steps",
            str(args.steps),
            "--seed",
            str(seed),
            "--eval-every",
            str(args.eval_every),
            "--eval-episodes",
            str(args.eval_episodes),
            "--out",
            str(out),
            "--quiet",
            *METHODS[method],
        ]
        if "--p-demo" in METHODS[method] and METHODS[method][METHODS[method].index("--p-demo") + 1] != "0":
            cmd += ["--dataset", args.dataset]
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        print(f"{method} seed {seed}: {time.perf_counter() - start:.0f} s", flush=True)
    with open(out / "metrics.csv") as stream:
        rows = list(csv.DictReader(stream))
    return {"method": method, "seed": seed, "rows": rows}


def sb3(seed: int, args: argparse.Namespace) -> dict[str, Any]:
    """SB3's DQN in its own process (this script with --sb3-seed), for the same CPU share."""
    out = Path(args.out) / f"sb3-seed{seed}.json"
    if not out.exists():
        cmd = [
            sys.executable,
            __file__,
            "--dataset",
            args.dataset,
            "--env",
            args.env,
            "--steps",
            str(args.steps),
            "--eval-every",
            str(args.eval_every),
            "--eval-episodes",
            str(args.eval_episodes),
            "--out",
            args.out,
            "--sb3-seed",
            str(seed),
        ]
        subprocess.run(cmd, check=True)
    return json.loads(out.read_text())


def run_sb3(seed: int, args: argparse.Namespace) -> None:
    """SB3's DQN with the same MLP (256, 256), batch, lr, gamma, buffer and epsilon schedule."""
    import gymnasium as gym
    import torch

    torch.set_num_threads(1)
    from stable_baselines3 import DQN
    from stable_baselines3.common.callbacks import BaseCallback

    from gri_data.action_grid import DiscreteActionWrapper
    from gri_data.envs import EnvSpec, highway_config, make_env
    from gri_data.grids import highway_grid
    from trainers.run import EVALUATE, episode_seed

    def env() -> gym.Env:
        return DiscreteActionWrapper(make_env(EnvSpec(args.env, highway_config())), highway_grid())

    eval_env = env()
    rows: list[dict[str, Any]] = []

    class Evaluate(BaseCallback):
        def _on_step(self) -> bool:
            if self.num_timesteps % args.eval_every == 0:
                returns, crashes = [], []
                for k in range(args.eval_episodes):
                    obs, _ = eval_env.reset(seed=episode_seed(seed, EVALUATE, k))  # the trainer's eval seeds
                    total, done, info = 0.0, False, {}
                    while not done:
                        action, _ = self.model.predict(obs, deterministic=True)
                        obs, reward, terminated, truncated, info = eval_env.step(int(action))
                        total, done = total + float(reward), terminated or truncated
                    returns.append(total)
                    crashes.append(bool(info.get("crashed", terminated)))
                rows.append(
                    {
                        "env_steps": self.num_timesteps,
                        "eval_return": float(np.mean(returns)),
                        "eval_return_std": float(np.std(returns)),
                        "eval_crash_rate": float(np.mean(crashes)),
                        "updates": int(self.model._n_updates),
                        "wall_s": time.perf_counter() - started,
                    }
                )
            return True

    model = DQN(
        "MlpPolicy",
        env(),
        learning_rate=5e-4,
        buffer_size=100_000,
        learning_starts=1000,
        batch_size=64,
        gamma=0.95,
        train_freq=1,
        gradient_steps=1,
        target_update_interval=500,
        exploration_fraction=0.3,
        exploration_final_eps=0.05,
        policy_kwargs={"net_arch": [256, 256]},
        seed=seed,
        device="cpu",
    )
    started = time.perf_counter()
    model.learn(args.steps, callback=Evaluate())
    print(f"SB3 DQN seed {seed}: {time.perf_counter() - started:.0f} s", flush=True)
    result = {"method": "SB3 DQN", "seed": seed, "rows": rows}
    (Path(args.out) / f"sb3-seed{seed}.json").write_text(json.dumps(result))


def aggregate(runs: list[dict[str, Any]], marks: list[int]) -> dict[str, Any]:
    """Per method and eval mark: every seed's return and crash rate, median, min and max."""
    table: dict[str, Any] = {}
    for method in dict.fromkeys(r["method"] for r in runs):
        per_mark = []
        for mark in marks:
            values, crashes = [], []
            for run in (r for r in runs if r["method"] == method):
                row = next((x for x in run["rows"] if float(x["env_steps"]) >= mark), None)
                if row is not None:
                    values.append(float(row["eval_return"]))
                    crashes.append(float(row["eval_crash_rate"]))
            if values:
                per_mark.append(
                    {
                        "env_steps": mark,
                        "returns": values,
                        "median": float(np.median(values)),
                        "min": min(values),
                        "max": max(values),
                        "mean": float(np.mean(values)),
                        "crash_rates": crashes,
                        "crash_mean": float(np.mean(crashes)),
                    }
                )
        table[method] = per_mark
    return table


def plot(table: dict[str, Any], path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(12, 4.5))
    for method, marks in table.items():
        steps = [m["env_steps"] for m in marks]
        left.plot(steps, [m["mean"] for m in marks], marker="o", label=method)
        left.fill_between(steps, [m["min"] for m in marks], [m["max"] for m in marks], alpha=0.15)
        right.plot(steps, [m["crash_mean"] for m in marks], marker="o", label=method)
    left.set(title=f"{title}: eval return (mean, min-max over seeds)", xlabel="env steps", ylabel="return")
    right.set(title="eval crash rate (mean over seeds)", xlabel="env steps", ylim=(-0.05, 1.05))
    left.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--env", default="highway-fast-v0")
    parser.add_argument("--steps", type=int, default=30_000)
    parser.add_argument("--eval-every", type=int, default=3_000)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--parallel", type=int, default=2)
    parser.add_argument("--sb3-seeds", type=int, default=None, help="default: --seeds; 0 skips SB3")
    parser.add_argument("--out", default="/work/bench/gri")
    parser.add_argument("--json", default="benchmarks/results/gri_highway.json")
    parser.add_argument("--sb3-seed", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.sb3_seed is not None:
        run_sb3(args.sb3_seed, args)
        return
    Path(args.out).mkdir(parents=True, exist_ok=True)
    jobs = [(m, s) for s in range(args.seeds) for m in METHODS]
    jobs += [("SB3 DQN", s) for s in range(args.seeds if args.sb3_seeds is None else args.sb3_seeds)]
    with ThreadPoolExecutor(args.parallel) as pool:
        futures = [
            pool.submit(sb3 if m == "SB3 DQN" else ours, *((s, args) if m == "SB3 DQN" else (m, s, args)))
            for m, s in jobs
        ]
        runs = [f.result() for f in futures]
    marks = list(range(args.eval_every, args.steps + 1, args.eval_every))
    table = aggregate(runs, marks)
    plot(table, Path(args.json).with_suffix(".png"), args.env)
    Path(args.json).write_text(
        json.dumps(
            {
                "machine": machine(),
                "env": args.env,
                "steps": args.steps,
                "dataset": args.dataset,
                "table": table,
                "runs": runs,
            },
            indent=1,
        )
    )
    for method, per_mark in table.items():
        last = per_mark[-1] if per_mark else {}
        print(
            f"{method:24s} final median {last.get('median', float('nan')):.1f} "
            f"(min {last.get('min', float('nan')):.1f}, max {last.get('max', float('nan')):.1f}), "
            f"crash {last.get('crash_mean', float('nan')):.0%}"
        )


if __name__ == "__main__":
    main()
