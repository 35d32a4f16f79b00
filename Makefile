# Set-up and entry points. `make demo` and `make test` work on a fresh machine with Python 3.12.
PYTHON ?= $(shell command -v python3.12 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: setup demo test lint typecheck unit

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e '.[dev]'
	@bash scripts/system-deps.sh
	@if command -v npm >/dev/null 2>&1; then npm install --silent --prefix tests/interop || echo "npm install failed: the Foxglove-reader test will fail"; fi
	@touch $(STAMP)

setup: $(STAMP)

# The main job on a sensible default: 10 IDM-autopilot episodes on highway-fast-v0, 27x4 grid.
demo: setup
	$(VENV)/bin/record-demos --env highway-fast-v0 --expert idm --episodes 10 \
		--format lerobot --out demos/highway-fast-idm --overwrite
	$(VENV)/bin/python -c "from gri_data import open_dataset; r = open_dataset('demos/highway-fast-idm'); print(f'demos/highway-fast-idm: {len(r)} episodes, {r.num_frames} frames ({r.format})')"

lint: setup
	$(PY) -m ruff check .

typecheck: setup
	$(PY) -m mypy

unit: setup
	$(PY) -m pytest -m "not slow" -q

test: lint typecheck unit
