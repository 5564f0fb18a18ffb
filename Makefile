# The README's two commands: `make demo` (main job on built-in defaults) and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install demo demo-symbolic test test-fast bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,cluster,video,env,gui,record]'
	touch $(STAMP)

install: $(STAMP)

# Experiment 1: the (realistic) robot lays 15 breakfasts in the simulated household (a few minutes).
demo: $(STAMP)
	$(BIN)/breakfast simulate-days --sim --days 15 --stm-every 5 --stm-days 5 --preset paper-7 --seeds 0..0

# The same protocol without physics (a second).
demo-symbolic: $(STAMP)
	$(BIN)/breakfast simulate-days --days 15 --stm-every 5 --stm-days 5 --preset paper-7 --seed 0

# The suite on every core (pytest-xdist; an idle worker takes tests queued for a busy one, so one long
# test file does not hold the rest back).  PYTEST_WORKERS=0 runs it in this one process.
PYTEST_WORKERS ?= auto
test: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) --dist worksteal

# Everything but the long simulations (the tests marked slow): a couple of minutes.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) --dist worksteal -m "not slow"

bench: $(STAMP)
	for f in bench/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache
