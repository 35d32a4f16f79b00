from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from typer.testing import CliRunner

from gri_data import open_dataset
from gri_data.errors import FeatureMismatchError
from recorders.record import RecordConfig, record
from trainers.agents import GriMixer
from trainers.checkpoint import load_checkpoint
from trainers.cli import app
from trainers.config import TrainConfig
from trainers.run import Trainer, resume, train

ENV = "highway-fast-v0"


@pytest.fixture(scope="module")
def demos(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("demos") / "hw"
    record(RecordConfig(ENV, "idm", 3, out, format="mcap", max_steps=40))
    return out


def small(out: Path, dataset: Path | None, **kwargs: object) -> TrainConfig:
    base: dict[str, object] = {
        "env_id": ENV,
        "algo": "dqn",
        "out": out,
        "dataset": dataset,
        "p_demo": 0.5 if dataset else 0.0,
        "steps": 160,
        "max_episode_steps": 40,
        "min_buffer": 50,
        "eval_every": 80,
        "eval_episodes": 1,
        "batch_size": 16,
        "buffer_size": 2_000,
        "hidden": (32, 32),
        "target_update": 20,
    }
    base.update(kwargs)
    return TrainConfig(**base)  # type: ignore[arg-type]


def read_metrics(run: Path) -> list[dict[str, str]]:
    with open(run / "metrics.csv") as stream:
        return list(csv.DictReader(stream))


def test_gri_run_writes_the_contract_files(tmp_path: Path, demos: Path) -> None:
    trainer = train(small(tmp_path / "run", demos, n_step=1))
    run = tmp_path / "run"
    assert {p.name for p in run.iterdir()} >= {
        "checkpoint.pt",
        "metrics.csv",
        "config.json",
        "learning_curve.png",
    }
    rows = read_metrics(run)
    assert len(rows) == 2 and {"env_steps", "demo_transitions", "updates", "eval_return"} <= set(rows[0])
    last = rows[-1]
    assert int(last["env_steps"]) == trainer.counters.env_steps >= 160
    assert int(last["demo_transitions"]) == trainer.counters.demo_transitions > 0
    assert int(last["updates"]) == trainer.backbone.updates > 0
    added = trainer.buffer.added
    assert float(last["demo_fraction"]) == pytest.approx(trainer.counters.demo_transitions / added, abs=1e-6)
    # every demo reward became r_demo = 1 (highway-env's maximum); exploration keeps true rewards
    buffer = trainer.buffer
    assert np.all(buffer.rewards[: buffer.size][buffer.is_demo[: buffer.size]] == 1.0)
    explore = buffer.rewards[: buffer.size][~buffer.is_demo[: buffer.size]]
    assert explore.min() < 1.0
    assert json.loads((run / "config.json").read_text())["p_demo"] == 0.5
    state = load_checkpoint(run / "checkpoint.pt")
    assert {"backbone", "buffer", "numpy_rng", "torch_rng", "counters", "policy", "config"} <= set(state)


def test_updates_are_scheduled_per_transition(tmp_path: Path, demos: Path) -> None:
    trainer = train(small(tmp_path / "run", demos, updates_per_step=2.0))
    # all transitions added after the buffer first reached min_buffer trigger 2 updates each
    assert trainer.backbone.updates <= 2 * trainer.buffer.added
    assert trainer.backbone.updates >= 2 * (trainer.buffer.added - 50 - 40)


def test_vanilla_and_sqil(tmp_path: Path, demos: Path) -> None:
    vanilla = train(small(tmp_path / "dqn", None))
    assert vanilla.counters.demo_transitions == 0 and vanilla.buffer.demo_fraction == 0
    sqil = train(small(tmp_path / "sqil", demos, sqil=True, n_step=1))
    size = sqil.buffer.size
    rewards, is_demo = sqil.buffer.rewards[:size], sqil.buffer.is_demo[:size]
    assert np.all(rewards[~is_demo] == 0.0) and np.all(rewards[is_demo] == 1.0)


def test_mixer_draws_demos_with_probability_p_demo(demos: Path) -> None:
    from trainers.agents import DemoAgent

    mixer = GriMixer(DemoAgent(open_dataset(demos), 1.0, True), 0.25)
    rng = np.random.default_rng(0)
    share = np.mean([mixer.next_is_demo(rng) for _ in range(20_000)])
    assert share == pytest.approx(0.25, abs=0.01)
    assert not GriMixer(None, 0.0).next_is_demo(rng)


def test_resumed_run_matches_an_uninterrupted_one(tmp_path: Path, demos: Path) -> None:
    whole = train(small(tmp_path / "whole", demos, algo="iqn", steps=240))
    stopped = Trainer(small(tmp_path / "cut", demos, algo="iqn", steps=240))

    def stop_midway(trainer: Trainer) -> None:
        if trainer.counters.env_steps >= 100:
            trainer.stop_requested = True

    stopped.run(stop_midway)
    assert stopped.counters.env_steps < 240
    resumed = resume(tmp_path / "cut")
    assert resumed.counters.env_steps == whole.counters.env_steps
    drop = {"wall_s"}
    a = [{k: v for k, v in r.items() if k not in drop} for r in read_metrics(tmp_path / "whole")]
    b = [{k: v for k, v in r.items() if k not in drop} for r in read_metrics(tmp_path / "cut")]
    assert a == b and len(a) == 3
    for key, value in whole.backbone.online.state_dict().items():
        assert torch.equal(value, resumed.backbone.online.state_dict()[key]), key


def test_checkpoint_drives_record_demos(tmp_path: Path, demos: Path) -> None:
    trainer = train(small(tmp_path / "run", demos))
    record(
        RecordConfig(
            ENV,
            f"policy:{tmp_path / 'run' / 'checkpoint.pt'}",
            1,
            tmp_path / "ds",
            format="mcap",
            max_steps=10,
        )
    )
    episode = open_dataset(tmp_path / "ds")[0]
    greedy = [trainer.backbone.greedy(obs) for obs in episode.observations["observation.state"]]
    assert episode.action_discrete is not None and episode.action_discrete.tolist() == greedy


def test_mismatches_are_clear_errors(tmp_path: Path, demos: Path) -> None:
    with pytest.raises(FeatureMismatchError, match="recorded on highway-fast-v0"):
        Trainer(small(tmp_path / "a", demos, env_id="highway-v0"))
    with pytest.raises(ValueError, match="needs --dataset"):
        small(tmp_path / "b", None, p_demo=0.3)
    with pytest.raises(FileExistsError, match="--resume"):
        train(small(tmp_path / "c", None))
        train(small(tmp_path / "c", None))


def test_cli_smoke_and_bad_input(tmp_path: Path, demos: Path) -> None:
    runner = CliRunner()
    args = [
        "--dataset",
        str(demos),
        "--env",
        ENV,
        "--algo",
        "dqn",
        "--p-demo",
        "0.5",
        "--steps",
        "80",
        "--min-buffer",
        "40",
        "--eval-every",
        "80",
        "--eval-episodes",
        "1",
        "--batch-size",
        "8",
        "--out",
        str(tmp_path / "run"),
    ]
    result = runner.invoke(app, args)
    assert result.exit_code == 0, result.output
    assert "realised demo fraction" in result.output
    assert len(read_metrics(tmp_path / "run")) == 1
    bad = runner.invoke(app, ["--env", ENV, "--out", str(tmp_path / "x"), "--p-demo", "2"])
    assert bad.exit_code == 2 and bad.output.startswith("error: ") and "p-demo" in bad.output


@pytest.mark.parametrize("algo", ["sac", "ddpg"])
def test_continuous_gri_on_mujoco(tmp_path: Path, algo: str) -> None:
    demos = tmp_path / "demos"
    record(
        RecordConfig(
            "HalfCheetah-v5",
            "policy:tests.recorders.policies:half_throttle",
            2,
            demos,
            format="mcap",
            max_steps=30,
        )
    )
    best = max(float(ep.reward.max()) for ep in open_dataset(demos))
    config = small(
        tmp_path / "run",
        demos,
        env_id="HalfCheetah-v5",
        algo=algo,
        max_episode_steps=30,
        steps=120,
        eval_every=60,
        p_demo=0.5,
        batch_size=16,
        n_step=None,
    )
    trainer = train(config)
    assert trainer.setup.r_demo == pytest.approx(best)  # the paper's MuJoCo choice, from the stored rewards
    size = trainer.buffer.size
    assert np.allclose(trainer.buffer.rewards[:size][trainer.buffer.is_demo[:size]], best)
    assert trainer.buffer.actions.shape[1] == 6 and trainer.backbone.updates > 0
    assert len(read_metrics(tmp_path / "run")) == 2
    record(
        RecordConfig(
            "HalfCheetah-v5", f"policy:{tmp_path / 'run'}", 1, tmp_path / "again", format="mcap", max_steps=5
        )
    )
    assert open_dataset(tmp_path / "again")[0].action.shape == (5, 6)


def test_expert_training_needs_no_dataset(tmp_path: Path) -> None:
    trainer = train(
        small(
            tmp_path / "run",
            None,
            env_id="HalfCheetah-v5",
            algo="sac",
            max_episode_steps=30,
            steps=60,
            eval_every=60,
            batch_size=16,
            n_step=None,
        )
    )
    assert trainer.counters.demo_transitions == 0 and trainer.backbone.updates > 0


def test_sac_resume_matches_too(tmp_path: Path) -> None:
    def config(out: Path) -> TrainConfig:
        return small(
            out,
            None,
            env_id="HalfCheetah-v5",
            algo="sac",
            max_episode_steps=30,
            steps=150,
            eval_every=60,
            batch_size=16,
            n_step=None,
        )

    whole = train(config(tmp_path / "whole"))
    cut = Trainer(config(tmp_path / "cut"))
    cut.run(lambda t: setattr(t, "stop_requested", t.counters.env_steps >= 60))
    resumed = resume(tmp_path / "cut")
    assert resumed.counters.env_steps == whole.counters.env_steps
    a = [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(tmp_path / "whole")]
    b = [{k: v for k, v in r.items() if k != "wall_s"} for r in read_metrics(tmp_path / "cut")]
    assert a == b


def test_ctrl_c_saves_a_checkpoint(tmp_path: Path, demos: Path) -> None:
    import signal
    import subprocess
    import sys
    import time

    exe = Path(sys.executable).with_name("train-from-dataset")
    run = tmp_path / "run"
    proc = subprocess.Popen(
        [
            str(exe),
            "--dataset",
            str(demos),
            "--env",
            ENV,
            "--steps",
            "100000",
            "--min-buffer",
            "40",
            "--batch-size",
            "8",
            "--eval-every",
            "100000",
            "--out",
            str(run),
            "--quiet",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.time() + 120
    while not (run / "config.json").exists() and time.time() < deadline:
        time.sleep(0.5)
    time.sleep(3)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    state = load_checkpoint(run / "checkpoint.pt")
    counters = json.loads(state["counters"])
    assert 0 < counters["env_steps"] < 100_000
