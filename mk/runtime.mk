# Real-time runtime (runtime_cpp/): ONNX Runtime root, Release + ASan/UBSan builds, tests, benchmarks,
# soak and fuzzing. runtime_cpp is its own CMake project; the top-level CMakeLists.txt does not build it.
RUNTIME_SRC    := runtime_cpp
RUNTIME_BUILD  := build/runtime
RUNTIME_ASAN   := build/runtime-asan
RUNTIME_FUZZ   := build/runtime-fuzz
RUNTIME_MODELS := $(CURDIR)/$(RUNTIME_BUILD)/models
ORT_ROOT       := $(CURDIR)/third_party/onnxruntime
RUNTIME_DEPS   := $(wildcard $(RUNTIME_SRC)/src/* $(RUNTIME_SRC)/include/swimkit/* $(RUNTIME_SRC)/tests/* \
                    $(RUNTIME_SRC)/bench/* $(RUNTIME_SRC)/fuzz/* $(RUNTIME_SRC)/CMakeLists.txt)
FUZZ_CONTRACT_SECONDS ?= 180
FUZZ_LOADER_SECONDS   ?= 450
FUZZ_API_SECONDS      ?= 300
SOAK_SWIMMERS  ?= 1000
SOAK_STEPS     ?= 1000

.PHONY: runtime-ort runtime-build runtime-asan runtime-models runtime-test bench-runtime soak-runtime fuzz-runtime
TEST_PREREQS += runtime-test

# Headers from the npm package, library from the onnxruntime==1.29.0 wheel in .venv: one ORT version.
runtime-ort: $(ORT_ROOT)/.assembled-1.29.0
$(ORT_ROOT)/.assembled-1.29.0: | setup
	bash $(RUNTIME_SRC)/tools/assemble_onnxruntime.sh

runtime-models: $(RUNTIME_MODELS)/.written
$(RUNTIME_MODELS)/.written: $(RUNTIME_SRC)/tools/write_models.py $(wildcard training/swimkit/export/*.py) | setup
	PYTHONPATH=$(CURDIR)/training $(PY) $(RUNTIME_SRC)/tools/write_models.py $(RUNTIME_MODELS)
	touch $@

runtime-build: runtime-ort
	cmake -S $(RUNTIME_SRC) -B $(RUNTIME_BUILD) -DCMAKE_BUILD_TYPE=Release -DONNXRUNTIME_ROOT=$(ORT_ROOT) \
	  -DSWK_MODELS_DIR=$(RUNTIME_MODELS) > /dev/null
	cmake --build $(RUNTIME_BUILD) -j2

runtime-asan: runtime-ort
	cmake -S $(RUNTIME_SRC) -B $(RUNTIME_ASAN) -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSWK_SANITIZE=ON \
	  -DSWK_BUILD_TOOLS=OFF -DONNXRUNTIME_ROOT=$(ORT_ROOT) -DSWK_MODELS_DIR=$(RUNTIME_MODELS) > /dev/null
	cmake --build $(RUNTIME_ASAN) -j2

# ctest for both builds; the Python tests in tests/runtime/ then use build/runtime's library.
runtime-test: runtime-build runtime-asan runtime-models
	cd $(RUNTIME_BUILD) && ctest --output-on-failure
	cd $(RUNTIME_ASAN) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 \
	  LSAN_OPTIONS=suppressions=$(CURDIR)/$(RUNTIME_SRC)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure

bench-runtime: runtime-build runtime-models
	$(RUNTIME_BUILD)/swk_bench $(RUNTIME_MODELS)/mm.onnx
	$(RUNTIME_BUILD)/swk_bench $(RUNTIME_MODELS)/mm_8x128.onnx 1000
	$(RUNTIME_BUILD)/swk_bench $(RUNTIME_MODELS)/mm_4x256.onnx 1000
	$(RUNTIME_BUILD)/swk_bench $(RUNTIME_MODELS)/mm_large.onnx 1 100 1000
	$(foreach m,$(wildcard models/*/direct_distillation.onnx models/*/motion_matching.onnx),$(RUNTIME_BUILD)/swk_bench $(m) 1000 &&) true
	$(RUNTIME_BUILD)/swk_bench models/five_link/motion_matching.onnx --lod 10000
	PYTHONPATH=$(CURDIR)/training $(PY) studies/runtime/projection_study.py $(RUNTIME_MODELS)

soak-runtime: runtime-build runtime-models
	$(RUNTIME_BUILD)/swk_soak $(RUNTIME_MODELS)/mm.onnx $(SOAK_SWIMMERS) $(SOAK_STEPS)

# libFuzzer (Debian clang): contract parsers, model loader (through ONNX Runtime), API call sequences.
fuzz-runtime: runtime-ort runtime-models
	command -v clang++ > /dev/null || (apt-get update && apt-get install -y clang)
	CC=clang CXX=clang++ cmake -S $(RUNTIME_SRC) -B $(RUNTIME_FUZZ) -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DSWK_BUILD_FUZZ=ON -DSWK_BUILD_TESTS=OFF -DSWK_BUILD_TOOLS=OFF -DONNXRUNTIME_ROOT=$(ORT_ROOT) \
	  -DSWK_MODELS_DIR=$(RUNTIME_MODELS) > /dev/null
	cmake --build $(RUNTIME_FUZZ) -j2
	bash $(RUNTIME_SRC)/tools/fuzz.sh $(RUNTIME_FUZZ) $(RUNTIME_MODELS) $(FUZZ_CONTRACT_SECONDS) \
	  $(FUZZ_LOADER_SECONDS) $(FUZZ_API_SECONDS)
