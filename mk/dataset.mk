# Motion datasets (thesis §3.2.1): each shipped gait policy rolled out in the 80² fluid. See docs/dataset.md.
PY ?= .venv/bin/python
DATASET_SWIMMERS := five_link four_link goldfish alien four_legged
DATASET_FRAMES ?= 300000
DATASET_ARGS   ?=

.PHONY: datasets bench-dataset $(addprefix dataset-,$(DATASET_SWIMMERS))

## dataset-<swimmer>: make (or finish: it resumes by shard) datasets/<swimmer> and its report pictures
$(addprefix dataset-,$(DATASET_SWIMMERS)): dataset-%: setup
	$(PY) -m swimkit.cli make-dataset --swimmer $* --frames $(DATASET_FRAMES) --out datasets/$* $(DATASET_ARGS)
	$(PY) -m swimkit.cli dataset-report datasets/$*

## datasets: every shipped swimmer's dataset
datasets: $(addprefix dataset-,$(DATASET_SWIMMERS))

## bench-dataset: dataset generation at 80² against bench-sim's 2-thread batch, alternating (JSON lines)
bench-dataset: setup
	$(PY) -m swimkit.cli bench-dataset --swimmer five_link --grid 80 --frames 2400 --rounds 2
