# The two set-up commands of the README: `make demo` and `make test`.
# Both create .venv on first use, install compskill with the pinned versions of
# constraints.txt, and then run.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.compskill-installed
DEMO_OUT ?= runs/demo

.PHONY: demo demo-vision demo-pendulum demo-ball-in-cup test test-experiments lint venv clean

venv: $(STAMP)

# examples/ball_in_cup is a task plug-in installed as a user's package would be: compskill
# finds it by its entry point (`compskill demo --task ball_in_cup`).
$(STAMP): pyproject.toml constraints.txt examples/ball_in_cup/pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -c constraints.txt -e ".[dev,ray,formats]" -e examples/ball_in_cup
	touch $(STAMP)

# The nunchaku flip end to end; the README's results table and GIF are regenerated from it.
demo: $(STAMP)
	MPLBACKEND=Agg $(BIN)/compskill demo --out $(DEMO_OUT) --force --readme README.md

# The nunchaku flip on the robot's camera (issue 16): the task nunchaku_vision.
demo-vision: $(STAMP)
	MPLBACKEND=Agg $(BIN)/compskill demo --vision --out runs/demo-vision --force

# The inverted-pendulum swing-up, the earlier main job.
demo-pendulum: $(STAMP)
	MPLBACKEND=Agg $(BIN)/compskill demo --task pendulum --out runs/demo-pendulum --force

# Ball-in-a-cup on DeepMind Control's model, a task added through the plug-in interface only.
demo-ball-in-cup: $(STAMP)
	MPLBACKEND=Agg $(BIN)/compskill demo --task ball_in_cup --out runs/demo-ball-in-cup --force

# The suite on every core (at most 4 workers; the nunchaku tests that share recorded
# demonstrations on one of them): `.venv/bin/python -m pytest` runs it in one process.
test: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -n auto --maxprocesses 4 --dist loadgroup

# The nunchaku studies' quick modes (experiments/README.md), left out of `make test`.
test-experiments: $(STAMP)
	MPLBACKEND=Agg $(BIN)/python -m pytest -m experiments tests/experiments

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks experiments examples
	$(BIN)/ruff format --check src tests benchmarks experiments examples

clean:
	rm -rf $(VENV) build dist src/*.egg-info .pytest_cache .hypothesis
