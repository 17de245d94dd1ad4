# Export (swimkit.export): the controller contract's checker over every shipped model.
# See docs/controller_contract.md. Not part of `make test`: it reports on the files in models/.
PY ?= .venv/bin/python
CHECK_PROFILE ?= barracuda
MODEL_FILES := $(sort $(shell find models -name '*.onnx' 2>/dev/null))

.PHONY: check-models

## check-models: the contract checker on every models/**/*.onnx (CHECK_PROFILE=barracuda|sentis); fails if any file does
check-models: setup
	@status=0; for m in $(MODEL_FILES); do \
	  $(PY) -m swimkit.export.checker "$$m" --profile $(CHECK_PROFILE) || status=1; \
	done; exit $$status
