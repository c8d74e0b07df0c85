#!/usr/bin/env bash
# The libFuzzer campaign (docs/hardening.md): builds the fuzz targets into build-fuzz/ (clang,
# ASan + UBSan, -DDUALMAP_FUZZ=ON), writes their seed corpora from shared/data/real and
# generated files, then runs every target for SECONDS (default 600) under nice -n 10, two at a
# time, and prints each target's executions, coverage and findings.
#   bash tools/fuzz.sh [SECONDS] [TARGET...]     TARGET: pcd threedtk threedtk_pose ply scene_json pose_list
# Logs: build-fuzz/logs/TARGET.log; grown corpora: build-fuzz/corpus/TARGET; crashes:
# build-fuzz/artifacts/TARGET-*. Exit code 1 when any target found something.
# FUZZ_UNIT_TIMEOUT (seconds, default 20) is libFuzzer's per-input wall-clock limit: raise it on a
# loaded machine, where a niced run can wait that long for a core (an input that needed 0.25 s of
# CPU was reported as a 27 s "timeout" at load 12).
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-600}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(pcd threedtk threedtk_pose ply scene_json pose_list)
declare -A seeds=([pcd]=pcd [threedtk]=threedtk [threedtk_pose]=pose [ply]=ply [scene_json]=scene [pose_list]=poses)

CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDUALMAP_FUZZ=ON -DDUALMAP_BUILD_TESTS=OFF -DDUALMAP_BUILD_BENCH=OFF -DDUALMAP_WITH_VULKAN=OFF >/dev/null
nice -n 10 cmake --build build-fuzz -j2 --target fuzz
b=build-fuzz
rm -rf "$b/seeds"
"$b/tests/fuzz/fuzz_make_corpus" "$b/seeds" ../shared/data
mkdir -p "$b/logs" "$b/artifacts"

run_one() {
  local t=$1
  mkdir -p "$b/corpus/$t"
  nice -n 10 "$b/tests/fuzz/fuzz_$t" -max_total_time="$secs" -max_len=16384 -timeout="${FUZZ_UNIT_TIMEOUT:-20}" \
    -rss_limit_mb=2560 -print_final_stats=1 -artifact_prefix="$b/artifacts/$t-" \
    "$b/corpus/$t" "$b/seeds/${seeds[$t]}" >"$b/logs/$t.log" 2>&1 || true
}
for ((i = 0; i < ${#targets[@]}; i += 2)); do
  run_one "${targets[i]}" &
  ((i + 1 < ${#targets[@]})) && run_one "${targets[i + 1]}" &
  wait
done

status=0
printf '%-14s %12s %8s %8s %8s  %s\n' target execs cov ft corpus result
for t in "${targets[@]}"; do
  log="$b/logs/$t.log"
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | awk '{print $2}' | tail -1)
  last=$(grep -E '^#[0-9]+' "$log" | tail -1)
  cov=$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$last")
  ft=$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$last")
  n=$(find "$b/corpus/$t" -type f | wc -l)
  result=clean
  if grep -qE 'ERROR: (libFuzzer|AddressSanitizer|UndefinedBehaviorSanitizer|LeakSanitizer)|runtime error:|fuzz invariant violated' "$log"; then
    result="FINDING (see $log, $b/artifacts/$t-*)"
    status=1
  fi
  printf '%-14s %12s %8s %8s %8s  %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "$n" "$result"
done
exit $status
