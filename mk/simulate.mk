# Simulator (training/simulate_cpp, swimkit.simulate): validation table, throughput, stability suite and
# the swimmer-config property check, all as JSON, at the default (validated) settings.
# See docs/simulation.md and docs/swimmer_config.md.
PY  ?= .venv/bin/python

.PHONY: validate-sim bench-sim stability-sim fuzz-configs

## validate-sim: cavity vs Ghia et al., energy, heading isotropy, self-propulsion (figures in $(OUT)/validation)
validate-sim: setup
	$(PY) -m swimkit.cli validate-sim --out $(OUT)/validation

## bench-sim: control steps/s per grid size, threads and solver iterations, one JSON line each
bench-sim: setup
	$(PY) -m swimkit.cli bench-sim

## stability-sim: every shipped swimmer at 40², 80², 160² — its gait policy toward 16 directions for 10 s,
## 24,000 control steps of smooth random actuation, a passive energy check; JSON lines, exit 1 on any failure.
## Rows with replay records of any divergence: $(OUT)/stability/results.jsonl (swimkit stability-replay).
STABILITY_ARGS ?=
stability-sim: setup
	$(PY) -m swimkit.cli stability --out $(OUT)/stability/results.jsonl $(STABILITY_ARGS)

## fuzz-configs: CASES (10000) mutated swimmer configs, each rejected with a named field or simulated safely
CASES ?= 10000
fuzz-configs: setup
	$(PY) -m swimkit.cli fuzz-configs --cases $(CASES) --out $(OUT)/fuzz-configs.jsonl
