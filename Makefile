# bikecore: `make demo` runs the main job, `make test` the tests.
# Each target sets up the virtual environment it needs.

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PYTHONHASHSEED := 0

.PHONY: demo test derive bench-derive bench-analysis bench-design bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(PY) -m bikecore demo

test: $(STAMP)
	$(PY) -m pytest

derive: $(STAMP)
	$(PY) derive/generate.py generated

bench-derive: $(STAMP)
	$(PY) -m bikecore.benchmarks.derive

bench-analysis: $(STAMP)
	$(PY) -m pip install --quiet bicycleparameters
	$(PY) -m bikecore.benchmarks.analysis

bench-design: $(STAMP)
	$(PY) -m bikecore.benchmarks.design

bench: bench-analysis bench-design

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
