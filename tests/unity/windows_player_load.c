/* Windows player-layout loading test (make unity-plugin-windows, run under Wine). The program plays a
 * game's executable: <dir>\Game.exe with the plugins where a Windows player keeps them,
 * <dir>\Game_Data\Plugins\x86_64\{swimkit.dll,onnxruntime.dll}, which is not on the DLL search path
 * (a plain search fails with error 126, or finds System32's own onnxruntime.dll). The test prefix
 * holds a decoy System32\onnxruntime.dll (windows_decoy_ort.c) that must never be the one used.
 *   Game.exe preload <model>  as the package loads (SwimkitLibrary): the ONNX Runtime package's DLL by
 *                             its plugin path, then swimkit.dll by its path; the process must hold the
 *                             Plugins copy only, and a controller must load and a world step. Exit 0.
 *   Game.exe altered <model>  swimkit.dll alone by LoadLibraryEx(LOAD_WITH_ALTERED_SEARCH_PATH): its
 *                             dependency is looked for beside it first. Exit 0 when the Plugins copy is used.
 *   Game.exe plain <model>    swimkit.dll alone by LoadLibraryW: the hazard the preload avoids. Exit 4
 *                             when System32's copy was mapped (the runtime then refuses the model with a
 *                             message instead of crashing), 3 when the load failed, 0 otherwise. */
#include <stdio.h>
#include <wchar.h>
#include <windows.h>

#include "player_run.h"

static int failures = 0;
static void check(int ok, const char* what) {
  printf("%s %s\n", ok ? "ok  " : "FAIL", what);
  if (!ok) failures++;
}

/* 1: the module named onnxruntime.dll in this process lives in dir (case-insensitive prefix). */
static int ort_in(const wchar_t* dir, wchar_t* where, DWORD size) {
  HMODULE h = GetModuleHandleW(L"onnxruntime.dll");
  where[0] = 0;
  if (!h) return 0;
  GetModuleFileNameW(h, where, size);
  return _wcsnicmp(where, dir, wcslen(dir)) == 0;
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: Game.exe preload|altered|plain model.onnx\n");
    return 2;
  }
  wchar_t exe[MAX_PATH], plugins[MAX_PATH], sys[MAX_PATH], path[MAX_PATH], where[MAX_PATH];
  GetModuleFileNameW(NULL, exe, MAX_PATH);
  wchar_t* slash = wcsrchr(exe, L'\\');
  if (slash) *slash = 0;
  swprintf(plugins, MAX_PATH, L"%ls\\Game_Data\\Plugins\\x86_64\\", exe);
  GetSystemDirectoryW(sys, MAX_PATH);
  const char* mode = argv[1];

  HMODULE ort = NULL, swk = NULL;
  if (strcmp(mode, "preload") == 0) {
    swprintf(path, MAX_PATH, L"%lsonnxruntime.dll", plugins);
    ort = LoadLibraryW(path);
    check(ort != NULL, "the ONNX Runtime package's DLL loads by its plugin path");
  }
  swprintf(path, MAX_PATH, L"%lsswimkit.dll", plugins);
  if (strcmp(mode, "altered") == 0) swk = LoadLibraryExW(path, NULL, LOAD_WITH_ALTERED_SEARCH_PATH);
  else swk = LoadLibraryW(path);
  DWORD err = swk ? 0 : GetLastError();
  int plugins_copy = ort_in(plugins, where, MAX_PATH);
  int system_copy = !plugins_copy && where[0] && _wcsnicmp(where, sys, wcslen(sys)) == 0;
  printf("     mode %s: swimkit.dll %s (error %lu); onnxruntime.dll mapped from %ls\n", mode,
         swk ? "loaded" : "not loaded", (unsigned long)err, where[0] ? where : L"nowhere");
  if (strcmp(mode, "plain") == 0) {
    if (!swk) return 3;
    if (system_copy) {
      player_fns f;
      if (PLAYER_FNS_LOOKUP(f, GetProcAddress, swk)) return 1;
      swk_controller* c = NULL;
      swk_status s = f.load_file(argv[2], NULL, &c);
      printf("     with System32's copy the model is refused: status %d, %s\n", (int)s, f.last_error());
      return s != SWK_OK ? 4 : 1;
    }
    return 0;
  }
  check(swk != NULL, "swimkit.dll loads from Game_Data\\Plugins\\x86_64");
  if (!swk) return 1;
  check(plugins_copy, "the only onnxruntime.dll in the process is the Plugins copy, not System32's");
  player_fns f;
  check(!PLAYER_FNS_LOOKUP(f, GetProcAddress, swk), "the functions it calls are exported");
  check(f.api_version && f.api_version() == SWK_API_VERSION, "api version");
  check(f.load_file && player_run(&f, argv[2]), "a controller loads through the Plugins copy of ONNX Runtime and a swimmer steps 30 frames");
  check(ort_in(plugins, where, MAX_PATH), "still the Plugins copy after running");
  printf("%d failed\n", failures);
  return failures == 0 ? 0 : 1;
}
