# Evaluation stage (swimkit.evaluate): every shipped gait policy and controller judged by its body in the
# scenes a game uses (docs/evaluation.md). Cards go beside each file (models/<swimmer>/<stem>_evaluation.json),
# film strips and school animations to $(EVALUATE_OUT)/<swimmer>/<stem>/, the table to docs/results/.
EVALUATE_OUT    ?= $(OUT)/evaluate
EVALUATE_TABLE  ?= docs/results/$(shell date -u +%Y-%m-%d)-evaluate-all.md
EVALUATE_MODELS ?= $(sort $(wildcard models/*/gait_policy.pt)) $(sort $(wildcard models/*/direct_distillation.onnx)) \
                   $(sort $(wildcard models/*/motion_matching.onnx))

.PHONY: evaluate-all
evaluate-all: setup runtime-build
	mkdir -p $(EVALUATE_OUT)
	$(PY) -m swimkit.cli evaluate $(EVALUATE_MODELS) --out $(EVALUATE_OUT) --beside --table $(EVALUATE_TABLE) \
	  | tee $(EVALUATE_OUT)/evaluate-all.jsonl
