# Simulator (training/simulate_cpp, swimkit.simulate): validation table and throughput, both as JSON,
# at the default (validated) settings. See docs/simulation.md.
PY  ?= .venv/bin/python

.PHONY: validate-sim bench-sim

## validate-sim: cavity vs Ghia et al., energy, heading isotropy, self-propulsion (figures in $(OUT)/validation)
validate-sim: setup
	$(PY) -m swimkit.cli validate-sim --out $(OUT)/validation

## bench-sim: control steps/s per grid size, threads and solver iterations, one JSON line each
bench-sim: setup
	$(PY) -m swimkit.cli bench-sim
