# Two entry points: `make report` and `make test`. Both create .venv first.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: report test lint bench emit clean

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,distributed]'
	touch $(STAMP)

report: $(STAMP)
	$(PY) -m suspension_ctrl.report --output report

test: $(STAMP)
	$(PY) -m ruff check .
	$(PY) -m pytest -q -n 2

lint: $(STAMP)
	$(PY) -m ruff check .

bench: $(STAMP)
	$(PY) benchmarks/bench_sdof_spectrum.py
	$(PY) benchmarks/bench_quarter_car.py
	$(PY) benchmarks/bench_bistate.py
	$(PY) benchmarks/bench_road.py
	$(PY) benchmarks/bench_half_car.py
	$(PY) benchmarks/bench_scale.py
	$(PY) benchmarks/bench_contact.py
	$(PY) benchmarks/bench_random_road.py
	$(PY) benchmarks/bench_control.py

emit: $(STAMP)
	$(PY) -m symbolic.emit

clean:
	rm -rf $(VENV) report .pytest_cache
