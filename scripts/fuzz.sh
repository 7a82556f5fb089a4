#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz for SECONDS_PER_TARGET seconds, one after the other,
# under ASan + UBSan:
#   bash scripts/fuzz.sh [SECONDS_PER_TARGET (30)] [BUILD_DIR (build-fuzz)]
# Builds only when BUILD_DIR has no fuzzers yet (clang, NBV_SANITIZE=ON, NBV_BUILD_FUZZ=ON).
# Each target runs on a copy of tests/fuzz/corpus/<target> in BUILD_DIR/fuzz-out/<target>/corpus
# (the seeds are never written to). Prints the executions per target from libFuzzer's final
# stats and exits nonzero on any crash, leak, timeout (> NBV_FUZZ_TIMEOUT s per input) or out-of-memory,
# naming the input that caused it. NBV_FUZZ_TARGETS="ply report" limits the targets;
# NBV_FUZZ_NICE (19) is the nice level. NBV_FUZZ_TIMEOUT (10) is libFuzzer's per-input limit in
# seconds: it is wall time, so a campaign beside other work at nice 19 needs more (a starved
# process otherwise reports inputs that take 1 s alone as timeouts).
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET=${1:-30}
BUILD_DIR=${2:-build-fuzz}
TARGETS=(${NBV_FUZZ_TARGETS:-scene_yaml run_config octree_file ply map_points report checkpoint robot_config oracle_cache})
NICE=${NBV_FUZZ_NICE:-19}
TIMEOUT=${NBV_FUZZ_TIMEOUT:-10}

if [ ! -f "$BUILD_DIR/CMakeCache.txt" ]; then
  echo "== fuzz: configuring $BUILD_DIR (clang, ASan + UBSan, libFuzzer)"
  CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DNBV_SANITIZE=ON -DNBV_BUILD_FUZZ=ON -DNBV_BUILD_TESTS=OFF -DNBV_BUILD_BENCHMARKS=OFF \
    -DNBV_BUILD_APPS=OFF >/dev/null
fi
# Always (a no-op when current): a build dir made before a target was added still gets it.
for t in "${TARGETS[@]}"; do
  [ -x "$BUILD_DIR/tests/fuzz/fuzz_$t" ] || { cmake --build "$BUILD_DIR" --target nbv_fuzzers; break; }
done

# Per target: longest input, and a dictionary when the format has keywords.
declare -A MAX_LEN=([scene_yaml]=8192 [run_config]=8192 [octree_file]=32768 [ply]=4096 [map_points]=4096
                    [report]=65536 [checkpoint]=32768 [robot_config]=8192 [oracle_cache]=16384)
declare -A DICT=([scene_yaml]=yaml.dict [run_config]=yaml.dict [report]=report.dict [checkpoint]=report.dict
                 [robot_config]=yaml.dict)

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
OUT="$BUILD_DIR/fuzz-out"
failed=()
for t in "${TARGETS[@]}"; do
  bin="$BUILD_DIR/tests/fuzz/fuzz_$t"
  dir="$OUT/$t"
  rm -rf "$dir/artifacts"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -r tests/fuzz/corpus/"$t"/. "$dir/corpus/"
  args=(-max_total_time="$SECONDS_PER_TARGET" -timeout="$TIMEOUT" -report_slow_units="$TIMEOUT" -rss_limit_mb=2048 -max_len="${MAX_LEN[$t]}"
        -print_final_stats=1 -artifact_prefix="$dir/artifacts/")
  if [ -n "${DICT[$t]:-}" ]; then args+=(-dict="tests/fuzz/${DICT[$t]}"); fi
  start=$(date +%s)
  set +e
  nice -n "$NICE" "$bin" "${args[@]}" "$dir/corpus" >"$dir/log.txt" 2>&1
  rc=$?
  set -e
  secs=$(( $(date +%s) - start ))
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log.txt" | tail -1)
  units=$(ls "$dir/corpus" | wc -l)
  crash=$(ls "$dir/artifacts" 2>/dev/null | head -1)
  printf 'fuzz %-12s %10s executions in %4ss, corpus %5s inputs, exit %s\n' "$t" "${execs:-?}" "$secs" "$units" "$rc"
  if [ "$rc" -ne 0 ] || [ -n "$crash" ]; then
    echo "fuzz $t: FAILED; input: $dir/artifacts/${crash:-?}; log: $dir/log.txt"
    grep -m1 -E "ERROR: |runtime error|==ERROR|terminate called|Abort|deadly signal" "$dir/log.txt" || true
    failed+=("$t")
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "fuzz: crashes in ${failed[*]}"
  exit 1
fi
echo "fuzz: no crashes in ${#TARGETS[@]} targets"
