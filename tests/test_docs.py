"""Every command in README.md, BENCHMARKS.md and docs/ is run or parsed, so none can go stale.

* A fenced block preceded by ``<!-- docs-check: run -->`` is executed, in document order, in one
  scratch directory per file (bash blocks with the venv's entry points on PATH; python blocks with
  this interpreter). Every python block must be marked so.
* Every other ``bash`` block is parsed line by line: our four entry points parse their arguments
  with their own click parser (unknown options and bad values fail); ``make`` targets must exist;
  benchmark scripts and lerobot's viewer must know every option used. Any other command fails the
  test, so a new kind of command gets a check before it ships.
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import pytest
import typer

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", ROOT / "BENCHMARKS.md", *sorted((ROOT / "docs").glob("*.md"))]
BIN = Path(sys.executable).parent
FENCE = re.compile(r"(?P<mark><!-- docs-check: run -->\n)?```(?P<lang>\w*)\n(?P<code>.*?)```", re.S)


@dataclass
class Block:
    path: Path
    lang: str
    code: str
    run: bool
    line: int


def blocks(path: Path) -> list[Block]:
    text = path.read_text()
    return [
        Block(path, m["lang"], m["code"], bool(m["mark"]), text.count("\n", 0, m.start()) + 1)
        for m in FENCE.finditer(text)
    ]


def commands(code: str) -> list[list[str]]:
    """Shell commands of a block: continuations joined, comments and env assignments dropped."""
    out = []
    for line in code.replace("\\\n", " ").splitlines():
        words = shlex.split(line, comments=True)
        while words and re.fullmatch(r"[A-Z_][A-Z0-9_]*=.*", words[0]):
            words = words[1:]
        if words:
            out.append(words)
    return out


def _apps() -> dict[str, typer.Typer]:
    from converters.cli import convert_app, inspect_app
    from recorders.cli import app as record_app
    from trainers.cli import app as train_app

    return {
        "record-demos": record_app,
        "convert-demos": convert_app,
        "inspect-demos": inspect_app,
        "train-from-dataset": train_app,
    }


@cache
def _help(*cmd: str) -> str:
    return subprocess.run([*cmd, "--help"], capture_output=True, text=True, check=True).stdout


def check_command(words: list[str]) -> None:
    """Raise AssertionError if ``words`` would not be accepted as written."""
    name, args = words[0], words[1:]
    apps = _apps()
    if name in apps:
        command = typer.main.get_command(apps[name])
        command.make_context(name, list(args))  # parses and converts every option; raises on error
        return
    if name == "make":
        makefile = (ROOT / "Makefile").read_text()
        for target in args:
            assert re.search(rf"^{re.escape(target)}:", makefile, re.M), f"no make target {target}"
        return
    flags = [a.split("=")[0] for a in args if a.startswith("--")]
    if name.endswith("python") and args and args[0].startswith("benchmarks/"):
        text = _help(sys.executable, str(ROOT / args[0]))
    elif name == "lerobot-dataset-viz":
        text = _help(str(BIN / name))
    else:
        raise AssertionError(f"the docs check does not know how to check {name!r}; teach tests/test_docs.py")
    missing = [f for f in flags if f not in text]
    assert not missing, f"{' '.join(words)}: unknown options {missing}"


PARSED = [
    pytest.param(b, id=f"{b.path.name}:{b.line}")
    for path in DOCS
    for b in blocks(path)
    if b.lang == "bash" and not b.run
]


@pytest.mark.parametrize("block", PARSED)
def test_documented_commands_parse(block: Block) -> None:
    for words in commands(block.code):
        try:
            check_command(words)
        except Exception as exc:  # click raises UsageError/BadParameter
            raise AssertionError(f"{block.path.name} line {block.line}: {' '.join(words)}: {exc}") from exc


def test_every_python_block_is_run() -> None:
    unmarked = [
        f"{b.path.name}:{b.line}" for p in DOCS for b in blocks(p) if b.lang == "python" and not b.run
    ]
    assert not unmarked, f"python blocks not marked <!-- docs-check: run -->: {unmarked}"


RUN = [pytest.param(p, id=p.name) for p in DOCS if any(b.run for b in blocks(p))]


@pytest.mark.parametrize("path", RUN)
def test_documented_walkthroughs_run(path: Path, tmp_path: Path) -> None:
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}", "HF_HUB_OFFLINE": "1"}
    for block in (b for b in blocks(path) if b.run):
        where = f"{path.name} line {block.line}"
        if block.lang == "bash":
            lines = [ln for ln in block.code.splitlines() if not ln.startswith(". .venv/bin/activate")]
            cmd = ["bash", "-euo", "pipefail", "-c", "\n".join(lines)]
        elif block.lang == "python":
            cmd = [sys.executable, "-c", block.code]
        else:
            raise AssertionError(f"{where}: cannot run a {block.lang!r} block")
        done = subprocess.run(cmd, cwd=tmp_path, env=env, capture_output=True, text=True, check=False)
        assert done.returncode == 0, f"{where} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
