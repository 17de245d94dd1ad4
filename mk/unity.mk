# Unity package (unity_package/): the Linux plugin copied into the package, its C# compiled with Mono
# and tested against the real native library, the benchmark, and the Windows cross-build.
#   unity-plugin          libswimkit for Linux x64 into Plugins/ (zig cc for glibc 2.28, libc++ static, stripped,
#                         only the header's functions exported; copied only when its bytes change), the
#                         shipped controllers into Resources/
#                         (five_link_mm, five_link_dd; default.txt names the one whose body evaluation,
#                         models/five_link/*_evaluation.json, misses fewer targets: swimkit evaluate-best)
#   unity-test            (part of make test) Mono from Debian if missing; Native + Core + the package's
#                         tests + the harness compiled with mcs and run with mono; the Components, Editor
#                         and Samples code compiled against tests/unity/standin (a compile check only)
#   bench-unity           JSON lines: P/Invoke cost, 1,000-swimmer school from C# vs swk_bench (both shipped kinds)
#   unity-plugin-windows  mingw-w64 cross-build of swimkit.dll (stripped) against the ONNX Runtime package's
#                         DLL, export check, a C smoke test and the player-layout loading test
#                         (windows_player.sh) under Wine; installs mingw-w64 and wine64 (not part of make test)
UNITY_PKG      := unity_package
UNITY_BUILD    := build/unity
UNITY_PLUGIN   := $(UNITY_PKG)/Plugins/Linux/x86_64/libswimkit.so
UNITY_CTRL_DIR := $(UNITY_PKG)/Runtime/Resources/Swimkit/Controllers
UNITY_TGZ      := third_party/com.github.asus4.onnxruntime-0.4.9.tgz
# ONNX Runtime exactly as the ONNX Runtime package for Unity ships it (its Plugins/Linux/x64 folder).
UNITY_ORT      := $(UNITY_BUILD)/onnxruntime-unity/package/Plugins/Linux/x64/libonnxruntime.so
# The controllers: the shipped five_link ones (else the first shipped ones, else the reference controllers).
UNITY_MODEL    ?= $(or $(wildcard $(CURDIR)/models/five_link/direct_distillation.onnx),$(firstword $(wildcard $(CURDIR)/models/*/direct_distillation.onnx)),$(RUNTIME_MODELS)/dd.onnx)
UNITY_MM_MODEL ?= $(or $(wildcard $(CURDIR)/models/five_link/motion_matching.onnx),$(firstword $(wildcard $(CURDIR)/models/*/motion_matching.onnx)),$(RUNTIME_MODELS)/mm.onnx)
UNITY_GAIT     := $(firstword $(wildcard $(CURDIR)/models/*/gait_policy.onnx))
UNITY_CS_NATIVE := $(wildcard $(UNITY_PKG)/Runtime/Native/*.cs)
UNITY_CS_CORE   := $(wildcard $(UNITY_PKG)/Runtime/Core/*.cs)
UNITY_CS_TESTS  := $(wildcard $(UNITY_PKG)/Tests/Runtime/*.cs)
UNITY_CS_UNITY  := $(wildcard $(UNITY_PKG)/Runtime/Components/*.cs $(UNITY_PKG)/Editor/*.cs $(UNITY_PKG)/Samples~/*/*.cs)
UNITY_HARNESS   := $(wildcard tests/unity/harness/*.cs)
BENCH_UNITY_ROUNDS ?= 5
MCS := mcs -langversion:7.2 -nologo -warnaserror+ -nowarn:1591

.PHONY: unity-mono unity-plugin unity-test bench-unity unity-plugin-windows
TEST_PREREQS += unity-test

unity-mono:
	@command -v mcs > /dev/null && command -v mono > /dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends mono-mcs > /dev/null)

# The Linux plugin: libswimkit (RUNPATH $ORIGIN) without ONNX Runtime beside it, as the project gets
# ONNX Runtime from the ONNX Runtime package. Built with zig cc / zig c++ (PyPI ziglang, installed into
# .venv) for x86_64-linux-gnu.$(UNITY_GLIBC): glibc symbol versions no newer than that, libc++ linked
# statically (no libstdc++ / GLIBCXX needed), stripped, a version script that exports swk_* only, and
# no build id, so the same sources give the same bytes; the committed file is replaced only when its
# bytes change. tests/unity/test_plugins.py checks the result.
UNITY_GLIBC    := 2.28
UNITY_ZIG_VER  := 0.17.0
UNITY_LINUX    := $(UNITY_BUILD)/linux
UNITY_ZIG      := $(VENV)/.ziglang-$(UNITY_ZIG_VER)
$(UNITY_ZIG): | setup
	$(PIP) install -q ziglang==$(UNITY_ZIG_VER)
	touch $@
unity-plugin: runtime-ort runtime-models $(UNITY_ZIG)
	mkdir -p $(UNITY_LINUX)/bin $(dir $(UNITY_PLUGIN)) $(UNITY_CTRL_DIR)
	for t in cc c++; do printf '#!/bin/sh\nexec "%s" -m ziglang %s -target x86_64-linux-gnu.%s "$$@"\n' \
	  "$(CURDIR)/$(PY)" $$t $(UNITY_GLIBC) > $(UNITY_LINUX)/bin/zig-$$t && chmod +x $(UNITY_LINUX)/bin/zig-$$t; done
	printf '{ global: swk_*; local: *; };\n' > $(UNITY_LINUX)/exports.map
	export ZIG_GLOBAL_CACHE_DIR=$(CURDIR)/$(UNITY_LINUX)/zig-cache ZIG_LOCAL_CACHE_DIR=$(CURDIR)/$(UNITY_LINUX)/zig-cache && \
	cmake -S $(RUNTIME_SRC) -B $(UNITY_LINUX)/build -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_C_COMPILER=$(CURDIR)/$(UNITY_LINUX)/bin/zig-cc -DCMAKE_CXX_COMPILER=$(CURDIR)/$(UNITY_LINUX)/bin/zig-c++ \
	  -DCMAKE_BUILD_WITH_INSTALL_RPATH=ON "-DCMAKE_SHARED_LINKER_FLAGS=-s -Wl,-z,nodelete -Wl,--version-script=$(CURDIR)/$(UNITY_LINUX)/exports.map" \
	  -DSWK_BUILD_TESTS=OFF -DSWK_BUILD_TOOLS=OFF -DONNXRUNTIME_ROOT=$(ORT_ROOT) > /dev/null && \
	cmake --build $(UNITY_LINUX)/build -j2
	cmp -s $(UNITY_LINUX)/build/libswimkit.so.0.1.0 $(UNITY_PLUGIN) || cp $(UNITY_LINUX)/build/libswimkit.so.0.1.0 $(UNITY_PLUGIN)
	cp $(UNITY_MM_MODEL) $(UNITY_CTRL_DIR)/five_link_mm.onnx.bytes
	cp $(UNITY_MODEL) $(UNITY_CTRL_DIR)/five_link_dd.onnx.bytes
	# one domain per swimmer when its controllers share it (ShippedControllers.DomainBytes), else one each
	if cmp -s $(basename $(UNITY_MM_MODEL)).domain $(basename $(UNITY_MODEL)).domain; then \
	  rm -f $(UNITY_CTRL_DIR)/five_link_mm.domain.bytes* $(UNITY_CTRL_DIR)/five_link_dd.domain.bytes*; \
	  cp $(basename $(UNITY_MODEL)).domain $(UNITY_CTRL_DIR)/five_link.domain.bytes; \
	else rm -f $(UNITY_CTRL_DIR)/five_link.domain.bytes*; \
	  cp $(basename $(UNITY_MM_MODEL)).domain $(UNITY_CTRL_DIR)/five_link_mm.domain.bytes; \
	  cp $(basename $(UNITY_MODEL)).domain $(UNITY_CTRL_DIR)/five_link_dd.domain.bytes; \
	  echo "the two controllers' domains differ: each ships its own (python tests/unity/package_check.py --write-metas)"; fi
	best=$$($(PY) -m swimkit.cli evaluate-best $(UNITY_MM_MODEL) $(UNITY_MODEL)) && \
	  if [ "$$best" = "$(UNITY_MM_MODEL)" ]; then echo five_link_mm; else echo five_link_dd; fi > $(UNITY_CTRL_DIR)/default.txt

# The npm tarball is cached in third_party/ by runtime-ort.
$(UNITY_ORT): | runtime-ort
	mkdir -p $(UNITY_BUILD)/onnxruntime-unity
	tar -xzf $(UNITY_TGZ) -C $(UNITY_BUILD)/onnxruntime-unity package/Plugins/Linux/x64/libonnxruntime.so
	touch $@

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
	# again as the editor of a 2023.1+ Unity with the Input System package compiles it (the #if UNITY_EDITOR /
	# UNITY_2023_1_OR_NEWER / ENABLE_INPUT_SYSTEM branches); that stand-in marks FindObjectOfType and the
	# legacy Input class obsolete, which -warnaserror turns into errors
	$(MCS) -target:library -out:$(UNITY_BUILD)/UnityStandIn2023.dll -define:UNITY_2023_1_OR_NEWER -define:ENABLE_INPUT_SYSTEM \
	  $(wildcard tests/unity/standin/*.cs)
	$(MCS) -target:library -out:$(UNITY_BUILD)/Swimkit.UnityLayers.CompileCheck.Editor.dll -r:$(UNITY_BUILD)/UnityStandIn2023.dll \
	  -define:UNITY_EDITOR -define:UNITY_2023_1_OR_NEWER -define:ENABLE_INPUT_SYSTEM \
	  -r:$(UNITY_BUILD)/Swimkit.Native.dll -r:$(UNITY_BUILD)/Swimkit.Core.dll $(UNITY_CS_UNITY)
	touch $@

# Swimkit.Native.dll.config maps the two native libraries to their files, as Unity loads plugins by path.
unity-test: unity-plugin $(UNITY_ORT) $(UNITY_BUILD)/harness.exe $(UNITY_BUILD)/compile-check.stamp
	@printf '<configuration>\n  <dllmap dll="swimkit" target="%s"/>\n  <dllmap dll="onnxruntime" target="%s"/>\n</configuration>\n' \
	  "$(CURDIR)/$(UNITY_PLUGIN)" "$(CURDIR)/$(UNITY_ORT)" > $(UNITY_BUILD)/Swimkit.Native.dll.config
	# the package's tests find the shipped controllers in the package, as in Unity's Test Runner (TestModels)
	cd $(UNITY_BUILD) && env -u LD_LIBRARY_PATH -u SWIMKIT_TEST_MODEL -u SWIMKIT_TEST_MM_MODEL -u SWIMKIT_TEST_RESOURCES \
	  SWIMKIT_TEST_GAIT_POLICY=$(UNITY_GAIT) \
	  SWIMKIT_HEADER=$(CURDIR)/$(RUNTIME_SRC)/include/swimkit/swimkit.h SWIMKIT_UNITY_ORT=$(CURDIR)/$(UNITY_ORT) \
	  mono --debug harness.exe

bench-unity: unity-test runtime-build
	cd $(UNITY_BUILD) && for m in $(UNITY_MM_MODEL) $(UNITY_MODEL); do \
	  env -u LD_LIBRARY_PATH mono harness.exe --bench $$m $(CURDIR)/$(RUNTIME_BUILD)/swk_bench 1000 $(BENCH_UNITY_ROUNDS) || exit 1; done

# Windows x64, cross-built here with Debian's mingw-w64 (posix threads) against the ONNX Runtime
# package's own onnxruntime.dll (npm com.github.asus4.onnxruntime@0.4.9, ORT 1.29.0): an import
# library made from the DLL's export table, libstdc++ and winpthread linked statically. Checks the
# DLL's exports against the header's functions and runs tests/unity/windows_smoke.c under Wine.
UNITY_WIN       := $(UNITY_BUILD)/windows
UNITY_WIN_ORT   := $(UNITY_WIN)/onnxruntime
UNITY_WIN_DLL   := $(UNITY_PKG)/Plugins/Windows/x86_64/swimkit.dll
MINGW           := x86_64-w64-mingw32
# An import library for DLL $(1), loaded by the name $(2), from its export table, written to $(3).
unity_implib = ( echo "LIBRARY $(2)"; echo "EXPORTS"; $(MINGW)-objdump -p $(1) | \
	  awk '/\[Ordinal\/Name Pointer\] Table/{t=1;next} t&&/^[ \t]*\[/{print $$NF} t&&/^$$/{t=0}' ) > $(3).def && \
	  $(MINGW)-dlltool -d $(3).def -D $(2) -l $(3)
UNITY_WIN_GAME  := $(UNITY_WIN)/player
# Wine as the shell finds it when the line runs (make expands a recipe before its first line installs it)
UNITY_WINE      = $$(command -v wine || command -v wine64 || echo /usr/lib/wine/wine64)
unity-plugin-windows: runtime-ort runtime-models
	command -v $(MINGW)-g++-posix > /dev/null && { command -v wine || command -v wine64 || test -x /usr/lib/wine/wine64; } > /dev/null || \
	  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
	  apt-get install -y -qq --no-install-recommends g++-mingw-w64-x86-64-posix wine64 > /dev/null)
	mkdir -p $(UNITY_WIN_ORT)/include $(UNITY_WIN_ORT)/lib
	tar -xzf $(UNITY_TGZ) -C $(UNITY_WIN) package/Plugins/Windows/x64/onnxruntime.dll
	cp third_party/onnxruntime/include/*.h $(UNITY_WIN_ORT)/include/
	cp $(UNITY_WIN)/package/Plugins/Windows/x64/onnxruntime.dll $(UNITY_WIN_ORT)/lib/
	$(call unity_implib,$(UNITY_WIN_ORT)/lib/onnxruntime.dll,onnxruntime.dll,$(UNITY_WIN_ORT)/lib/libonnxruntime.dll.a)
	cmake -S $(RUNTIME_SRC) -B $(UNITY_WIN)/build -DCMAKE_SYSTEM_NAME=Windows -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_C_COMPILER=$(MINGW)-gcc-posix -DCMAKE_CXX_COMPILER=$(MINGW)-g++-posix \
	  "-DCMAKE_SHARED_LINKER_FLAGS=-static -s -Wl,--no-insert-timestamp" -DCMAKE_EXE_LINKER_FLAGS=-static \
	  -DSWK_BUILD_TESTS=OFF -DSWK_BUILD_TOOLS=OFF -DONNXRUNTIME_ROOT=$(CURDIR)/$(UNITY_WIN_ORT) > /dev/null
	cmake --build $(UNITY_WIN)/build -j2
	cmp -s $(UNITY_WIN)/build/libswimkit.dll $(UNITY_WIN_DLL) || cp $(UNITY_WIN)/build/libswimkit.dll $(UNITY_WIN_DLL)
	$(call unity_implib,$(UNITY_WIN_DLL),swimkit.dll,$(UNITY_WIN)/libswimkit-plugin.dll.a)
	$(MINGW)-gcc-posix -O2 -static -I$(RUNTIME_SRC)/include tests/unity/windows_smoke.c $(UNITY_WIN)/libswimkit-plugin.dll.a \
	  -o $(UNITY_WIN)/windows_smoke.exe
	@echo "imports of swimkit.dll:"; $(MINGW)-objdump -p $(UNITY_WIN_DLL) | grep "DLL Name"
	@exported=$$($(MINGW)-objdump -p $(UNITY_WIN_DLL) | grep -oE '\bswk_[a-z0-9_]+' | sort -u); \
	 declared=$$(grep -oE 'SWK_EXPORT [^(]*\bswk_[a-z0-9_]+\(' $(RUNTIME_SRC)/include/swimkit/swimkit.h | grep -oE 'swk_[a-z0-9_]+\($$' | tr -d '(' | sort -u); \
	 if [ "$$exported" = "$$declared" ]; then echo "exports: the header's $$(echo "$$declared" | wc -l) functions, no more"; \
	 else echo "exports differ from the header:"; diff <(echo "$$declared") <(echo "$$exported"); exit 1; fi
	cp $(UNITY_WIN)/package/Plugins/Windows/x64/onnxruntime.dll $(UNITY_WIN_DLL) $(UNITY_WIN)/
	cp $(RUNTIME_MODELS)/dd.onnx $(RUNTIME_MODELS)/dd.domain $(UNITY_WIN)/
	mkdir -p $(UNITY_WIN)/sub && cp $(RUNTIME_MODELS)/dd.onnx $(RUNTIME_MODELS)/dd.domain $(UNITY_WIN)/sub/
	mkdir -p $(UNITY_WIN_GAME)/Game_Data/Plugins/x86_64
	cp $(UNITY_WIN)/package/Plugins/Windows/x64/onnxruntime.dll $(UNITY_WIN_DLL) $(UNITY_WIN_GAME)/Game_Data/Plugins/x86_64/
	cp $(UNITY_MODEL) $(basename $(UNITY_MODEL)).domain $(UNITY_WIN_GAME)/
	$(MINGW)-gcc-posix -O2 -static -I$(RUNTIME_SRC)/include tests/unity/windows_player_load.c -o $(UNITY_WIN_GAME)/Game.exe
	$(MINGW)-gcc-posix -O2 -shared -s tests/unity/windows_decoy_ort.c -o $(UNITY_WIN)/decoy-onnxruntime.dll
	cd $(UNITY_WIN) && WINEDEBUG=-all WINEPREFIX=$(CURDIR)/$(UNITY_WIN)/wineprefix $(UNITY_WINE) windows_smoke.exe dd.onnx 'sub\dd.onnx'
	bash tests/unity/windows_player.sh $(UNITY_WINE) $(CURDIR)/$(UNITY_WIN)/wineprefix-player $(UNITY_WIN_GAME) \
	  $(CURDIR)/$(UNITY_WIN)/decoy-onnxruntime.dll $(notdir $(UNITY_MODEL))
