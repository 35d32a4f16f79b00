"""Markdown tables for BENCHMARKS.md, rendered from the raw results in ``benchmarks/results/``.

Each renderer takes the JSON a benchmark script wrote and returns a table; ``run.py`` puts it
between the ``<!-- BEGIN name -->`` and ``<!-- END name -->`` markers, with the machine, the size
and the date. Targets are judged here, from the numbers, so a table cannot claim more than the run
measured.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

RESULTS = Path(__file__).parent / "results"
MARKER = re.compile(r"(<!-- BEGIN (?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- END (?P=name) -->)", re.S)


def _num(value: float) -> str:
    """A figure with sensible digits: 7.8M, 154k, 1,260, 86, 5.1, 0.759."""
    magnitude = abs(value)
    if magnitude >= 1e6:
        return f"{value / 1e6:.1f}M"
    if magnitude >= 1e5:
        return f"{value / 1e3:.0f}k"
    if magnitude >= 1e4:
        return f"{value / 1e3:.1f}k"
    if magnitude >= 100:
        return f"{value:,.0f}"
    if magnitude >= 10:
        return f"{value:.1f}"
    return f"{value:.3g}" if magnitude < 1 else f"{value:.2f}"


def _spread(s: dict[str, Any]) -> str:
    return f"{_num(s['median'])} ({_num(s['min'])}-{_num(s['max'])})"


def _table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def recording(data: dict[str, Any]) -> str:
    """record() against the bare env+expert loop; target: ratio >= 0.9."""
    rows = []
    for r in data["results"]:
        ratio = r["ratio"]["median"]
        verdict = "meets" if ratio >= 0.9 else f"**misses** ({ratio:.2f})"
        rows.append(
            [
                r["workload"],
                "yes" if r["camera"] else "no",
                r["store"],
                _spread(r["bare_steps_per_s"]),
                _spread(r["record_steps_per_s"]),
                f"**{ratio:.2f}** ({r['ratio']['min']:.2f}-{r['ratio']['max']:.2f})",
                verdict,
            ]
        )
    header = ["workload", "camera", "store", "bare loop steps/s", "recorded steps/s", "ratio", ">= 0.9"]
    return _table(header, rows)


def stores(data: dict[str, Any]) -> str:
    """Write/read throughput and size, each store against plain Parquet; target: within 2x."""
    rows = []
    by = {(r["workload"], r["store"]): r for r in data["results"]}
    for r in data["results"]:
        ref = by[(r["workload"], "parquet")]
        write = r["write_us_per_step"]["median"] / ref["write_us_per_step"]["median"]
        read = r["read_steps_per_s"]["median"] / ref["read_steps_per_s"]["median"]
        target = "—"
        if r["workload"] == "state" and r["store"] in ("mcap", "lerobot"):
            target = "meets" if write <= 2 else f"**misses** ({write:.1f}x)"
        raw = r["store"] == "lerobot-raw"
        rows.append(
            [
                r["workload"],
                r["store"],
                _spread(r["write_us_per_step"]),
                f"{write:.2f}x" if r["store"] != "parquet" else "1",
                "rows only" if raw else _spread(r["read_steps_per_s"]),
                "—" if raw or r["store"] == "parquet" else f"{read:.2f}x",
                f"{r['bytes_per_step']['median']:,.0f}",
                target,
            ]
        )
    header = [
        "workload",
        "store",
        "write us/step",
        "write time vs parquet",
        "read steps/s",
        "read speed vs parquet",
        "bytes/step",
        "within 2x of parquet (state)",
    ]
    return _table(header, rows)


def replay(data: dict[str, Any]) -> str:
    """Our replay buffer against SB3's ReplayBuffer; target: sampling at least as fast."""
    res = data["results"]
    add_ours = res["add transitions/s, gri-data (whole episodes)"]
    add_sb3 = res["add transitions/s, SB3 (one per call)"]
    rows = [
        [
            "add (transitions/s)",
            _spread(add_ours) + ", whole episodes",
            _spread(add_sb3) + ", one per call",
            f"{add_ours['median'] / add_sb3['median']:.1f}x",
            "—",
        ]
    ]
    for batch in (256, 5120):
        ours, sb3 = res[f"sample {batch} us, gri-data"], res[f"sample {batch} us, SB3"]
        speedup = sb3["median"] / ours["median"]
        rows.append(
            [
                f"sample {batch} (us)",
                _spread(ours),
                _spread(sb3),
                f"{speedup:.2f}x {'faster' if speedup >= 1 else 'slower'}",
                "meets" if speedup >= 1 else "**misses**",
            ]
        )
    return _table(["operation", "gri-data", "SB3", "ratio", "sampling >= SB3"], rows)


def updates(data: dict[str, Any]) -> str:
    """Gradient updates/s, ours against SB3 at the same sizes; target: at least equal."""
    res = data["results"]
    rows = []
    for name, value in res.items():
        algo = name.split(",")[0]
        sb3 = res[f"{algo}, SB3"]["median"]
        ratio = value["median"] / sb3
        ours = "SB3" not in name
        verdict = ("meets" if ratio >= 1 else f"**misses** ({ratio:.2f})") if ours else "—"
        rows.append([name, _spread(value), f"{ratio:.2f}" if ours else "1", verdict])
    return _table(["learner", "updates/s", "vs SB3", ">= SB3"], rows)


def autopilot(datas: list[dict[str, Any]]) -> str:
    """Autopilot quality per env and variant."""
    rows = []
    for data in datas:
        label = f"{data['env']} ({data['results'][0]['episodes']}"
        label += f", first {data['max_steps']} steps)" if data.get("max_steps") else ")"
        for r in data["results"]:
            bold = r["variant"] == "autopilot-27x4"
            rows.append(
                [
                    label,
                    f"**{r['variant']}**" if bold else r["variant"],
                    f"{r['reward_per_step_mean']:.3f}",
                    f"{r['reward_per_step_median']:.3f} ({r['reward_per_step_min']:.3f}-"
                    f"{r['reward_per_step_max']:.3f})",
                    f"{r['return_mean']:.1f} +- {r['return_std']:.1f}",
                    f"{r['crash_rate']:.0%}",
                    f"{r['length_mean']:.0f}",
                ]
            )
    header = [
        "env (episodes)",
        "variant",
        "reward/step (total/steps)",
        "per-episode reward/step median (min-max)",
        "return mean +- std",
        "crash rate",
        "mean length",
    ]
    return _table(header, rows)


def convert_memory(data: dict[str, Any]) -> str:
    """Peak RSS of a conversion as the dataset grows."""
    rows = [
        [str(r["episodes"]), f"{r['raw_MB']:.0f} MB", f"{r['peak_rss_MB']:.0f} MB"] for r in data["results"]
    ]
    return _table(["episodes", "raw data", "peak RSS"], rows)


def learning(data: dict[str, Any]) -> str:
    """Eval return at each mark: every seed, then the median, one column per method."""
    methods = list(data["table"])
    marks = sorted({m["env_steps"] for marks in data["table"].values() for m in marks})
    rows = []
    for step in marks:
        row = [f"{step:,}"]
        for method in methods:
            mark = next((m for m in data["table"][method] if m["env_steps"] == step), None)
            if mark is None:
                row.append("—")
                continue
            if len(mark["returns"]) == 1:
                row.append(_num(mark["returns"][0]))
                continue
            seeds = ", ".join(_num(v) for v in mark["returns"])
            row.append(f"{seeds} — **{_num(mark['median'])}**")
        rows.append(row)
    table = _table(["env steps", *methods], rows)
    finals = []
    for method in methods:
        runs = data.get("runs", [])
        last = [run["rows"][-1] for run in runs if run["method"] == method and run["rows"]]
        if last and all("updates" in r and "demo_fraction" in r for r in last):
            updates = ", ".join(_num(float(r["updates"])) for r in last)
            fraction = ", ".join(f"{float(r['demo_fraction']):.2f}" for r in last)
            finals.append(f"{method}: updates {updates}; realised demo fraction {fraction}")
    if finals:
        table += "\n\nAt the last mark (per seed) — " + "; ".join(finals) + "."
    if "expert_return" in data:
        table += f"\n\nExpert (dataset mean return): {_num(data['expert_return'])}."
    return table


def _load(name: str) -> dict[str, Any]:
    loaded: dict[str, Any] = json.loads((RESULTS / f"{name}.json").read_text())
    return loaded


AUTOPILOT_ENVS = [
    "highway-fast-v0",
    "highway-v0",
    "merge-v0",
    "roundabout-v0",
    "racetrack-v0",
    "intersection-v0",
]

# name -> (result files it reads, renderer)
RENDERERS: dict[str, tuple[list[str], Callable[[], str]]] = {
    "recording": (["recording"], lambda: recording(_load("recording"))),
    "stores": (["stores"], lambda: stores(_load("stores"))),
    "replay": (["replay"], lambda: replay(_load("replay"))),
    "updates": (["updates"], lambda: updates(_load("updates"))),
    "autopilot": (
        [f"autopilot_{e}" for e in AUTOPILOT_ENVS],
        lambda: autopilot(
            [_load(f"autopilot_{e}") for e in AUTOPILOT_ENVS if (RESULTS / f"autopilot_{e}.json").exists()]
        ),
    ),
    "convert_memory": (["convert_memory"], lambda: convert_memory(_load("convert_memory"))),
    "gri_highway": (["gri_highway"], lambda: learning(_load("gri_highway"))),
    "gri_hopper_sac": (["gri_hopper_sac"], lambda: learning(_load("gri_hopper_sac"))),
    "gri_hopper_ddpg": (["gri_hopper_ddpg"], lambda: learning(_load("gri_hopper_ddpg"))),
    "gri_hopper_sweep": (["gri_hopper_sweep"], lambda: learning(_load("gri_hopper_sweep"))),
    "gri_halfcheetah_sac": (["gri_halfcheetah_sac"], lambda: learning(_load("gri_halfcheetah_sac"))),
    "gri_halfcheetah_ddpg": (["gri_halfcheetah_ddpg"], lambda: learning(_load("gri_halfcheetah_ddpg"))),
    "gri_halfcheetah_sweep": (["gri_halfcheetah_sweep"], lambda: learning(_load("gri_halfcheetah_sweep"))),
    "gri_walker2d_sac": (["gri_walker2d_sac"], lambda: learning(_load("gri_walker2d_sac"))),
}


def provenance(files: list[str]) -> str:
    """The line under each table: machine, size, date and command of the run that made it."""
    data = _load(files[0])
    machine = data.get("machine", "unknown machine")
    run = data.get("run", {})
    size = run.get("size", "hand-run")
    when = run.get("date", "before the entry point existed")
    command = f" Command: `{run['command']}`." if "command" in run else ""
    raw = f"Raw: `benchmarks/results/{files[0]}.json`."
    return f"_Machine: {machine}. Size: {size}. Date: {when}.{command} {raw}_"


def render(name: str) -> str:
    """The block that goes between one pair of markers."""
    files, renderer = RENDERERS[name]
    return f"{renderer()}\n\n{provenance(files)}\n"


def rewrite(markdown: str, names: set[str] | None = None) -> str:
    """BENCHMARKS.md with every (or the named) marked block regenerated from the results."""

    def replace(match: re.Match[str]) -> str:
        name = match["name"]
        if name not in RENDERERS or (names is not None and name not in names):
            return match[0]
        return f"{match[1]}{render(name)}{match[4]}"

    return MARKER.sub(replace, markdown)
