#!/usr/bin/env bash
# Both segmentation methods side by side (issue 5): simulate each scene (fixed seed, range noise
# sigma), segment it with Cupec and with Przybylski & Putz, score both with `dualmap eval --json`
# (SegComp, Hoover et al. 1996, T = 0.8) and print one markdown table.
#   bash tools/compare_methods.sh                       office, polyhedra, random; sigma 5 mm
#   bash tools/compare_methods.sh --scenes office --out /tmp/cmp
# Options: --scenes "A B ..."  --seed N (1)  --noise METRES (0.005)  --min-size N (100: regions
# of fewer points, ground truth and machine, are ignored, as in the quick start and Cupec's
# test)  --threads N (2)  --backend B (tbb)  --out DIR (out/compare)  --dualmap PATH
# (build/dualmap). Time = mesh + normals + method, wall ms as `dualmap segment` prints them
# (one run each; quote the machine's load beside them).
set -euo pipefail
cd "$(dirname "$0")/.."
scenes="office polyhedra random"
seed=1 noise=0.005 min_size=100 threads=2 backend=tbb out=out/compare dualmap=build/dualmap
while [ $# -gt 0 ]; do
  case "$1" in
    --scenes) scenes=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --noise) noise=$2; shift 2 ;;
    --min-size) min_size=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --backend) backend=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --dualmap) dualmap=$2; shift 2 ;;
    *) echo "compare_methods.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
[ -x "$dualmap" ] || { echo "compare_methods.sh: $dualmap: not built" >&2; exit 1; }
mkdir -p "$out"

# Value of a top-level key of `dualmap eval --json` (pretty-printed, one key per line).
json_value() { sed -n "s/^  \"$1\": \([^,]*\),\{0,1\}$/\1/p" "$2"; }
# Sum of the stage times (ms) named in $2.. from `dualmap segment`'s output $1.
stage_ms() {
  local file=$1; shift
  awk -v names="$*" 'BEGIN { n = split(names, want, " ") }
    { for (i = 1; i <= n; ++i) {
        line = $0; sub(/^ +/, "", line)
        if (index(line, want[i] " ") == 1) { v = $NF; total += v } } }
    END { printf "%.1f", total }' "$file"
}

echo "| scene | method | GT regions | correct | over | under | missed | noise | mean angle error (deg) | boundary error | time (ms) |"
echo "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
for scene in $scenes; do
  pcd="$out/$scene.pcd"
  "$dualmap" simulate --scene "$scene" --seed "$seed" --noise "$noise" --out "$pcd" >/dev/null
  for method in cupec przybylski; do
    dir="$out/$scene-$method"
    "$dualmap" segment "$pcd" --method "$method" --backend "$backend" --threads "$threads" \
      --out "$dir" >"$dir.log" 2>&1 || { cat "$dir.log" >&2; exit 1; }
    "$dualmap" eval --gt "$pcd" --pred "$dir/labels.pcd" --min-size "$min_size" --json \
      >"$dir.json"
    ms=$(stage_ms "$dir.log" mesh normals "method $method")
    printf '| %s | %s | %s | %s | %s | %s | %s | %s | %.3f | %.4f | %s |\n' "$scene" "$method" \
      "$(json_value gt_regions "$dir.json")" "$(json_value correct "$dir.json")" \
      "$(json_value over "$dir.json")" "$(json_value under "$dir.json")" \
      "$(json_value missed "$dir.json")" "$(json_value noise "$dir.json")" \
      "$(json_value angle_error_mean_deg "$dir.json")" \
      "$(json_value boundary_error "$dir.json")" "$ms"
  done
done
