"""The checkpoint format, and ``load_policy``: the one documented way other packages run a policy.

A checkpoint is a ``torch.save`` of plain values only (tensors, numbers, strings, lists, dicts), so
it loads with ``torch.load(weights_only=True)`` and never unpickles code. Its keys:

* ``format``: ``"gri-data/checkpoint"``; ``version``: 1;
* ``config``: the run config as JSON text;
* ``policy``: a self-contained acting policy, ``{"kind": "discrete" | "continuous",
  "torchscript": uint8 tensor, "action_grid": JSON text or ""}``.
  A discrete policy maps a (B, D) float32 observation batch to (B, n) action values (the greedy
  action is their argmax); a continuous one maps it to (B, A) actions;
* anything else the trainer needs to resume (networks, optimisers, buffer, RNG states).
"""

from __future__ import annotations

import io
import json
import os
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch

from gri_data.action_grid import ActionGrid
from gri_data.errors import GriDataError

CHECKPOINT_FORMAT = "gri-data/checkpoint"
CHECKPOINT_VERSION = 1


class CheckpointError(GriDataError):
    """A checkpoint is missing, damaged or not in this project's format."""


def save_checkpoint(path: str | Path, state: dict[str, Any]) -> None:
    """Write ``state`` atomically (a temporary file renamed into place)."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    torch.save({"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, **state}, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    """Load a checkpoint with ``weights_only=True``.

    Raises:
        CheckpointError: if the file is missing, does not load, or is in another format.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {path} does not exist; pass a RUN/checkpoint.pt file")
    if is_torchscript(path):
        raise CheckpointError(f"{path} is a TorchScript file, not a gri-data checkpoint")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - torch raises many types for a bad file
        raise CheckpointError(
            f"{path} does not load as a gri-data checkpoint ({type(exc).__name__}); if it is an "
            "SB3 .zip or a full-module torch.save, see record-demos --help on --trust-pickles"
        ) from exc
    if not isinstance(state, dict) or state.get("format") != CHECKPOINT_FORMAT:
        raise CheckpointError(f"{path} is not a gri-data checkpoint (no format '{CHECKPOINT_FORMAT}')")
    return state


def is_torchscript(path: str | Path) -> bool:
    """Whether ``path`` is a TorchScript archive (a zip with a ``code/`` folder)."""
    try:
        with zipfile.ZipFile(path) as archive:
            return any("/code/" in name for name in archive.namelist())
    except (zipfile.BadZipFile, OSError):
        return False


def export_policy(
    module: torch.nn.Module, kind: str, example_obs: torch.Tensor, grid: ActionGrid | None = None
) -> dict[str, Any]:
    """Package an acting network as the checkpoint's ``policy`` entry (TorchScript by tracing).

    Args:
        module: Maps a (B, D) observation batch to action values or actions.
        kind: ``discrete`` or ``continuous``.
        example_obs: A (1, D) float32 example for tracing.
        grid: The action grid of a discrete policy.
    """
    if kind not in ("discrete", "continuous"):
        raise ValueError(f"policy kind '{kind}' is unknown; use discrete or continuous")
    was_training = module.training
    module.eval()
    with torch.no_grad():
        traced = torch.jit.trace(module, example_obs)
    module.train(was_training)
    buffer = io.BytesIO()
    torch.jit.save(traced, buffer)
    return {
        "kind": kind,
        "torchscript": torch.frombuffer(bytearray(buffer.getvalue()), dtype=torch.uint8),
        "action_grid": json.dumps(grid.to_json()) if grid else "",
    }


@dataclass
class LoadedPolicy:
    """A policy ready to act: ``act(obs)`` returns the continuous command."""

    kind: str
    grid: ActionGrid | None
    act: Callable[[np.ndarray], np.ndarray]


def load_policy(path: str | Path) -> LoadedPolicy:
    """Load the acting policy of a checkpoint, safely (no pickles; the policy is TorchScript).

    Raises:
        CheckpointError: if the checkpoint has no usable policy.
    """
    policy = load_checkpoint(path).get("policy")
    if not isinstance(policy, dict) or "torchscript" not in policy:
        raise CheckpointError(f"{path} holds no exported policy")
    module = torch.jit.load(io.BytesIO(policy["torchscript"].numpy().tobytes()), map_location="cpu")
    module.eval()
    grid = ActionGrid.from_json(policy["action_grid"]) if policy.get("action_grid") else None
    kind = str(policy["kind"])
    if kind == "discrete" and grid is None:
        raise CheckpointError(f"{path}: a discrete policy needs its action grid")

    def act(observation: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module(torch.as_tensor(observation, dtype=torch.float32).reshape(1, -1))[0]
        if kind == "discrete":
            assert grid is not None
            return grid.decode(int(out.argmax()))
        return out.numpy().astype(np.float32)

    return LoadedPolicy(kind, grid, act)
