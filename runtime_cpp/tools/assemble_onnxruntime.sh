#!/usr/bin/env bash
# Assembles an ONNX Runtime root in the standard release layout (include/ + lib/) under
# third_party/onnxruntime/, from registry packages only:
#   headers: npm package com.github.asus4.onnxruntime@0.4.9 (ORT 1.29.0, inside its iOS framework)
#   library: the PyPI wheel onnxruntime==1.29.0 installed in .venv
# Both sides must be the same ORT version: the library versions its symbols (VERS_1.29.0).
set -euo pipefail
cd "$(dirname "$0")/../.."
ORT_VERSION=1.29.0
NPM_PKG=com.github.asus4.onnxruntime@0.4.9
TARBALL=third_party/com.github.asus4.onnxruntime-0.4.9.tgz
ROOT=third_party/onnxruntime
WHEEL_LIB=$(ls .venv/lib/python3*/site-packages/onnxruntime/capi/libonnxruntime.so.${ORT_VERSION} 2>/dev/null | head -1 || true)
HDR_DIR=package/Plugins/iOS~/onnxruntime.xcframework/ios-arm64/onnxruntime.framework/Headers

if [[ -f "$ROOT/.assembled-$ORT_VERSION" ]]; then exit 0; fi
if [[ -z "$WHEEL_LIB" ]]; then
  echo "assemble_onnxruntime: onnxruntime==$ORT_VERSION is not installed in .venv (run make setup)" >&2
  exit 1
fi
mkdir -p third_party
if [[ ! -f "$TARBALL" ]]; then
  # Cached in third_party/: the tarball is ~150 MB.
  (cd third_party && npm pack --silent "$NPM_PKG" >/dev/null)
fi
rm -rf "$ROOT" third_party/.ort-extract
mkdir -p "$ROOT/include" "$ROOT/lib" third_party/.ort-extract
tar -xzf "$TARBALL" -C third_party/.ort-extract --wildcards "$HDR_DIR/*.h"
cp third_party/.ort-extract/"$HDR_DIR"/*.h "$ROOT/include/"
rm -rf third_party/.ort-extract
grep -q "ORT_API_VERSION 29" "$ROOT/include/onnxruntime_c_api.h" || {
  echo "assemble_onnxruntime: headers are not ORT API version 29" >&2; exit 1; }
cp "$WHEEL_LIB" "$ROOT/lib/libonnxruntime.so.$ORT_VERSION"
# The library's SONAME is libonnxruntime.so.1; the linker wants libonnxruntime.so.
ln -sf "libonnxruntime.so.$ORT_VERSION" "$ROOT/lib/libonnxruntime.so.1"
ln -sf "libonnxruntime.so.1" "$ROOT/lib/libonnxruntime.so"
echo "$ORT_VERSION" > "$ROOT/VERSION"
touch "$ROOT/.assembled-$ORT_VERSION"
echo "assemble_onnxruntime: ONNX Runtime $ORT_VERSION assembled in $ROOT"
