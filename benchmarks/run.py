"""Run every benchmark at one size and rewrite the tables in BENCHMARKS.md from the results.

Sizes:
  --quick   every comparison with peers (recording, stores, replay, updates, autopilot quality,
            conversion memory) at small sizes: about 15 minutes on a 2-core CPU machine.
  --full    the same at the sizes BENCHMARKS.md's prose discusses, plus the sample-efficiency
            studies (GRI-DQN on highway-fast-v0; a Hopper-v5 SAC expert, its 200-episode dataset,
            GRI-SAC, GRI-DDPG and the p_demo sweep). Many hours on a 2-core CPU.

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


def _highway_demos(work: Path) -> None:
    if not (work / "demos-hw").exists():
        _sh([str(BIN / "record-demos"), "--env", "highway-fast-v0", "--expert", "idm", "--episodes", "50",
             "--workers", "2", "--format", "mcap", "--out", str(work / "demos-hw"), "--quiet"])  # fmt: skip


def _hopper_demos(work: Path) -> None:
    expert = work / "experts" / "hopper-sac"
    if not (expert / "checkpoint.pt").exists():
        _sh([str(BIN / "train-from-dataset"), "--env", "Hopper-v5", "--algo", "sac", "--p-demo", "0",
             "--steps", "60000", "--eval-every", "10000", "--out", str(expert), "--quiet"])  # fmt: skip
    if not (work / "demos-hopper").exists():
        out = str(work / "demos-hopper")
        _sh([str(BIN / "record-demos"), "--env", "Hopper-v5", "--expert", f"policy:{expert}", "--episodes",
             "200", "--workers", "2", "--format", "mcap", "--out", out, "--quiet"])  # fmt: skip


def benches(work: Path) -> list[Bench]:
    """Every benchmark, in the order they run."""
    hopper = ["--dataset", str(work / "demos-hopper"), "--env", "Hopper-v5", "--out", str(work / "mujoco")]
    return [
        Bench(
            "recording",
            "recording.py",
            ["--repeats", "3", "--episodes", "2", "--mujoco-episodes", "2", "--camera-steps", "40"],
            ["--repeats", "5", "--episodes", "5", "--mujoco-episodes", "5"],
            ["recording"],
        ),  # fmt: skip
        Bench(
            "stores",
            "stores.py",
            ["--repeats", "3", "--episodes", "5", "--rgb-length", "100"],
            ["--repeats", "5", "--episodes", "10"],
            ["stores"],
        ),  # fmt: skip
        Bench("replay", "replay.py", ["--repeats", "3"], ["--repeats", "5"], ["replay"]),
        Bench("updates", "updates.py", ["--repeats", "3", "--steps", "300"], ["--repeats", "5"], ["updates"]),
        Bench(
            "autopilot_highway-fast-v0",
            "autopilot.py",
            ["--episodes", "5"],
            ["--episodes", "20"],
            ["autopilot"],
        ),  # fmt: skip
        Bench(
            "convert_memory",
            "convert_memory.py",
            ["--sizes", "2,8"],
            ["--sizes", "10,40"],
            ["convert_memory"],
        ),
        Bench(
            "gri_highway",
            "gri_highway.py",
            None,
            ["--dataset", str(work / "demos-hw"), "--steps", "30000", "--out", str(work / "gri")],
            ["gri_highway"],
            _highway_demos,
        ),  # fmt: skip
        Bench(
            "gri_hopper_sac",
            "gri_mujoco.py",
            None,
            [*hopper, "--algo", "sac", "--p-demo", "0,0.2", "--steps", "20000", "--eval-every", "4000"],
            ["gri_hopper_sac"],
            _hopper_demos,
        ),  # fmt: skip
        Bench(
            "gri_hopper_ddpg",
            "gri_mujoco.py",
            None,
            [*hopper, "--algo", "ddpg", "--p-demo", "0,0.2", "--steps", "20000", "--eval-every", "4000"],
            ["gri_hopper_ddpg"],
            _hopper_demos,
        ),  # fmt: skip
        Bench(
            "gri_hopper_sweep",
            "gri_mujoco.py",
            None,
            [
                *hopper,
                "--algo",
                "sac",
                "--p-demo",
                "0,0.1,0.2,0.4,0.6",
                "--seeds",
                "1",
                "--steps",
                "20000",
                "--eval-every",
                "4000",
            ],
            ["gri_hopper_sweep"],
            _hopper_demos,
        ),  # fmt: skip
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
    size.add_argument("--quick", action="store_true", help="small sizes, about 15 minutes here")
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
