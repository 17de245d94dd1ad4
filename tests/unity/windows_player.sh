#!/bin/bash
# Runs windows_player_load.c's Game.exe under Wine in a Windows player's folder layout (made by
# make unity-plugin-windows): Game.exe, Game_Data/Plugins/x86_64/{swimkit.dll,onnxruntime.dll}, a model
# beside Game.exe, and a decoy onnxruntime.dll in the prefix's System32.
# Usage: windows_player.sh WINE WINEPREFIX PLAYER_DIR DECOY_DLL MODEL_FILE_NAME
# Passes when: preload -> 0 (the Plugins copy, a controller runs); altered -> 0; plain -> 3 or 4 (never a
# silent success on System32's copy: 4 means it was mapped and the runtime refused the model).
set -u
wine=$1; prefix=$2; player=$3; decoy=$4; model=$5
export WINEDEBUG=-all WINEPREFIX=$prefix
[ -d "$prefix/drive_c/windows/system32" ] || "$wine" wineboot -i > /dev/null 2>&1 || true
cp "$decoy" "$prefix/drive_c/windows/system32/onnxruntime.dll"
cd "$player" || exit 2
fail=0
for mode in preload altered; do
  "$wine" Game.exe $mode "$model" 2>&1 | tr -d '\r'
  rc=${PIPESTATUS[0]}
  echo "mode $mode: exit $rc (want 0)"; [ "$rc" = 0 ] || fail=1
done
"$wine" Game.exe plain "$model" 2>&1 | tr -d '\r'
rc=${PIPESTATUS[0]}
echo "mode plain: exit $rc (want 3 or 4: without the preload a plain search never finds the Plugins copy)"
[ "$rc" = 3 ] || [ "$rc" = 4 ] || fail=1
[ "$fail" = 0 ] && echo "windows player layout: passed" || echo "windows player layout: FAILED"
exit $fail
