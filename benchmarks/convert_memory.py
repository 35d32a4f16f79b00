"""Conversion memory stays flat as the dataset grows: peak RSS of convert-demos at 10 vs 40 episodes.

Each conversion runs in a fresh process (``convert-demos``) so its peak RSS (``ru_maxrss`` of the
child) is its own. Episodes are 1000 HalfCheetah-sized steps plus a 64x64 camera (about 12 MB of raw
frames each), so a converter that held the dataset would grow by ~360 MB between the two sizes.

Run: .venv/bin/python benchmarks/convert_memory.py --json benchmarks/results/convert_memory.json
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from common import write_results

from gri_data import Episode, EpisodeMetadata, create_writer


def write_dataset(root: Path, episodes: int) -> None:
    rng = np.random.default_rng(0)
    with create_writer(root, "mcap") as writer:
        for i in range(episodes):
            length = 1000
            frames = rng.integers(0, 256, (length, 64, 64, 3), np.uint8)
            writer.add(
                Episode(
                    {
                        "observation.state": rng.normal(size=(length, 17)).astype(np.float32),
                        "observation.images.render": frames,
                    },
                    {"observation.state": np.zeros(17, np.float32), "observation.images.render": frames[-1]},
                    rng.uniform(-1, 1, (length, 6)).astype(np.float32),
                    rng.normal(size=length).astype(np.float32),
                    np.zeros(length, bool),
                    np.eye(1, length, length - 1, dtype=bool)[0],
                    EpisodeMetadata(env_id="HalfCheetah-v5", seed=i, fps=20.0),
                )
            )


CHILD = """
import resource, sys
from converters.convert import ConvertConfig, convert
convert(ConvertConfig(sys.argv[1], sys.argv[2], to=sys.argv[3], camera_storage="image"))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)
"""


def peak_rss_mb(src: Path, dst: Path, to: str) -> float:
    """Peak RSS of a fresh process that runs one conversion."""
    out = subprocess.run(
        [sys.executable, "-c", CHILD, str(src), str(dst), to], check=True, capture_output=True, text=True
    )
    return int(out.stdout.split()[-1]) / 1024  # KiB -> MiB


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--sizes", default="10,40")
    parser.add_argument("--json", default=None)
    args = parser.parse_args()
    results = []
    with tempfile.TemporaryDirectory(dir=os.environ.get("TMPDIR")) as tmp:
        for size in (int(s) for s in args.sizes.split(",")):
            src = Path(tmp) / f"src{size}"
            write_dataset(src, size)
            rss = peak_rss_mb(src, Path(tmp) / f"lr{size}", "lerobot")
            raw_mb = size * 1000 * (64 * 64 * 3 + 17 * 4 + 6 * 4 + 6) / 1e6
            results.append({"episodes": size, "raw_MB": raw_mb, "peak_rss_MB": rss})
            print(
                f"{size:3d} episodes ({raw_mb:6.0f} MB raw): peak RSS mcap->lerobot {rss:6.0f} MB",
                flush=True,
            )
    write_results(args.json, results=results)


if __name__ == "__main__":
    main()
