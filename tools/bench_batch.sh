#!/usr/bin/env bash
# Process-level benchmark of `dualmap batch` (docs/batch.md), the issue-7 bar:
#   200 simulated 181 x 361 scans segmented with all outputs written;
#   throughput of -j 2 >= 1.7x that of -j 1 on 2 cores;
#   peak RSS of 200 scans ~ that of 50 scans (memory flat in the number of scans).
# Also compares the two ways to avoid oversubscription at -j 2: scan-level parallelism with
# serial kernels (--backend serial) vs one shared TBB arena (--backend tbb, the kernels'
# parallel_for inside the batch's capped arena). Every run is under /usr/bin/time -v and nice.
# Usage: tools/bench_batch.sh [BUILD_DIR=build] [METHOD=cupec] [WORK=/tmp/dualmap_bench_batch]
#        [SCANS=200]
set -euo pipefail
build=${1:-build}
method=${2:-cupec}
work=${3:-/tmp/dualmap_bench_batch}
scans=${4:-200}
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
measure j1_tbb "$work/all.txt" 1 tbb
measure j2_tbb "$work/all.txt" 2 tbb
measure j2_serial "$work/all.txt" 2 serial
measure j2_tbb_small "$work/small.txt" 2 tbb
measure j2_serial_small "$work/small.txt" 2 serial
python3 - "$work" "$scans" "$small" <<'PY'
import sys
w, n, m = sys.argv[1], sys.argv[2], sys.argv[3]
r = lambda k: float(open(f"{w}/{k}").read())
base = r('j1_tbb.wall')
print(f"throughput -j 2 (shared TBB arena) / -j 1: {base / r('j2_tbb.wall'):.2f}x  (bar >= 1.7x on 2 cores)")
print(f"throughput -j 2 (serial kernels)   / -j 1: {base / r('j2_serial.wall'):.2f}x")
# What -j 2 can reach at best: 2 cores over the cores -j 1 already keeps busy (its kernels'
# TBB loops run in parallel), times how much CPU a scan costs at -j 1 vs at -j 2.
for k in ('j2_tbb', 'j2_serial'):
    share1 = r('j1_tbb.cpu') / base
    bound = 2.0 / share1 * r('j1_tbb.cpu') / r(f'{k}.cpu')
    used = r(f'{k}.cpu') / r(f'{k}.wall')
    print(f"{k}: -j 1 uses {share1:.2f} cores, -j 2 {used:.2f} of 2; CPU/scan -j 1 / -j 2 "
          f"{r('j1_tbb.cpu') / r(f'{k}.cpu'):.3f}; bound on 2 fully used cores {bound:.2f}x")
print(f"peak RSS {n} / {m} scans, -j 2 tbb:    {r('j2_tbb.rss') / r('j2_tbb_small.rss'):.2f}  (flat = ~1.0)")
print(f"peak RSS {n} / {m} scans, -j 2 serial: {r('j2_serial.rss') / r('j2_serial_small.rss'):.2f}")
PY
echo "load at end: $(cat /proc/loadavg)"
