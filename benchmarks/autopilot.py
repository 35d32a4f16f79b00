"""Autopilot quality on highway-env: reward per step and crash rate over seeded episodes.

Compares, on the same seeds and at the same policy frequency:
  * ``idmvehicle``: highway-env's IDMVehicle driving the ego car (``step(None)``), the reference;
  * ``autopilot-raw``: our ``idm`` expert, executing its continuous command;
  * ``autopilot-27x4``: the same, quantised to the paper's 27x4 grid (what record-demos stores);
  * ``random``: uniform random continuous actions.

Run: .venv/bin/python benchmarks/autopilot.py --env highway-fast-v0 --episodes 20 --json OUT
"""

from __future__ import annotations

import argparse
import json
import time
from typing import Any

import numpy as np
from common import machine

from gri_data.envs import EnvSpec, highway_config, make_env
from gri_data.grids import highway_grid
from recorders.experts.idm import UNSUPPORTED_REASON, IdmAutopilot


def run_idmvehicle(
    env_id: str, seeds: list[int], frequency: float | None, max_steps: int | None = None
) -> list[tuple[float, int, bool]]:
    from highway_env.vehicle.behavior import IDMVehicle

    config = {} if frequency is None else {"policy_frequency": frequency}
    env = make_env(EnvSpec(env_id, config))  # highway-env's default meta-action ego, replaced below
    out = []
    for seed in seeds:
        env.reset(seed=seed)
        base: Any = env.unwrapped
        ego = base.vehicle
        idm = IDMVehicle(
            base.road,
            ego.position,
            ego.heading,
            ego.speed,
            target_lane_index=getattr(ego, "target_lane_index", ego.lane_index),
            target_speed=getattr(ego, "target_speed", ego.speed),
            route=getattr(ego, "route", None),
        )
        base.road.vehicles[base.road.vehicles.index(ego)] = idm
        base.controlled_vehicles = [idm]
        total, steps, done, terminated = 0.0, 0, False, False
        while not done and (max_steps is None or steps < max_steps):
            _, reward, terminated, truncated, info = env.step(None)
            total, steps, done = total + float(reward), steps + 1, terminated or truncated
        out.append((total, steps, bool(info.get("crashed", terminated))))
    return out


def run_policy(
    env_id: str, seeds: list[int], frequency: float | None, mode: str, max_steps: int | None = None
) -> list[tuple[float, int, bool]]:
    env = make_env(EnvSpec(env_id, highway_config(frequency)))
    grid, expert = highway_grid(), IdmAutopilot()
    UNSUPPORTED_REASON.pop(env_id, None)  # measure refused tasks too: the refusal rests on these figures
    out = []
    for seed in seeds:
        obs, _ = env.reset(seed=seed)
        expert.reset(env, seed)
        rng = np.random.default_rng(seed)
        total, steps, done, terminated = 0.0, 0, False, False
        while not done and (max_steps is None or steps < max_steps):
            if mode == "random":
                action = rng.uniform(-1, 1, 2).astype(np.float32)
            else:
                action = expert(obs)
                action = grid.quantise(action) if mode == "quantised" else action
            obs, reward, terminated, truncated, info = env.step(action)
            total, steps, done = total + float(reward), steps + 1, terminated or truncated
        out.append((total, steps, bool(info.get("crashed", terminated))))
    return out


def summarise(name: str, rows: list[tuple[float, int, bool]], seconds: float) -> dict[str, Any]:
    returns = np.array([r[0] for r in rows])
    steps = np.array([r[1] for r in rows])
    per_step = returns / steps
    return {
        "variant": name,
        "episodes": len(rows),
        "reward_per_step_mean": float(returns.sum() / steps.sum()),
        "reward_per_step_median": float(np.median(per_step)),
        "reward_per_step_min": float(per_step.min()),
        "reward_per_step_max": float(per_step.max()),
        "return_mean": float(returns.mean()),
        "return_std": float(returns.std()),
        "return_median": float(np.median(returns)),
        "length_mean": float(steps.mean()),
        "crash_rate": float(np.mean([r[2] for r in rows])),
        "per_episode_returns": [round(float(r), 3) for r in returns],
        "steps_per_s": float(steps.sum() / seconds),
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--env", default="highway-fast-v0")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--policy-frequency", type=float, default=None)
    parser.add_argument("--variants", default="idmvehicle,autopilot-raw,autopilot-27x4,random")
    parser.add_argument("--max-steps", type=int, default=None, help="truncate long episodes")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    seeds = list(range(args.seed, args.seed + args.episodes))
    results = []
    for name in args.variants.split(","):
        start = time.perf_counter()
        if name == "idmvehicle":
            rows = run_idmvehicle(args.env, seeds, args.policy_frequency, args.max_steps)
        else:
            mode = {"autopilot-raw": "raw", "autopilot-27x4": "quantised", "random": "random"}[name]
            rows = run_policy(args.env, seeds, args.policy_frequency, mode, args.max_steps)
        results.append(summarise(name, rows, time.perf_counter() - start))
        r = results[-1]
        print(
            f"{args.env} {name:15s} reward/step {r['reward_per_step_mean']:.3f} "
            f"return {r['return_mean']:.1f}+-{r['return_std']:.1f} crash {r['crash_rate']:.0%} "
            f"len {r['length_mean']:.0f} ({r['steps_per_s']:.0f} steps/s)",
            flush=True,
        )
    report = {
        "env": args.env,
        "seeds": seeds,
        "policy_frequency": args.policy_frequency or "simulation",
        "max_steps": args.max_steps,
        "machine": machine(),
        "results": results,
    }
    if args.json:
        with open(args.json, "w") as stream:
            json.dump(report, stream, indent=2)


if __name__ == "__main__":
    main()
