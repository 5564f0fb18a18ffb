# The README's two commands: `make demo` (main job on built-in defaults) and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: install ros demo demo-symbolic test test-fast bench docs docs-examples clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[test,cluster,video,env,gui,record,lerobot,docs,mapping]'
	touch $(STAMP)

install: $(STAMP) ros

# ROS 1 for --ros and its tests: Debian's packages installed when missing (as root, as CI runs),
# linked into the venv, control_msgs generated with genpy (breakfast_cli/ros_msgs/build.py).
# Without root or apt-get it says what to install, and the ROS tests skip.
ros: $(STAMP)
	$(BIN)/python -m breakfast_cli.ros_msgs.build --apt

# Experiment 1: the (realistic) robot lays 15 breakfasts in the simulated household (a few minutes).
# BREAKFAST_HOME= : the demo runs on built-in defaults, never on a store the shell names.
demo: $(STAMP)
	BREAKFAST_HOME= $(BIN)/breakfast simulate-days --sim --days 15 --stm-every 5 --stm-days 5 --preset paper-7 --seeds 0..0

# The same protocol without physics (a second).
demo-symbolic: $(STAMP)
	BREAKFAST_HOME= $(BIN)/breakfast simulate-days --days 15 --stm-every 5 --stm-days 5 --preset paper-7 --seed 0

# The suite on every core (pytest-xdist; an idle worker takes tests queued for a busy one, so one long
# test file does not hold the rest back).  PYTEST_WORKERS=0 runs it in this one process.
PYTEST_WORKERS ?= auto
test: $(STAMP) ros
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) --dist worksteal

# Everything but the long simulations (the tests marked slow): a couple of minutes.
test-fast: $(STAMP)
	$(BIN)/python -m pytest -n $(PYTEST_WORKERS) --dist worksteal -m "not slow"

# The user guides as a site in site/ (mkdocs; --strict: a broken link or anchor fails).
docs: $(STAMP)
	$(BIN)/mkdocs build --strict

# Run every example in README.md and docs/ again and write its real output in place (cogapp);
# the tests fail while a shown output differs from what the command prints.
docs-examples: $(STAMP)
	$(BIN)/cog -r -I scripts README.md docs/*.md

bench: $(STAMP)
	for f in bench/bench_*.py; do $(BIN)/python $$f || exit 1; done

clean:
	rm -rf $(VENV) .pytest_cache site
