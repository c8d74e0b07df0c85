#!/usr/bin/env bash
# Process-level benchmark of `dualmap batch` (docs/batch.md), the issue-7 bar:
#   200 simulated 181 x 361 scans segmented with all outputs written;
#   throughput of -j 2 >= 1.7x that of -j 1 on 2 cores;
#   peak RSS of 200 scans ~ that of 50 scans (memory flat in the number of scans).
# Also compares the two ways to avoid oversubscription at -j 2: scan-level parallelism with
# serial kernels (--backend serial) vs one shared TBB arena (--backend tbb, the kernels'
# parallel_for inside the batch's capped arena). Every run is under /usr/bin/time -v and nice.
# The machine is noisy: -j 1, -j 2 (TBB) and -j 2 (serial kernels) run in turn ROUNDS times
# (default 3) and the ratios are medians of the per-round ratios (each round's runs are
# seconds apart).
# Usage: tools/bench_batch.sh [BUILD_DIR=build] [METHOD=cupec] [WORK=/tmp/dualmap_bench_batch]
#        [SCANS=200] [ROUNDS=3]
set -euo pipefail
build=${1:-build}
method=${2:-cupec}
work=${3:-/tmp/dualmap_bench_batch}
scans=${4:-200}
rounds=${5:-3}
small=$((scans / 4))
bin=$(realpath "$build/dualmap")
mkdir -p "$work/in"
for i in $(seq 1 "$scans"); do  # default scanner: fan 180 step 0.5 x tilt -45..45 step 0.5 = 181 x 361
  f=$work/in/scan$(printf %03d "$i").pcd
  [ -f "$f" ] || nice -n 10 "$bin" simulate --scene office --seed "$i" --out "$f" >/dev/null
done
ls "$work"/in/scan*.pcd | sort | head -n "$scans" > "$work/all.txt"
head -n "$small" "$work/all.txt" > "$work/small.txt"

measure() {  # name list jobs backend
  rm -rf "$work/out_$1"
  # Start every run with no dirty page cache: otherwise the kernel's flusher writes back the
  # previous runs' outputs (~1 GB per 200 scans) during this one, on the same two cores, and
  # the later runs (the -j 2 ones) pay for the earlier runs' writes.
  sync
  local before after
  before=$(cut -d' ' -f1 /proc/loadavg)
  nice -n 10 /usr/bin/time -v "$bin" batch --list "$2" --method "$method" -j "$3" --backend "$4" \
    --out "$work/out_$1" >"$work/$1.log" 2>"$work/$1.time" || { cat "$work/$1.log" "$work/$1.time"; exit 1; }
  after=$(cut -d' ' -f1 /proc/loadavg)
  local wall rss n
  wall=$(python3 -c "import json;print(json.load(open('$work/out_$1/batch.json'))['totals']['wall_s'])")
  n=$(wc -l <"$2")
  rss=$(awk -F: '/Maximum resident set size/ {gsub(/ /,"",$2); print $2}' "$work/$1.time")
  cpu=$(awk -F: '/User time|System time/ {s += $2} END {print s}' "$work/$1.time")
  pct=$(awk -F: '/Percent of CPU/ {gsub(/ /,"",$2); print $2}' "$work/$1.time")
  printf '%-16s scans %4d  -j %d  --backend %-6s wall %7.2f s  %5.2f scans/s  CPU %6.1f s (%s)  %5.1f ms CPU/scan  peak RSS %7d KiB  load %s -> %s\n' \
    "$1" "$n" "$3" "$4" "$wall" "$(python3 -c "print($n/$wall)")" "$cpu" "$pct" \
    "$(python3 -c "print(1000*$cpu/$n)")" "$rss" "$before" "$after"
  echo "$wall" >"$work/$1.wall"
  echo "$cpu" >"$work/$1.cpu"
  echo "$rss" >"$work/$1.rss"
}
echo "dualmap batch benchmark: $scans scans of 181x361, method $method, $(nproc) cores, $(date -u)"
echo "load at start: $(cat /proc/loadavg)"
for k in $(seq 1 "$rounds"); do
  measure "j1_tbb_$k" "$work/all.txt" 1 tbb
  measure "j2_tbb_$k" "$work/all.txt" 2 tbb
  measure "j2_serial_$k" "$work/all.txt" 2 serial
done
measure j2_tbb_small "$work/small.txt" 2 tbb
measure j2_serial_small "$work/small.txt" 2 serial
python3 - "$work" "$scans" "$small" "$rounds" <<'PY'
import statistics, sys
w, n, m, rounds = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
r = lambda k: float(open(f"{w}/{k}").read())
med = statistics.median
for k in ('j2_tbb', 'j2_serial'):
    label = 'shared TBB arena' if k == 'j2_tbb' else 'serial kernels  '
    ratios = [r(f'j1_tbb_{i}.wall') / r(f'{k}_{i}.wall') for i in range(1, rounds + 1)]
    bar = '  (bar >= 1.7x on 2 cores)' if k == 'j2_tbb' else ''
    print(f"throughput -j 2 ({label}) / -j 1: median {med(ratios):.2f}x over {rounds} rounds "
          f"({', '.join(f'{x:.2f}' for x in ratios)}){bar}")
# What -j 2 can reach at best: 2 cores over the cores -j 1 already keeps busy (its kernels'
# TBB loops run in parallel), times how much CPU a scan costs at -j 1 vs at -j 2 (medians).
cpu1 = med(r(f'j1_tbb_{i}.cpu') for i in range(1, rounds + 1))
share1 = med(r(f'j1_tbb_{i}.cpu') / r(f'j1_tbb_{i}.wall') for i in range(1, rounds + 1))
for k in ('j2_tbb', 'j2_serial'):
    cpu2 = med(r(f'{k}_{i}.cpu') for i in range(1, rounds + 1))
    used = med(r(f'{k}_{i}.cpu') / r(f'{k}_{i}.wall') for i in range(1, rounds + 1))
    print(f"{k}: -j 1 uses {share1:.2f} cores, -j 2 {used:.2f} of 2; CPU/scan -j 1 / -j 2 "
          f"{cpu1 / cpu2:.3f}; bound on 2 fully used cores {2.0 / share1 * cpu1 / cpu2:.2f}x")
print(f"peak RSS {n} / {m} scans, -j 2 tbb:    {r('j2_tbb_1.rss') / r('j2_tbb_small.rss'):.2f}  (flat = ~1.0)")
print(f"peak RSS {n} / {m} scans, -j 2 serial: {r('j2_serial_1.rss') / r('j2_serial_small.rss'):.2f}")
PY
echo "load at end: $(cat /proc/loadavg)"
