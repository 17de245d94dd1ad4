# Distillation (thesis §3.2.2): direct-distillation controllers from the motion datasets. See
# docs/distillation.md. `make distil-<swimmer>` is the whole chain for one swimmer, each step resuming:
# dataset -> training (runs/dd/<swimmer>) -> export + evaluation + card into models/<swimmer>/.
PY ?= .venv/bin/python
DISTIL_SWIMMERS := five_link four_link goldfish alien four_legged
DISTIL_ARGS ?=

# The training seed of a swimmer's shipped DD where seed 0 was not shipped (its card and
# docs/results/2026-12-14-strouhal-floor-and-a-binding-energy-term.md and 2026-12-15-stages-without-the-exploration-term.md
# say why); 0 for the others.
DD_SEED_five_link := 1
# four_link: from its teacher on the clock base 0.3, unweighted, seed 0 overshoots the slow request by 14 % and
# seed 3 by 7 %; with each frame weighted by 1 / its desired speed, by 5.5 % and 2 %; seed 0 weighted turns 90° in
# 2.0 s (docs/results/2026-12-16-a-spine-for-four_legged-and-slow-frames-weighted.md).
DD_SEED_four_link := 0
DD_SPEED_WEIGHT_four_link := 1
# alien: from its teacher on the clock base 0.3, unweighted seed 0 swims 0.069 m/s at the slow request (0.045);
# weighted by 1 / desired speed, seed 1 holds slow / cruise / fast within 9 / 11 / 2 % and answers a 90° turn
# in 1.5 s (docs/results/2026-12-17-a-clock-base-for-alien.md).
DD_SEED_alien := 1
DD_SPEED_WEIGHT_alien := 1

.PHONY: distil-all $(addprefix distil-,$(DISTIL_SWIMMERS))

# publish-dd and publish-mm run the controllers in the runtime library, so it is built first.
$(addprefix distil-,$(DISTIL_SWIMMERS)): distil-%: dataset-% | runtime-build
	$(PY) -m swimkit.cli distil-dd --dataset datasets/$* --out runs/dd/$* --resume --restart-stale \
	  --seed $(or $(DD_SEED_$*),0) --speed-weight $(or $(DD_SPEED_WEIGHT_$*),0) $(DISTIL_ARGS)
	$(PY) -m swimkit.cli publish-dd runs/dd/$* --models models

## distil-all: retrain every shipped swimmer's controller (run it again whenever a gait policy changes)
distil-all: $(addprefix distil-,$(DISTIL_SWIMMERS))

# Motion matching (thesis §3.2.3): docs/motion_matching.md. `make mm-<swimmer>` is the whole chain, each
# step resuming: dataset -> periodic autoencoder (runs/phase/<swimmer>) -> training (runs/mm/<swimmer>)
# -> export + four-column evaluation + card into models/<swimmer>/motion_matching.* (the gait policy's
# direction rows are reused from the swimmer's DD card when it evaluated the same policy).
PHASE_ARGS ?=
MM_ARGS ?=
MM_PUBLISH_ARGS ?=
# The training seed of a swimmer's shipped MM where seed 0 was not shipped; 0 for the others. alien:
# from its teacher with the lighter beat term, seeds 0-2 stay on the designer path but do not reach its
# end in time; seed 3 does, in 179 of the 300 s allowed
# (docs/results/2026-12-16-alien-beat01-published-and-a-velocity-term-per-request.md).
MM_SEED_alien := 0
# four_link: from its teacher trained with goals behind after the mirror loss, seed 0 runs out of time on the path.
MM_SEED_four_link := 1
# The dataset (and phase run) a swimmer's MM learns from where it is not datasets/<swimmer> (MM_DATA_<swimmer>).
mm_data = $(or $(MM_DATA_$*),$*)

.PHONY: mm-all $(addprefix mm-,$(DISTIL_SWIMMERS))

runs/phase/%/model.pt: | dataset-%
	$(PY) -m swimkit.cli train-phase --dataset datasets/$* --out runs/phase/$* --quiet $(PHASE_ARGS)

.SECONDEXPANSION:
$(addprefix mm-,$(DISTIL_SWIMMERS)): mm-%: dataset-$$(mm_data) runs/phase/$$(mm_data)/model.pt | runtime-build
	$(PY) -m swimkit.cli distil-mm --dataset datasets/$(mm_data) --phase runs/phase/$(mm_data) --out runs/mm/$(mm_data) \
	  --resume --seed $(or $(MM_SEED_$*),0) $(MM_ARGS)
	$(PY) -m swimkit.cli publish-mm runs/mm/$(mm_data) --models models \
	  $(if $(wildcard models/$*/direct_distillation.json),--policy-rows models/$*/direct_distillation.json) $(MM_PUBLISH_ARGS)

## mm-all: retrain every shipped swimmer's motion-matching controller
# four_legged ships none: seeds 0-4 of its rigid body's dataset did not reach the designer path's end
# (docs/results/2026-12-15-limbs-across-the-body.md), and seeds 0-6 of its spined, tailed body's (0 and 1 also
# at 9,000 steps) either fall short or stray from the path (docs/results/2026-12-19-four_legged-spined-and-tailed-shipped.md,
# docs/results/2026-12-20-four_legged-two-strokes-rest-starts-and-mm-seeds.md);
# `make mm-four_legged` still trains and publishes one,
# which tests/distil/test_shipped_motion_matching.py then judges.
MM_SWIMMERS := $(filter-out four_legged,$(DISTIL_SWIMMERS))
mm-all: $(addprefix mm-,$(MM_SWIMMERS))
