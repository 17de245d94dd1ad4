/* Linux player-layout loading test (tests/unity/test_plugins.py): libswimkit.so and the ONNX Runtime
 * package's libonnxruntime.so (as it ships: no libonnxruntime.so.1 beside it) in one Plugins folder, as
 * a Linux player holds them. libswimkit needs libonnxruntime.so.1 through $ORIGIN, which that folder
 * lacks; the preload (SwimkitLibrary: ONNX Runtime by its plugin path first) satisfies it by SONAME.
 *   linux_player_load preload PLUGINS MODEL  ONNX Runtime by path, then libswimkit by path; a controller
 *                                            loads, a world steps; both unloaded; exit 0 (the process
 *                                            must also exit cleanly after the unload).
 *   linux_player_load plain PLUGINS MODEL    libswimkit alone: exit 3 when it cannot load (expected). */
#include <dlfcn.h>
#include <stdio.h>
#include <string.h>

#include "player_run.h"

int main(int argc, char** argv) {
  if (argc < 4) return 2;
  char path[4096];
  void* ort = NULL;
  if (strcmp(argv[1], "preload") == 0) {
    snprintf(path, sizeof path, "%s/libonnxruntime.so", argv[2]);
    ort = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!ort) { printf("FAIL the ONNX Runtime package's library: %s\n", dlerror()); return 1; }
  }
  snprintf(path, sizeof path, "%s/libswimkit.so", argv[2]);
  void* swk = dlopen(path, RTLD_NOW | RTLD_LOCAL);
  if (!swk) {
    printf("libswimkit did not load: %s\n", dlerror());
    return ort ? 1 : 3;
  }
  if (!ort) { printf("libswimkit loaded without the preload\n"); return 0; }
  player_fns f;
  if (PLAYER_FNS_LOOKUP(f, dlsym, swk)) { printf("FAIL a function is missing\n"); return 1; }
  if (f.api_version() != SWK_API_VERSION) { printf("FAIL api version %u\n", f.api_version()); return 1; }
  if (!player_run(&f, argv[3])) { printf("FAIL the controller did not run\n"); return 1; }
  dlclose(swk);
  dlclose(ort);
  printf("ok: loaded through the preload, a swimmer stepped 30 frames, both unloaded\n");
  return 0;
}
