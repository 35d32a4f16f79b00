"""Uploading a LeRobot dataset to the Hugging Face Hub, tagged ``v3.0`` as lerobot expects."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from gri_data.dataset import detect_format
from gri_data.errors import DatasetError

CODEBASE_TAG = "v3.0"


@dataclass
class PushPlan:
    """What an upload would send."""

    repo_id: str
    files: list[tuple[str, int]]
    tag: str = CODEBASE_TAG

    @property
    def total_bytes(self) -> int:
        """Bytes to upload."""
        return sum(size for _, size in self.files)


def plan_push(root: str | Path, repo_id: str) -> PushPlan:
    """List the files an upload of ``root`` would send.

    Raises:
        DatasetError: if ``root`` is not a LeRobot dataset or the repo id is malformed.
    """
    root = Path(root)
    if detect_format(root) != "lerobot":
        raise DatasetError(f"{root} is not a LeRobot dataset; convert it with convert-demos --to lerobot")
    if repo_id.count("/") != 1 or not all(repo_id.split("/")):
        raise DatasetError(f"repo id '{repo_id}' must look like USER/NAME")
    files = []
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        relative = path.relative_to(root).as_posix()
        # lerobot's temporary frame folder and our hidden staging files stay local
        if relative.startswith("images/") or any(part.startswith(".") for part in Path(relative).parts):
            continue
        files.append((relative, path.stat().st_size))
    return PushPlan(repo_id, files)


def push(root: str | Path, plan: PushPlan, private: bool = False) -> str:
    """Upload ``root`` as ``plan`` says and tag it ``v3.0``; returns the repo URL.

    The token comes from huggingface_hub's own login or environment and is never printed.
    """
    from huggingface_hub import HfApi

    api = HfApi()
    api.create_repo(plan.repo_id, repo_type="dataset", private=private, exist_ok=True)
    api.upload_folder(
        repo_id=plan.repo_id,
        repo_type="dataset",
        folder_path=str(root),
        allow_patterns=[name for name, _ in plan.files],
    )
    api.create_tag(plan.repo_id, tag=plan.tag, repo_type="dataset", exist_ok=True)
    return f"https://huggingface.co/datasets/{plan.repo_id}"
