# Gait policy learning (thesis §3.1): PPO + curriculum. Owner: gait. See docs/gait.md.
PY ?= .venv/bin/python
GAIT := $(PY) -m swimkit.cli
# The studies (curriculum experiment, SB3 comparison) live in studies/gait/ and import the package.
STUDY := $(PY) studies/gait
GAIT_SWIMMERS := five_link four_link goldfish alien four_legged
# Budgets sized for the 2-core machine with the simplified hydrodynamics; override on the command line.
GAIT_STEPS ?= 1507328
EXP_STEPS  ?= 1007616
EXP_SEEDS  ?= 3
EXP_JOBS   ?= 2
# A Ray address ("local" or a cluster head's HOST:PORT) trains the arms as Ray tasks instead of
# EXP_JOBS processes, e.g. EXP_RAY=10.0.0.5:6379 (docs/gait.md, "On a Ray cluster")
EXP_RAY    ?=
# AidConfig options for both arms (the plain arm has no curriculum, so there only e.g. goal_spread
# matters); e.g. EXP_AID="--aid aid_clip=true --aid goal_spread=0" EXP_OUT=runs/experiment_ahead (docs/gait.md)
EXP_AID    ?= --aid aid_clip=true
EXP_OUT    ?= runs/experiment_curriculum
# The hydrodynamics both arms train in, e.g. EXP_HYDRO="--hydro cfd --grid 40" (docs/gait.md)
EXP_HYDRO  ?= --hydro simplified
# budget-limited runs use 3x the thesis learning rate (our budgets are far below its 5 M steps)
GAIT_LR    ?= 3e-4
# What makes a gait emerge within these budgets (docs/gait.md, "Beyond the thesis"): a gait clock in the
# observation and a low-pass on the actuator control. Set GAIT_RECIPE= for the thesis' exact setup.
GAIT_RECIPE ?= --clock-hz 1.0 --action-smoothing 0.2
# PPO minibatches of 256 instead of the thesis' 64 (a quarter of the gradient steps per batch): as fast to a
# speed per env step from scratch (3 seeds), 1.4-2.4x faster in wall time, level returns from scratch in the
# 40² fluid (evaluation speed 6 % lower), and a fluid stage that scored as high
# (docs/results/2026-12-15-minibatch-256.md). The curriculum experiment and the SB3 comparison keep 64,
# as their results were measured. Set GAIT_PPO= for the thesis' value.
GAIT_PPO ?= --set minibatch_size=256
COMPARE_STEPS ?= 327680
COMPARE_SEEDS ?= 0 1 2
BENCH_SPEED ?= 0.05
BENCH_MAX_WALL ?= 900

# In the fluid (docs/gait.md, "In the fluid"): each swimmer's simplified-hydrodynamics policy
# (models/<swimmer>/gait_policy_simplified.pt) fine-tuned in the 80² grid fluid, with a desired-speed input
# over the swimmer's speed range (m/s). `make gait-fluid-<swimmer>` resumes where a run stopped.
# A second stage continues a finished run in a new folder, e.g. with rest starts (docs/gait_fluid.md):
#   make gait-fluid-four_link FLUID_RUN=four_link_rest FLUID_INIT=runs/gait_fluid/four_link \
#     FLUID_EXTRA="--aid rest_start_prob=0.25" FLUID_STEPS=524288
# and FLUID_INIT= (empty) trains from scratch.
FLUID_GRID  ?= 80
FLUID_STEPS ?= 1048576
FLUID_LR    ?= 1e-4
FLUID_RUN   ?= $*
FLUID_INIT  ?= models/$*/gait_policy_simplified.pt
FLUID_EXTRA ?= $(FLUID_EXTRA_$*)
# alien's and four_legged's first stage (their limbs were redrawn on 2026-12-15, and they start again from
# simplified policies of the new bodies): rest starts, a quarter of the goals behind, no exploration term.
FLUID_EXTRA_alien       := --w-exploration 0 --aid rest_start_prob=0.25 --aid behind_goal_prob=0.25
# four_legged's body was redrawn again on 2026-12-19 (a spine and a tail): no simplified policy of it exists,
# so its route is one more stage from the shipped policy, on the settings that policy records (speed range
# 0.03-0.10 m/s among them): FLUID_CONFIG_<swimmer> replaces the flags below.
FLUID_CONFIG_four_legged := models/four_legged/gait_policy.pt
FLUID_SPEEDS_five_link   := --speed-range 0.1 0.5
FLUID_SPEEDS_four_link   := --speed-range 0.1 0.5
FLUID_SPEEDS_goldfish    := --speed-range 0.1 0.45
FLUID_SPEEDS_alien       := --speed-range 0.03 0.15

.PHONY: gait-fluid-all bench-train experiment-curriculum compare-sb3 compare-sb3-summary train-gait-all test-gait

## bench-train: JSON lines: env steps/s and five_link's wall time to a fixed speed (simplified
## hydrodynamics), then training throughput in the 80² fluid as a ratio of bench-sim's batch rate
bench-train: setup
	$(GAIT) gait-bench --swimmer five_link --hydro simplified --speed $(BENCH_SPEED) --max-wall $(BENCH_MAX_WALL) \
	  --set learning_rate=$(GAIT_LR) $(GAIT_PPO) --no-curriculum $(GAIT_RECIPE) --out runs/bench
	$(GAIT) gait-bench --swimmer five_link --hydro cfd --grid 80 --max-wall 0 --steps 32768 \
	  --set learning_rate=$(GAIT_LR) $(GAIT_PPO) --no-curriculum $(GAIT_RECIPE) $(FLUID_SPEEDS_five_link) --out runs/bench_cfd

## experiment-curriculum: thesis Fig 4.4 / Table 4.1 (curriculum vs plain PPO, >= 3 seeds)
experiment-curriculum: setup
	$(STUDY)/experiment.py --swimmers four_link four_legged --seeds $(EXP_SEEDS) --steps $(EXP_STEPS) \
	  $(EXP_HYDRO) $(if $(EXP_RAY),--ray $(EXP_RAY),--jobs $(EXP_JOBS)) --set learning_rate=$(GAIT_LR) $(EXP_AID) $(GAIT_RECIPE) \
	  --out $(EXP_OUT)

## compare-sb3: our PPO vs stable-baselines3 PPO on the swimmer env, same budget and hyperparameters (one JSON line per seed)
compare-sb3: setup
	for seed in $(COMPARE_SEEDS); do \
	  $(STUDY)/compare.py --swimmer five_link --hydro simplified --steps $(COMPARE_STEPS) --seed $$seed --sim-threads 1 \
	    --set learning_rate=$(GAIT_LR) $(GAIT_RECIPE) --out runs/compare_sb3 || exit 1; \
	done

## compare-sb3-summary: paired statistics and the non-inferiority verdict over every seed compare-sb3 has run
compare-sb3-summary: setup
	$(STUDY)/compare_stats.py runs/compare_sb3/results.jsonl

## train-gait-all: gait policies for every swimmer into models/<swimmer>/
train-gait-all: setup
	for s in $(GAIT_SWIMMERS); do \
	  $(GAIT) gait-publish --swimmer $$s --steps $(GAIT_STEPS) --hydro simplified \
	    --set learning_rate=$(GAIT_LR) $(GAIT_PPO) --no-curriculum $(GAIT_RECIPE) || exit 1; \
	done

test-gait: setup
	$(PY) -m pytest tests/gait

## gait-fluid-<swimmer>: train (or resume) runs/gait_fluid/<swimmer> in the fluid, evaluate it and the shipped
## policy (gait-eval --full), and publish it to models/<swimmer>/ only if it scores higher
gait-fluid-%: setup
	$(GAIT) train-gait $(if $(FLUID_CONFIG_$*),--config $(FLUID_CONFIG_$*) --init-from $(FLUID_CONFIG_$*), \
	  --swimmer $* --hydro cfd --grid $(FLUID_GRID) --seed 0 $(GAIT_RECIPE) $(FLUID_SPEEDS_$*) \
	  $(if $(FLUID_INIT),--init-from $(FLUID_INIT)) --no-curriculum $(FLUID_EXTRA) --set learning_rate=$(FLUID_LR) $(GAIT_PPO)) \
	  --steps $(FLUID_STEPS) --no-video --resume --out runs/gait_fluid/$(FLUID_RUN)
	$(GAIT) gait-publish --from-run runs/gait_fluid/$(FLUID_RUN) --if-better --eval-grid $(FLUID_GRID)

## gait-fluid-all: every swimmer in turn
gait-fluid-all: $(addprefix gait-fluid-,$(GAIT_SWIMMERS))
