"""Store throughput: write and read steps/s and MB/s for MCAP, LeRobot, and plain Parquet.

Two workloads, both synthetic with fixed seeds:
  * ``state``: HalfCheetah-sized steps (17-D observation, 6-D action, reward, done, truncated);
  * ``rgb96``: the same plus one 96x96 RGB camera.
The reference is one ``pyarrow.parquet.write_table`` of the same arrays per episode (no metadata,
no video), the cheapest honest way to put these columns on disk.

Run: .venv/bin/python benchmarks/stores.py --repeats 3 --json benchmarks/results/stores.json
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from common import machine, spread

from gri_data import Episode, EpisodeMetadata, create_writer, open_dataset
from gri_data.cli import quiet_third_party_logs


def make_episodes(n: int, length: int, camera: bool) -> list[Episode]:
    rng = np.random.default_rng(0)
    out = []
    for i in range(n):
        obs = {"observation.state": rng.normal(size=(length, 17)).astype(np.float32)}
        final = {"observation.state": rng.normal(size=17).astype(np.float32)}
        if camera:
            obs["observation.images.render"] = rng.integers(0, 256, (length, 96, 96, 3), np.uint8)
            final["observation.images.render"] = rng.integers(0, 256, (96, 96, 3), np.uint8)
        done = np.zeros(length, bool)
        trunc = np.zeros(length, bool)
        trunc[-1] = True
        out.append(
            Episode(
                obs,
                final,
                rng.uniform(-1, 1, (length, 6)).astype(np.float32),
                rng.normal(size=length).astype(np.float32),
                done,
                trunc,
                EpisodeMetadata(env_id="HalfCheetah-v5", seed=i, fps=20.0),
            )
        )
    return out


def write_parquet(root: Path, episodes: list[Episode]) -> None:
    root.mkdir(parents=True)
    for i, ep in enumerate(episodes):
        columns = {}
        for key, value in ep.columns().items():
            flat = value.reshape(len(value), -1)
            if flat.shape[1] == 1:
                columns[key] = pa.array(flat[:, 0])
            else:
                columns[key] = pa.FixedSizeListArray.from_arrays(pa.array(flat.reshape(-1)), flat.shape[1])
        pq.write_table(pa.table(columns), root / f"episode_{i:06d}.parquet")


def read_parquet(root: Path) -> int:
    return sum(pq.read_table(p).num_rows for p in sorted(root.glob("*.parquet")))


def dir_bytes(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def measure(store: str, episodes: list[Episode], tmp: Path) -> dict[str, float]:
    root = tmp / store
    shutil.rmtree(root, ignore_errors=True)
    steps = sum(ep.length for ep in episodes)
    raw_bytes = sum(v.nbytes for ep in episodes for v in ep.columns().values())
    start = time.perf_counter()
    if store == "parquet":
        write_parquet(root, episodes)
    else:
        with create_writer(root, store) as writer:
            for ep in episodes:
                writer.add(ep)
    write_s = time.perf_counter() - start
    start = time.perf_counter()
    read_steps = read_parquet(root) if store == "parquet" else sum(ep.length for ep in open_dataset(root))
    read_s = time.perf_counter() - start
    assert read_steps == steps
    return {
        "write_steps_per_s": steps / write_s,
        "write_us_per_step": 1e6 * write_s / steps,
        "write_MB_per_s": raw_bytes / write_s / 1e6,
        "read_steps_per_s": steps / read_s,
        "read_MB_per_s": raw_bytes / read_s / 1e6,
        "bytes_per_step": dir_bytes(root) / steps,
    }


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--episodes", type=int, default=10)
    parser.add_argument("--state-length", type=int, default=1000)
    parser.add_argument("--rgb-length", type=int, default=200)
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    quiet_third_party_logs()
    # Warm up the imports (lerobot, torch, datasets) so the first repeat is not an outlier.
    with tempfile.TemporaryDirectory() as tmp:
        measure("lerobot", make_episodes(1, 10, False), Path(tmp))
    results: list[dict[str, Any]] = []
    for workload, camera, length in (
        ("state", False, args.state_length),
        ("rgb96", True, args.rgb_length),
    ):
        episodes = make_episodes(args.episodes, length, camera)
        for store in ("mcap", "lerobot", "parquet"):
            runs = []
            for _ in range(args.repeats):
                with tempfile.TemporaryDirectory() as tmp:
                    runs.append(measure(store, episodes, Path(tmp)))
            row: dict[str, Any] = {
                "workload": workload,
                "store": store,
                "steps": args.episodes * length,
            }
            row.update({key: spread([r[key] for r in runs]) for key in runs[0]})
            results.append(row)
            m = {key: row[key]["median"] for key in runs[0]}
            print(
                f"{workload:6s} {store:8s} write {m['write_us_per_step']:8.2f} us/step "
                f"({m['write_MB_per_s']:7.1f} MB/s)  read {m['read_steps_per_s']:9.0f} steps/s "
                f"({m['read_MB_per_s']:7.1f} MB/s)  {m['bytes_per_step']:8.0f} B/step",
                flush=True,
            )
    if args.json:
        Path(args.json).write_text(
            json.dumps({"machine": machine(), "repeats": args.repeats, "results": results}, indent=2)
        )


if __name__ == "__main__":
    main()
