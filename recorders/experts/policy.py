"""Pretrained-policy experts: gri-data checkpoints, SB3 zips, TorchScript, Python callables."""

from __future__ import annotations

import importlib
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from recorders.experts.idm import ExpertError

_CALLABLE = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_]\w*$")
SB3_ALGOS = ("SAC", "TD3", "DDPG", "PPO", "A2C", "DQN")


class PolicyExpert:
    """Wraps any ``obs -> action`` function as an expert."""

    def __init__(self, name: str, act: Callable[[np.ndarray], np.ndarray], kind: str) -> None:
        """Create from a loaded policy function."""
        self.name = name
        self.kind = kind
        self._act = act
        self._space: gym.spaces.Box | None = None

    def reset(self, env: gym.Env, seed: int | None = None) -> None:
        """Remember the action space, to clip commands into it."""
        space = env.action_space
        if not isinstance(space, gym.spaces.Box):
            raise ExpertError(f"policy experts need a continuous action space, got {space}")
        self._space = space

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        """The policy's action, clipped to the action space."""
        action: np.ndarray = np.asarray(self._act(observation), np.float32).reshape(-1)
        if self._space is not None:
            if action.shape != self._space.shape:
                raise ExpertError(
                    f"policy {self.name} returned an action of shape {action.shape}; the env "
                    f"expects {self._space.shape}; was it trained on this env?"
                )
            action = np.clip(action, self._space.low, self._space.high)
        return action

    def settings_json(self) -> dict[str, Any]:
        """The loader kind, for metadata."""
        return {"loader": self.kind}


def load_policy_expert(source: str, trust_pickles: bool = False) -> PolicyExpert:
    """Load ``source`` (the part after ``policy:``).

    * ``RUN/checkpoint.pt`` or ``RUN``: a gri-data checkpoint (safe: no pickles);
    * ``model.zip``: a Stable-Baselines3 model (pickles: needs ``trust_pickles``);
    * ``policy.ts`` / ``.pt`` TorchScript: code you chose to run;
    * ``package.module:function``: a Python callable ``obs -> action``; code you chose to run.

    Raises:
        ExpertError: if the source does not exist or cannot be loaded.
    """
    path = Path(source)
    if path.is_dir() and (path / "checkpoint.pt").is_file():
        path = path / "checkpoint.pt"
    if path.is_file():
        if path.suffix == ".zip":
            return _load_sb3(path, trust_pickles)
        return _load_torch_file(path)
    if _CALLABLE.match(source):
        return _load_callable(source)
    raise ExpertError(
        f"policy source '{source}' is neither a file nor module:function; pass a checkpoint, "
        "an SB3 .zip, a TorchScript file or package.module:function"
    )


def _load_torch_file(path: Path) -> PolicyExpert:
    import torch

    from trainers.checkpoint import CheckpointError, is_torchscript, load_policy

    if not is_torchscript(path):
        try:
            loaded = load_policy(path)
        except CheckpointError as exc:
            raise ExpertError(str(exc)) from exc
        return PolicyExpert(f"policy:{path}", loaded.act, "gri-data-checkpoint")
    module = torch.jit.load(str(path), map_location="cpu")
    module.eval()

    def act(observation: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            return module(torch.as_tensor(observation, dtype=torch.float32)[None])[0].numpy()

    return PolicyExpert(f"policy:{path}", act, "torchscript")


def _load_sb3(path: Path, trust_pickles: bool) -> PolicyExpert:
    if not trust_pickles:
        raise ExpertError(
            f"{path} is a Stable-Baselines3 zip, which unpickles code when loaded; pass "
            "--trust-pickles if you trust its author"
        )
    try:
        import stable_baselines3 as sb3
    except ImportError as exc:
        raise ExpertError(
            "loading an SB3 .zip needs stable-baselines3: pip install stable-baselines3"
        ) from exc
    errors = []
    for algo in SB3_ALGOS:
        try:
            model = getattr(sb3, algo).load(str(path), device="cpu")
        except Exception as exc:  # noqa: BLE001 - try the next algorithm class
            errors.append(f"{algo}: {type(exc).__name__}")
            continue
        return PolicyExpert(f"policy:{path}", _sb3_act(model), f"sb3-{algo.lower()}")
    raise ExpertError(f"{path} did not load as any SB3 algorithm ({'; '.join(errors)})")


def _sb3_act(model: Any) -> Callable[[np.ndarray], np.ndarray]:
    def act(observation: np.ndarray) -> np.ndarray:
        return np.asarray(model.predict(observation, deterministic=True)[0])

    return act


def _load_callable(source: str) -> PolicyExpert:
    module_name, _, attr = source.partition(":")
    try:
        function = getattr(importlib.import_module(module_name), attr)
    except (ImportError, AttributeError) as exc:
        raise ExpertError(f"cannot import {source}: {exc}") from exc
    if not callable(function):
        raise ExpertError(f"{source} is not callable")
    return PolicyExpert(f"policy:{source}", function, "callable")
