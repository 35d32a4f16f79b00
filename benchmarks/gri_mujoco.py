"""GRI-SAC / GRI-DDPG against SAC / DDPG on a MuJoCo v5 task, several seeds, equal env steps.

Every run is a real ``train-from-dataset`` process; ``--p-demo`` takes a list (0 = vanilla), so the
same script runs the paper's p_demo sweep. The expert's mean return (from the dataset) is drawn as
a line. Results: one JSON with every run's metrics, and a PNG beside it.

Run: .venv/bin/python benchmarks/gri_mujoco.py --dataset DEMOS --env Hopper-v5 --algo sac \
        --p-demo 0,0.2 --steps 30000 --json benchmarks/results/gri_hopper_sac.json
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
from gri_highway import aggregate

from gri_data import open_dataset


def run(p_demo: float, seed: int, args: argparse.Namespace) -> dict[str, Any]:
    name = f"{args.algo}-p{p_demo:g}-seed{seed}"
    out = Path(args.out) / name
    if not (out / "checkpoint.pt").exists():
        exe = Path(sys.executable).with_name("train-from-dataset")
        cmd = [
            str(exe),
            "--env",
            args.env,
            "--algo",
            args.algo,
            "--steps",
            str(args.steps),
            "--seed",
            str(seed),
            "--eval-every",
            str(args.eval_every),
            "--eval-episodes",
            str(args.eval_episodes),
            "--p-demo",
            str(p_demo),
            "--out",
            str(out),
            "--quiet",
        ]
        if p_demo > 0:
            cmd += ["--dataset", args.dataset]
        start = time.perf_counter()
        subprocess.run(cmd, check=True)
        print(f"{name}: {time.perf_counter() - start:.0f} s", flush=True)
    with open(out / "metrics.csv") as stream:
        rows = list(csv.DictReader(stream))
    label = f"{'GRI-' if p_demo else ''}{args.algo.upper()} (p_demo {p_demo:g})"
    return {"method": label, "seed": seed, "rows": rows}


def plot(table: dict[str, Any], expert: float, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for method, marks in table.items():
        steps = [m["env_steps"] for m in marks]
        ax.plot(steps, [m["mean"] for m in marks], marker="o", label=method)
        ax.fill_between(steps, [m["min"] for m in marks], [m["max"] for m in marks], alpha=0.15)
    ax.axhline(expert, color="black", linestyle="--", label=f"expert (dataset mean {expert:.0f})")
    ax.set(title=f"{title}: eval return (mean, min-max over seeds)", xlabel="env steps", ylabel="return")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--env", default="Hopper-v5")
    parser.add_argument("--algo", default="sac", choices=["sac", "ddpg"])
    parser.add_argument("--p-demo", default="0,0.2")
    parser.add_argument("--steps", type=int, default=30_000)
    parser.add_argument("--eval-every", type=int, default=5_000)
    parser.add_argument("--eval-episodes", type=int, default=5)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--parallel", type=int, default=2)
    parser.add_argument("--out", default="/work/bench/mujoco")
    parser.add_argument("--json", required=True)
    args = parser.parse_args()
    Path(args.out).mkdir(parents=True, exist_ok=True)
    p_demos = [float(p) for p in args.p_demo.split(",")]
    jobs = [(p, s) for s in range(args.seeds) for p in p_demos]
    with ThreadPoolExecutor(args.parallel) as pool:
        runs = list(pool.map(lambda job: run(job[0], job[1], args), jobs))
    marks = list(range(args.eval_every, args.steps + 1, args.eval_every))
    table = aggregate(runs, marks)
    expert = float(np.mean([ep.episode_return for ep in open_dataset(args.dataset)]))
    plot(table, expert, Path(args.json).with_suffix(".png"), f"{args.env} {args.algo.upper()}")
    Path(args.json).write_text(
        json.dumps(
            {
                "machine": machine(),
                "env": args.env,
                "algo": args.algo,
                "steps": args.steps,
                "expert_return": expert,
                "table": table,
                "runs": runs,
            },
            indent=1,
        )
    )
    for method, per_mark in table.items():
        last = per_mark[-1]
        print(
            f"{method:28s} final median {last['median']:.0f} (min {last['min']:.0f}, max {last['max']:.0f}); "
            f"expert {expert:.0f}"
        )


if __name__ == "__main__":
    main()
