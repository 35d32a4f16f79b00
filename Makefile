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
	@touch $(STAMP)

setup: $(STAMP)

demo: setup
	$(PY) -m gri_data.demo

lint: setup
	$(PY) -m ruff check .

typecheck: setup
	$(PY) -m mypy

unit: setup
	$(PY) -m pytest -m "not slow" -q

test: lint typecheck unit
