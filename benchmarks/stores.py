"""Store throughput: write and read steps/s and MB/s for MCAP, LeRobot, and plain Parquet.

Two workloads, both synthetic with fixed seeds:
  * ``state``: HalfCheetah-sized steps (17-D observation, 6-D action, reward, done, truncated);
  * ``rgb96``: the same plus one 96x96 RGB camera.
The reference is one ``pyarrow.parquet.write_table`` of the same arrays per episode (no metadata,
no video), the cheapest honest way to put these columns on disk. Two more peers write the same
episodes:
  * ``lerobot-raw``: lerobot's own ``LeRobotDataset.create / add_frame / save_episode / finalize``
    loop with the same features and nothing of ours (the lower bound of the LeRobot store's cost);
  * ``minari``: Minari's ``DataCollector`` wrapped around a replay env that returns the episode's
    arrays, then ``create_dataset``. The replay loop's own time (the same env, unwrapped) is
    measured and subtracted, so the figure is the collector's cost. Minari is state-only here.

Run: .venv/bin/python benchmarks/stores.py --repeats 3 --json benchmarks/results/stores.json
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from common import spread, write_results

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


class ReplayEnv(gym.Env):  # type: ignore[type-arg]
    """A gymnasium env that plays back stored episodes: reset gives episode i, step returns its arrays."""

    def __init__(self, episodes: list[Episode]) -> None:  # noqa: D107
        first = episodes[0]
        dim = first.observations["observation.state"].shape[1]
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (dim,), np.float32)
        self.action_space = gym.spaces.Box(-1, 1, (first.action.shape[1],), np.float32)
        self.episodes, self.index, self.t = episodes, -1, 0

    def _obs(self) -> np.ndarray:
        ep = self.episodes[self.index]
        state = ep.observations["observation.state"]
        return state[self.t] if self.t < ep.length else ep.final_observation["observation.state"]

    def reset(self, *, seed: int | None = None, options: Any = None) -> tuple[np.ndarray, dict[str, Any]]:
        """The next stored episode's first observation."""
        self.index, self.t = self.index + 1, 0
        return self._obs(), {}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        """The stored transition; the action is ignored."""
        ep, t = self.episodes[self.index], self.t
        self.t += 1
        return self._obs(), float(ep.reward[t]), bool(ep.terminated[t]), bool(ep.truncated[t]), {}


def replay(env: Any, episodes: list[Episode]) -> None:
    for ep in episodes:
        env.reset()
        for t in range(ep.length):
            env.step(ep.action[t])


def write_minari(root: Path, episodes: list[Episode]) -> float:
    """Seconds the DataCollector spent, the bare replay loop subtracted."""
    import os

    import minari

    os.environ["MINARI_DATASETS_PATH"] = str(root)
    bare = ReplayEnv(episodes)
    start = time.perf_counter()
    replay(bare, episodes)
    bare_s = time.perf_counter() - start
    inner = ReplayEnv(episodes)
    start = time.perf_counter()
    collector = minari.DataCollector(inner)
    replay(collector, episodes)
    collector.create_dataset("bench/replay-v0", algorithm_name="replay", author="benchmarks")
    return time.perf_counter() - start - bare_s


def read_minari(root: Path) -> int:
    import os

    import minari

    os.environ["MINARI_DATASETS_PATH"] = str(root)
    dataset = minari.load_dataset("bench/replay-v0")
    return sum(len(ep.actions) for ep in dataset.iterate_episodes())


def write_lerobot_raw(root: Path, episodes: list[Episode]) -> None:
    """The lerobot library's own loop, with the features our store would declare."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from gri_data.stores.lerobot_store import _lerobot_feature, _quiet_lerobot

    spec = episodes[0].feature_spec()
    features = {k: _lerobot_feature(k, f, "video") for k, f in spec.features.items()}
    with _quiet_lerobot():
        dataset = LeRobotDataset.create("bench/raw", fps=20, features=features, root=root, use_videos=True)
    for ep in episodes:
        columns = ep.columns()
        for t in range(ep.length):
            frame: dict[str, Any] = {k: (v[t : t + 1] if v.ndim == 1 else v[t]) for k, v in columns.items()}
            frame["task"] = "bench"
            dataset.add_frame(frame)
        with _quiet_lerobot():
            dataset.save_episode()
    with _quiet_lerobot():
        dataset.finalize()


def read_lerobot_raw(root: Path) -> int:
    import pyarrow.dataset as ds

    return int(ds.dataset(root / "data", format="parquet").count_rows())


def dir_bytes(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def measure(store: str, episodes: list[Episode], tmp: Path) -> dict[str, float]:
    root = tmp / store
    shutil.rmtree(root, ignore_errors=True)
    steps = sum(ep.length for ep in episodes)
    raw_bytes = sum(v.nbytes for ep in episodes for v in ep.columns().values())
    start = time.perf_counter()
    minari_s = None
    if store == "parquet":
        write_parquet(root, episodes)
    elif store == "lerobot-raw":
        write_lerobot_raw(root, episodes)
    elif store == "minari":
        minari_s = write_minari(root, episodes)
    else:
        with create_writer(root, store) as writer:
            for ep in episodes:
                writer.add(ep)
    write_s = time.perf_counter() - start if minari_s is None else minari_s
    start = time.perf_counter()
    readers = {"parquet": read_parquet, "lerobot-raw": read_lerobot_raw, "minari": read_minari}
    read = readers.get(store, lambda r: sum(ep.length for ep in open_dataset(r)))
    read_steps = read(root)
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
    warnings.filterwarnings("ignore", module="minari")
    import datasets

    datasets.disable_progress_bars()
    # Warm up the imports (lerobot, torch, datasets) so the first repeat is not an outlier.
    with tempfile.TemporaryDirectory() as tmp:
        measure("lerobot", make_episodes(1, 10, False), Path(tmp))
    results: list[dict[str, Any]] = []
    for workload, camera, length in (
        ("state", False, args.state_length),
        ("rgb96", True, args.rgb_length),
    ):
        episodes = make_episodes(args.episodes, length, camera)
        stores = ("mcap", "lerobot", "lerobot-raw", "parquet") + (() if camera else ("minari",))
        for store in stores:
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
    write_results(args.json, repeats=args.repeats, results=results)


if __name__ == "__main__":
    main()
