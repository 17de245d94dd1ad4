# swimkit — one entry point for set-up, the main job, tests and benchmarks.
# Data flow: simulate -> learn gait -> dataset -> distil -> export -> run (runtime_cpp, unity_package).
# Each stage's targets live in mk/<stage>.mk (simulate, gait, export, runtime; dataset and distil get
# theirs when they have something to run); this file holds set-up, the demo and the whole test suite.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
PIP   := $(VENV)/bin/pip
OUT   ?= out

.PHONY: setup demo test
# Creates .venv and builds the package (C++ core included). Idempotent: re-runs when pyproject.toml changes.
setup: $(VENV)/.setup-done
$(VENV)/.setup-done: pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	# torch is pinned first so nothing later pulls a CUDA build.
	$(PIP) install -q torch==2.13.0
	$(PIP) install -q "scikit-build-core>=0.10" "pybind11>=2.13" pin==4.1.0 cmeel-eigen cmeel-urdfdom-headers
	$(PIP) install -q --no-build-isolation -e ".[learn,dev]"
	touch $@

# Main job on shipped defaults: simulate a shipped swimmer with a built-in gait (picture and video), then
# a school of the shipped learned controller the Unity package leads with, run by the runtime library for
# one loop of its path around obstacles beside a 1,000-member school (a time-lapse GIF), printing the
# schools' quality as JSON lines (crossing bodies, bodies in obstacles, pace, lost members).
demo: setup runtime-build
	$(PY) -m swimkit.cli demo --swimmer five_link --out $(OUT)/demo
	$(PY) -m swimkit.cli render-school --out $(OUT)/demo/school.gif

TEST_PREREQS :=
include $(sort $(wildcard mk/*.mk))

test: setup $(TEST_PREREQS)
	$(PY) -m pytest tests
