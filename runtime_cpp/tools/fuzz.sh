#!/usr/bin/env bash
# Runs the libFuzzer targets with 2 workers each, then prints one JSON line per target with the
# executions done and the findings (crash/leak/timeout files) left in its artifact folder.
#   fuzz_contract  the runtime's metadata/contract and SWKD domain parsers (no ONNX Runtime: fast)
#   fuzz_loader    whole-model loading through ONNX Runtime, then domain loading (slow per input)
#   fuzz_api       programs of API calls on a world with two real controllers
# usage: fuzz.sh BUILD MODELS CONTRACT_SECONDS LOADER_SECONDS API_SECONDS
set -uo pipefail
BUILD=$1 MODELS=$(cd "$2" && pwd)
declare -A SECS=([fuzz_contract]=${3:-100} [fuzz_loader]=${4:-240} [fuzz_api]=${5:-200})
export SWK_FUZZ_MODELS=$MODELS
export ASAN_OPTIONS=allocator_may_return_null=1
export LSAN_OPTIONS=suppressions=$(cd "$(dirname "$0")/../.." && pwd)/runtime_cpp/tests/lsan.supp
status=0
for target in fuzz_contract fuzz_loader fuzz_api; do
  SECONDS_EACH=${SECS[$target]}
  work=$BUILD/$target-work
  max_len=4096
  [[ $target == fuzz_loader ]] && max_len=16384
  rm -rf "$work/corpus"
  mkdir -p "$work/corpus" "$work/artifacts"
  rm -f "$work"/fuzz-*.log
  if [[ $target == fuzz_loader ]]; then
    # Seeds: valid models and domain files, each behind the selector byte.
    { printf '\x01'; cat "$MODELS/tiny.onnx"; } > "$work/corpus/seed-tiny"
    { printf '\x00'; cat "$MODELS/tiny.domain"; } > "$work/corpus/seed-domain"
  fi
  if [[ $target == fuzz_contract ]]; then
    # Seeds: the tiny model's metadata as key=value lines, and a domain behind its feature count.
    PYTHONPATH=training .venv/bin/python -c "import onnx,sys; m=onnx.load(sys.argv[1]); sys.stdout.write(chr(1)+chr(10).join(p.key+'='+p.value for p in m.metadata_props))" "$MODELS/tiny.onnx" > "$work/corpus/seed-meta"
    { printf '\x00\x07'; cat "$MODELS/tiny.domain"; } > "$work/corpus/seed-domain"
  fi
  (cd "$work" && "$OLDPWD/$BUILD/$target" corpus -artifact_prefix=artifacts/ -max_total_time="$SECONDS_EACH" \
     -jobs=2 -workers=2 -max_len=$max_len -timeout=20 -rss_limit_mb=4096 -print_final_stats=1 -detect_leaks=0 > /dev/null 2>&1)
  # Leak checking during fuzzing rescans the heap (ONNX Runtime's few hundred MB) on every new input,
  # which cuts throughput ~100x. So fuzz without it, then replay the whole corpus once with leak
  # detection on: LeakSanitizer's exit check then sees anything any corpus input leaked.
  (cd "$work" && ASAN_OPTIONS=detect_leaks=1 "$OLDPWD/$BUILD/$target" -runs=0 -detect_leaks=1 corpus \
     > leak-replay.log 2>&1) || { echo "$target: leak replay failed, see $work/leak-replay.log" >&2; status=1; }
  execs=0
  for log in "$work"/fuzz-*.log; do
    n=$(grep -h "stat::number_of_executed_units" "$log" | awk '{print $2}' | tail -1)
    execs=$((execs + ${n:-0}))
  done
  findings=$(ls "$work/artifacts" 2>/dev/null | wc -l)
  [[ $findings -eq 0 ]] || status=1
  replayed=$(ls "$work/corpus" | wc -l)
  leaks=$(grep -c "ERROR: LeakSanitizer" "$work/leak-replay.log" || true)
  printf '{"fuzz_target": "%s", "seconds": %s, "workers": 2, "executions": %d, "findings": %d, "leak_replay_inputs": %d, "leak_reports": %d}\n' \
    "$target" "$SECONDS_EACH" "$execs" "$findings" "$replayed" "$leaks"
done
exit $status
