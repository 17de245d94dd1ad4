# Unity package (unity_package/): the Linux plugin copied into the package, its C# compiled with Mono
# and tested against the real native library, the benchmark, and the Windows cross-build.
#   unity-plugin          libswimkit for Linux x64 into Plugins/, the default controller into Resources/
#   unity-test            (part of make test) Mono from Debian if missing; Native + Core + the package's
#                         tests + the harness compiled with mcs and run with mono; the Components, Editor
#                         and Samples code compiled against tests/unity/standin (a compile check only)
#   bench-unity           JSON lines: P/Invoke cost, 1,000-swimmer school from C# vs swk_bench
#   unity-plugin-windows  mingw-w64 cross-build of swimkit.dll against the ONNX Runtime package's DLL,
#                         export check, and a C smoke test under Wine (not part of make test)
UNITY_PKG      := unity_package
UNITY_BUILD    := build/unity
UNITY_PLUGIN   := $(UNITY_PKG)/Plugins/Linux/x86_64/libswimkit.so
UNITY_CTRL_DIR := $(UNITY_PKG)/Runtime/Resources/Swimkit/Controllers
UNITY_TGZ      := third_party/com.github.asus4.onnxruntime-0.4.9.tgz
# ONNX Runtime exactly as the ONNX Runtime package for Unity ships it (its Plugins/Linux/x64 folder).
UNITY_ORT      := $(UNITY_BUILD)/onnxruntime-unity/package/Plugins/Linux/x64/libonnxruntime.so
# The controller: the first shipped learned one when there is one, the reference controller otherwise.
UNITY_MODEL    ?= $(or $(firstword $(wildcard $(CURDIR)/models/*/direct_distillation.onnx)),$(RUNTIME_MODELS)/dd.onnx)
UNITY_GAIT     := $(firstword $(wildcard $(CURDIR)/models/*/gait_policy.onnx))
UNITY_CS_NATIVE := $(wildcard $(UNITY_PKG)/Runtime/Native/*.cs)
UNITY_CS_CORE   := $(wildcard $(UNITY_PKG)/Runtime/Core/*.cs)
UNITY_CS_TESTS  := $(wildcard $(UNITY_PKG)/Tests/Runtime/*.cs)
UNITY_CS_UNITY  := $(wildcard $(UNITY_PKG)/Runtime/Components/*.cs $(UNITY_PKG)/Editor/*.cs $(UNITY_PKG)/Samples~/*/*.cs)
UNITY_HARNESS   := $(wildcard tests/unity/harness/*.cs)
MCS := mcs -langversion:7.2 -nologo -warnaserror+ -nowarn:1591

.PHONY: unity-mono unity-plugin unity-test bench-unity unity-plugin-windows
TEST_PREREQS += unity-test

unity-mono:
	@command -v mcs > /dev/null && command -v mono > /dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mono-mcs > /dev/null)

# The installed libswimkit (RUNPATH $ORIGIN), without ONNX Runtime beside it: the project gets ONNX
# Runtime from the ONNX Runtime package.
unity-plugin: runtime-build runtime-models
	cmake --install $(RUNTIME_BUILD) --prefix $(UNITY_BUILD)/install > /dev/null
	mkdir -p $(dir $(UNITY_PLUGIN)) $(UNITY_CTRL_DIR)
	cp $(UNITY_BUILD)/install/lib/libswimkit.so.0.1.0 $(UNITY_PLUGIN)
	cp $(UNITY_MODEL) $(UNITY_CTRL_DIR)/default.onnx.bytes
	cp $(basename $(UNITY_MODEL)).domain $(UNITY_CTRL_DIR)/default.domain.bytes

$(UNITY_ORT): $(UNITY_TGZ)
	mkdir -p $(UNITY_BUILD)/onnxruntime-unity
	tar -xzf $(UNITY_TGZ) -C $(UNITY_BUILD)/onnxruntime-unity package/Plugins/Linux/x64/libonnxruntime.so
	touch $@
$(UNITY_TGZ): runtime-ort

$(UNITY_BUILD)/Swimkit.Native.dll: $(UNITY_CS_NATIVE) | unity-mono
	mkdir -p $(UNITY_BUILD)
	$(MCS) -target:library -out:$@ $(UNITY_CS_NATIVE)
$(UNITY_BUILD)/Swimkit.Core.dll: $(UNITY_CS_CORE) $(UNITY_BUILD)/Swimkit.Native.dll
	$(MCS) -target:library -out:$@ -r:$(UNITY_BUILD)/Swimkit.Native.dll $(UNITY_CS_CORE)
# The harness holds the NUnit stand-in, the runner, its own fixtures and the package's tests.
$(UNITY_BUILD)/harness.exe: $(UNITY_HARNESS) $(UNITY_CS_TESTS) $(UNITY_BUILD)/Swimkit.Core.dll
	$(MCS) -target:exe -out:$@ -r:$(UNITY_BUILD)/Swimkit.Native.dll -r:$(UNITY_BUILD)/Swimkit.Core.dll \
	  -r:System.Core.dll $(UNITY_HARNESS) $(UNITY_CS_TESTS)
# Compile check only: Components, Editor and Samples against tests/unity/standin (UnityEngine and
# UnityEditor declarations with no behaviour). It proves the code compiles and that Native and Core
# need no UnityEngine; it does not run anything.
$(UNITY_BUILD)/compile-check.stamp: $(UNITY_CS_UNITY) $(wildcard tests/unity/standin/*.cs) $(UNITY_BUILD)/Swimkit.Core.dll
	$(MCS) -target:library -out:$(UNITY_BUILD)/UnityStandIn.dll $(wildcard tests/unity/standin/*.cs)
	$(MCS) -target:library -out:$(UNITY_BUILD)/Swimkit.UnityLayers.CompileCheck.dll -r:$(UNITY_BUILD)/UnityStandIn.dll \
	  -r:$(UNITY_BUILD)/Swimkit.Native.dll -r:$(UNITY_BUILD)/Swimkit.Core.dll $(UNITY_CS_UNITY)
	touch $@

# Swimkit.Native.dll.config maps the two native libraries to their files, as Unity loads plugins by path.
unity-test: unity-plugin $(UNITY_ORT) $(UNITY_BUILD)/harness.exe $(UNITY_BUILD)/compile-check.stamp
	@printf '<configuration>\n  <dllmap dll="swimkit" target="%s"/>\n  <dllmap dll="onnxruntime" target="%s"/>\n</configuration>\n' \
	  "$(CURDIR)/$(UNITY_PLUGIN)" "$(CURDIR)/$(UNITY_ORT)" > $(UNITY_BUILD)/Swimkit.Native.dll.config
	cd $(UNITY_BUILD) && env -u LD_LIBRARY_PATH SWIMKIT_TEST_MODEL=$(UNITY_MODEL) SWIMKIT_TEST_GAIT_POLICY=$(UNITY_GAIT) \
	  SWIMKIT_HEADER=$(CURDIR)/$(RUNTIME_SRC)/include/swimkit/swimkit.h SWIMKIT_UNITY_ORT=$(CURDIR)/$(UNITY_ORT) \
	  mono --debug harness.exe

bench-unity: unity-test
	cd $(UNITY_BUILD) && env -u LD_LIBRARY_PATH mono harness.exe --bench $(UNITY_MODEL) $(CURDIR)/$(RUNTIME_BUILD)/swk_bench 1000 3
