# Distillation (thesis §3.2.2): direct-distillation controllers from the motion datasets. See
# docs/distillation.md. `make distil-<swimmer>` is the whole chain for one swimmer, each step resuming:
# dataset -> training (runs/dd/<swimmer>) -> export + evaluation + card into models/<swimmer>/.
PY ?= .venv/bin/python
DISTIL_SWIMMERS := five_link four_link goldfish alien four_legged
DISTIL_ARGS ?=

.PHONY: distil-all $(addprefix distil-,$(DISTIL_SWIMMERS))

$(addprefix distil-,$(DISTIL_SWIMMERS)): distil-%: dataset-%
	$(PY) -m swimkit.cli distil-dd --dataset datasets/$* --out runs/dd/$* --resume --restart-stale $(DISTIL_ARGS)
	$(PY) -m swimkit.cli publish-dd runs/dd/$* --models models

## distil-all: retrain every shipped swimmer's controller (run it again whenever a gait policy changes)
distil-all: $(addprefix distil-,$(DISTIL_SWIMMERS))
