"""Run every benchmark at one size and rewrite the tables in BENCHMARKS.md from the results.

Sizes:
  --quick   every throughput comparison with peers (recording vs the bare loop, stores vs Parquet,
            lerobot and Minari, replay and updates vs SB3) at small sizes: about 10 minutes on a
            2-core CPU machine.
  --full    the same at larger sizes, plus autopilot quality, conversion memory and the
            sample-efficiency studies (GRI-DQN on highway-fast-v0; SAC experts on Hopper-v5,
            HalfCheetah-v5 and Walker2d-v5, their 200-episode datasets, GRI-SAC, GRI-DDPG and the
            p_demo sweeps). Many hours on 2 cores.

Each benchmark is its own script (run it alone to see its options); this runner calls them as
subprocesses, writes their JSON to benchmarks/results/, stamps each with the size, date and
command, and regenerates the marked tables in BENCHMARKS.md (machine noted under each table).

Examples:
  .venv/bin/python benchmarks/run.py --quick
  .venv/bin/python benchmarks/run.py --quick --only stores,replay
  .venv/bin/python benchmarks/run.py --full --work build/bench
  .venv/bin/python benchmarks/run.py --render-only     # tables from the results already here
  .venv/bin/python benchmarks/run.py --check           # exit 1 if BENCHMARKS.md is stale
"""

from __future__ import annotations

import argparse
import datetime
import json
import shlex
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from tables import RESULTS, rewrite

HERE = Path(__file__).parent
BENCHMARKS_MD = HERE.parent / "BENCHMARKS.md"
BIN = Path(sys.executable).parent


@dataclass
class Bench:
    """One benchmark script, its arguments at each size, and the tables it feeds."""

    name: str
    script: str
    quick: list[str] | None
    full: list[str]
    tables: list[str]
    prepare: Callable[[Path], None] | None = None
    outputs: list[str] = field(default_factory=list)  # result files, when not just NAME.json


def _sh(cmd: list[str]) -> None:
    print("+", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def _entry(name: str, args: str) -> None:
    """Run one of our entry points with shell-style arguments."""
    _sh([str(BIN / name), *shlex.split(args)])


def _highway_demos(work: Path) -> None:
    if not (work / "demos-hw").exists():
        _entry("record-demos", f"--env highway-fast-v0 --expert idm --episodes 50 --workers 2 --format mcap "
               f"--out {work}/demos-hw --quiet")  # fmt: skip


def _mujoco_demos(env: str, name: str, train: str) -> Callable[[Path], None]:
    """Train a SAC expert on ``env`` with ``train`` options, then record 200 episodes of it."""

    def prepare(work: Path) -> None:
        expert = work / "experts" / f"{name}-sac"
        if not (expert / "checkpoint.pt").exists():
            _entry("train-from-dataset", f"--env {env} --algo sac --p-demo 0 {train} --out {expert} --quiet")
        if not (work / f"demos-{name}").exists():
            _entry("record-demos", f"--env {env} --expert policy:{expert} --episodes 200 --workers 2 "
                   f"--format mcap --out {work}/demos-{name} --quiet")  # fmt: skip

    return prepare


def benches(work: Path) -> list[Bench]:
    """Every benchmark, in the order they run."""
    hopper_demos = _mujoco_demos("Hopper-v5", "hopper", "--steps 60000 --eval-every 10000")
    cheetah_demos = _mujoco_demos(
        "HalfCheetah-v5",
        "halfcheetah",
        "--steps 100000 --min-buffer 10000 --buffer-size 1000000 --eval-every 10000",
    )
    walker_demos = _mujoco_demos(
        "Walker2d-v5",
        "walker2d",
        "--steps 100000 --min-buffer 10000 --buffer-size 1000000 --eval-every 10000",
    )
    walker = f"--dataset {work}/demos-walker2d --env Walker2d-v5 --out {work}/mujoco-walker2d "
    walker += "--steps 20000 --eval-every 4000 --seeds 1"
    hopper = f"--dataset {work}/demos-hopper --env Hopper-v5 --out {work}/mujoco-hopper "
    hopper += "--steps 20000 --eval-every 4000"
    cheetah = (
        f"--dataset {work}/demos-halfcheetah --env HalfCheetah-v5 --out {work}/mujoco-halfcheetah "
        "--steps 20000 --eval-every 4000 --eval-episodes 3"
    )
    sweep = "--algo sac --p-demo 0,0.1,0.2,0.4,0.6 --seeds 1"
    gm = "gri_mujoco.py"
    table = [
        # name, script, quick arguments (None: full size only), full arguments, prepare
        ("recording", "recording.py", "--repeats 3 --episodes 2 --mujoco-episodes 2 --camera-steps 40",
         "--repeats 5 --episodes 5 --mujoco-episodes 5", None),
        ("stores", "stores.py", "--repeats 3 --episodes 5 --rgb-length 100", "--repeats 5 --episodes 10",
         None),
        ("replay", "replay.py", "--repeats 3", "--repeats 5", None),
        ("updates", "updates.py", "--repeats 3 --steps 1000", "--repeats 5", None),
        ("autopilot_highway-fast-v0", "autopilot.py", None, "--episodes 20", None),
        ("convert_memory", "convert_memory.py", None, "--sizes 10,40", None),
        ("gri_highway", "gri_highway.py", None,
         f"--dataset {work}/demos-hw --steps 30000 --out {work}/gri", _highway_demos),
        ("gri_hopper_sac", gm, None, f"{hopper} --algo sac --p-demo 0,0.2", hopper_demos),
        ("gri_hopper_ddpg", gm, None, f"{hopper} --algo ddpg --p-demo 0,0.2 --seeds 1", hopper_demos),
        ("gri_hopper_sweep", gm, None, f"{hopper} {sweep}", hopper_demos),
        ("gri_halfcheetah_sac", gm, None, f"{cheetah} --algo sac --p-demo 0,0.2", cheetah_demos),
        ("gri_halfcheetah_ddpg", gm, None, f"{cheetah} --algo ddpg --p-demo 0,0.2", cheetah_demos),
        ("gri_halfcheetah_sweep", gm, None, f"{cheetah} {sweep}", cheetah_demos),
        ("gri_walker2d_sac", gm, None, f"{walker} --algo sac --p-demo 0,0.2", walker_demos),
    ]  # fmt: skip
    table_of = {"autopilot_highway-fast-v0": "autopilot"}
    return [
        Bench(
            name,
            script,
            None if quick is None else shlex.split(quick),
            shlex.split(full),
            [table_of.get(name, name)],
            prepare,
        )
        for name, script, quick, full, prepare in table
    ]


def run_one(bench: Bench, size: str, work: Path) -> float:
    """Run one benchmark script at ``size``; returns its wall-clock seconds."""
    args = bench.quick if size == "quick" else bench.full
    assert args is not None
    if bench.prepare is not None:
        bench.prepare(work)
    out = RESULTS / f"{bench.name}.json"
    cmd = [sys.executable, str(HERE / bench.script), *args, "--json", str(out)]
    start = time.perf_counter()
    _sh(cmd)
    seconds = time.perf_counter() - start
    data = json.loads(out.read_text())
    data["run"] = {
        "size": size,
        "date": datetime.date.today().isoformat(),
        "seconds": round(seconds, 1),
        "command": " ".join(["benchmarks/" + bench.script, *args]),
    }
    out.write_text(json.dumps(data, indent=1))
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    size = parser.add_mutually_exclusive_group(required=True)
    size.add_argument("--quick", action="store_true", help="small sizes, about 6 minutes here")
    size.add_argument(
        "--full", action="store_true", help="the documented sizes plus sample efficiency (hours)"
    )
    size.add_argument("--render-only", action="store_true", help="rewrite the tables from existing results")
    size.add_argument("--check", action="store_true", help="exit 1 if BENCHMARKS.md differs from the results")
    parser.add_argument(
        "--only", default=None, help="comma-separated benchmark names (default: all at this size)"
    )
    parser.add_argument("--work", default="build/bench", help="datasets, experts and runs of --full")
    args = parser.parse_args()
    markdown = BENCHMARKS_MD.read_text()
    if args.check:
        if rewrite(markdown) != markdown:
            sys.exit(
                "BENCHMARKS.md is out of date with benchmarks/results; run benchmarks/run.py --render-only"
            )
        print("BENCHMARKS.md matches benchmarks/results")
        return
    chosen = benches(Path(args.work))
    if args.only:
        wanted = set(args.only.split(","))
        unknown = wanted - {b.name for b in chosen}
        if unknown:
            sys.exit(f"unknown benchmarks {sorted(unknown)}; choose from {[b.name for b in chosen]}")
        chosen = [b for b in chosen if b.name in wanted]
    touched: set[str] = set()
    if not args.render_only:
        size_name = "quick" if args.quick else "full"
        timings = {}
        for bench in chosen:
            if size_name == "quick" and bench.quick is None:
                print(f"skip {bench.name}: full size only", flush=True)
                continue
            timings[bench.name] = run_one(bench, size_name, Path(args.work))
            touched.update(bench.tables)
            BENCHMARKS_MD.write_text(rewrite(BENCHMARKS_MD.read_text(), set(bench.tables)))
        for name, seconds in timings.items():
            print(f"{name:28s} {seconds:7.0f} s")
        print(f"total {sum(timings.values()) / 60:.1f} min; tables rewritten: {', '.join(sorted(touched))}")
    else:
        BENCHMARKS_MD.write_text(rewrite(markdown))
        print("tables rewritten from benchmarks/results")


if __name__ == "__main__":
    main()
