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

# The closed-loop recipe (docs/distillation.md, docs/motion_matching.md), one per kind for every swimmer:
# a game-rate dataset (episodes whose commands change every 0.5-3 s, and school-like steering), its base
# controller as above, then the controller rolled out under a game's commands and fine-tuned on the
# states it visited, labelled from the dataset (DD) or by the teacher in the fluid (MM), then the gate.
# `make cl-dd-<swimmer>` / `make cl-mm-<swimmer>`, each step resuming. The shipped closed-loop
# controllers' cards name these commands (alien's, five_link's, four_link's and goldfish's DD; alien's,
# five_link's and four_link's MM).
MIX_FRAMES ?= 200000
MIX_EPISODES := classic=0.5,game=0.3,school=0.2
# alien's game-rate dataset is the second made for it (the first was of the gait it had before 2026-12-23).
MIX_DATA_alien := alien_mix2
mix_data = $(or $(MIX_DATA_$*),$*_mix)
# The closed-loop stage's seed where seed 0 was not shipped (five_link's MM: seed 0 refused on the designer
# path, docs/results/2026-12-24-mm-beat.md); 0 for the others.
CL_MM_SEED_five_link := 2
# goldfish's MM: seed 1 missed 6 body targets where seed 0 missed 7 (docs/results/2026-12-25-goldfish-mm-seeds.md).
CL_MM_SEED_goldfish := 1
# The base DD's frames weighted by 1 / their desired speed except where the shipped base was not.
CL_BASE_SPEED_WEIGHT_five_link := 0
# The pose-root tie's weight (closed_loop/tie.py, --tie-weight) where the shipped file was trained with it
# (docs/results/2026-12-24-root-from-pose.md, 2026-12-24-limbs-target.md); its run folder ends in _tie<W>.
CL_DD_TIE_goldfish := 1
CL_DD_TIE_four_link := 1
CL_MM_TIE_alien := 1
CL_MM_TIE_four_link := 1
# goldfish's and five_link's MMs also with the command's pace and the joint beat (--pace-weight,
# --beat-weight; docs/results/2026-12-24-mm-beat.md); their run folders end in _tie1_ask1_beat1_s<seed>.
CL_MM_TIE_goldfish := 1
CL_MM_PACE_goldfish := 1
CL_MM_BEAT_goldfish := 1
CL_MM_TIE_five_link := 1
CL_MM_PACE_five_link := 1
CL_MM_BEAT_five_link := 1
CL_DD_TIE_five_link := 1
# five_link's tied seed 0 was run beside seed 2 (refused on speed: docs/results/2026-12-24-tie-on-every-fish.md);
# goldfish's seed 2 of three met every body target (docs/results/2026-12-24-tied-dd-seeds.md)
CL_DD_OUT_five_link := runs/cl/five_link_mix_tie1_s0
CL_DD_SEED_goldfish := 2
CL_DD_OUT_goldfish := runs/cl/goldfish_mix_tie1_s2
cl_dd_out = $(or $(CL_DD_OUT_$*),runs/cl/$(mix_data)$(if $(CL_DD_TIE_$*),_tie$(CL_DD_TIE_$*)))
cl_mm_suffix = _tie$(CL_MM_TIE_$*)$(if $(CL_MM_PACE_$*),_ask$(CL_MM_PACE_$*))$(if $(CL_MM_BEAT_$*),_beat$(CL_MM_BEAT_$*))
cl_mm_out = runs/clmm/$(mix_data)$(if $(CL_MM_TIE_$*),$(cl_mm_suffix)_s$(or $(CL_MM_SEED_$*),0))
CL_DD_ARGS := --iterations 4 --control-weight 4
CL_MM_ARGS := --iterations 5 --teacher-every-s 1.0 --teacher-weight 3 --teacher-slow-every-s 0.25

.PHONY: cl-all $(addprefix mix-dataset-,$(DISTIL_SWIMMERS)) $(addprefix cl-dd-,$(DISTIL_SWIMMERS)) \
	$(addprefix cl-mm-,$(DISTIL_SWIMMERS))

## mix-dataset-<swimmer>: the game-rate dataset of the closed-loop recipe (resumes by shard)
$(addprefix mix-dataset-,$(DISTIL_SWIMMERS)): mix-dataset-%: setup
	$(PY) -m swimkit.cli make-dataset --swimmer $* --frames $(MIX_FRAMES) --out datasets/$(mix_data) \
	  --episode-mix $(MIX_EPISODES) --threads 1 --quiet

## cl-dd-<swimmer>: the closed-loop DD recipe, through the publishing gate
$(addprefix cl-dd-,$(DISTIL_SWIMMERS)): cl-dd-%: mix-dataset-% | runtime-build
	$(PY) -m swimkit.cli distil-dd --dataset datasets/$(mix_data) --out runs/dd/$(mix_data) --resume --restart-stale \
	  --seed $(or $(DD_SEED_$*),0) --speed-weight $(or $(CL_BASE_SPEED_WEIGHT_$*),1) --quiet
	$(PY) -m swimkit.cli closed-loop-dd runs/dd/$(mix_data) --out $(cl_dd_out) --resume $(CL_DD_ARGS) \
	  --seed $(or $(CL_DD_SEED_$*),0)$(if $(CL_DD_TIE_$*), --tie-weight $(CL_DD_TIE_$*)) --quiet
	$(PY) -m swimkit.cli publish-dd $(cl_dd_out) --models models --threads 1

## cl-mm-<swimmer>: the closed-loop MM recipe, through the publishing gate
$(addprefix cl-mm-,$(DISTIL_SWIMMERS)): cl-mm-%: mix-dataset-% | runtime-build
	test -f runs/phase/$(mix_data)/model.pt || \
	  $(PY) -m swimkit.cli train-phase --dataset datasets/$(mix_data) --out runs/phase/$(mix_data) --quiet
	$(PY) -m swimkit.cli distil-mm --dataset datasets/$(mix_data) --phase runs/phase/$(mix_data) \
	  --out runs/mm/$(mix_data) --resume --seed 0 --quiet
	$(PY) -m swimkit.cli closed-loop-mm runs/mm/$(mix_data) --out $(cl_mm_out) --resume $(CL_MM_ARGS) \
	  --seed $(or $(CL_MM_SEED_$*),0)$(if $(CL_MM_TIE_$*), --tie-weight $(CL_MM_TIE_$*)) \
	  $(if $(CL_MM_PACE_$*),--pace-weight $(CL_MM_PACE_$*)) $(if $(CL_MM_BEAT_$*),--beat-weight $(CL_MM_BEAT_$*)) --quiet
	$(PY) -m swimkit.cli publish-mm $(cl_mm_out) --models models --threads 1 \
	  $(if $(wildcard models/$*/direct_distillation.json),--policy-rows models/$*/direct_distillation.json)

## cl-all: both closed-loop recipes for every swimmer (days on two cores)
cl-all: $(addprefix cl-dd-,$(DISTIL_SWIMMERS)) $(addprefix cl-mm-,$(DISTIL_SWIMMERS))
