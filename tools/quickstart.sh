#!/usr/bin/env bash
# The README's quick start. Installs missing Debian packages, configures and builds into build/,
# then either runs the main job on the built-in default scene (default) or the test suites.
#   bash tools/quickstart.sh          -> build/dualmap, dual map of the simulated office in out/
#   bash tools/quickstart.sh --test   -> the whole ctest suite (build/), then the OpenMP kernel
#                                        tests under TSan (build-tsan/; skipped with a message
#                                        where clang's TSan + libomp are missing), then the
#                                        same suite under ASan + UBSan (build-asan/); .ci/run
#                                        runs this
#   bash tools/quickstart.sh --test --no-sanitize   -> the normal suite only
# Hardening runs (docs/hardening.md), each in its own build folder:
#   bash tools/quickstart.sh --sanitize  -> build-asan/: only the suite under ASan + UBSan (gcc)
#   bash tools/quickstart.sh --tsan      -> build-tsan/: the OpenMP kernel tests under TSan (clang)
set -euo pipefail
cd "$(dirname "$0")/.."
modes=()
sanitize_after_test=1
for m in "$@"; do
  case "$m" in
    --test | --sanitize | --tsan) modes+=("$m") ;;
    --no-sanitize) sanitize_after_test=0 ;;
    *) echo "usage: $0 [--test [--no-sanitize]] [--sanitize] [--tsan]" >&2; exit 2 ;;
  esac
done
((${#modes[@]})) || modes=(run)
# --test also runs the TSan kernel tests (when the toolchain is there) and the ASan + UBSan
# suite, unless --no-sanitize (or --tsan / --sanitize are given anyway).
tsan_optional=0
if ((sanitize_after_test)) && [[ " ${modes[*]} " == *" --test "* ]]; then
  [[ " ${modes[*]} " == *" --tsan "* ]] || { modes+=(--tsan); tsan_optional=1; }
  [[ " ${modes[*]} " == *" --sanitize "* ]] || modes+=(--sanitize)
fi
bash tools/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
export MESA_SHADER_CACHE_DISABLE=true
lvp=/usr/share/vulkan/icd.d/lvp_icd.x86_64.json
[ -f "$lvp" ] && export VK_DRIVER_FILES=${VK_DRIVER_FILES:-$lvp}
# What the TSan run needs (tools/setup.sh installs it): clang, its TSan runtime
# (libclang-rt-14-dev), libomp + Archer (libomp-14-dev), llvm-symbolizer (llvm-14).
tsan_missing() {
  local llvm=/usr/lib/llvm-14
  command -v clang++ > /dev/null || { echo "clang++"; return; }
  [ -f "$(clang++ --print-runtime-dir 2>/dev/null)/libclang_rt.tsan-x86_64.a" ] ||
    { echo "clang's TSan runtime (libclang-rt-14-dev)"; return; }
  [ -f $llvm/lib/libomp.so ] && [ -f $llvm/lib/libarcher.so ] ||
    { echo "libomp + libarcher (libomp-14-dev)"; return; }
  [ -x $llvm/bin/llvm-symbolizer ] || echo "llvm-symbolizer (llvm-14)"
}
build_main() {
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build build -j "$jobs"
}
for m in "${modes[@]}"; do
  case "$m" in
    run)
      build_main
      # The main job on the built-in default scene: simulate the office, segment it, score the
      # segmentation against the simulator's ground truth, and build its dual map.
      build/dualmap simulate --scene office --seed 1 --out out/office.pcd
      build/dualmap segment out/office.pcd --method cupec --out out/segments
      build/dualmap eval --gt out/office.pcd --pred out/segments/labels.pcd --min-size 100
      build/dualmap map out/office.pcd --method cupec --out out/map
      ;;
    --test)
      build_main
      ctest --test-dir build --output-on-failure -j "$jobs" --timeout 900
      ;;
    --sanitize)
      # gcc's AddressSanitizer + UndefinedBehaviorSanitizer (DUALMAP_SANITIZE), -O1 -g1 (line
      # tables for the reports; NDEBUG as in Release), only what ctest runs (target
      # dualmap_suite: no benchmarks, no build/stress, no fuzz targets). Any report fails its
      # test (halt_on_error, -fno-sanitize-recover=undefined). Every test runs at full size
      # (the slowest under ASan, test_stress, takes ~1 min; docs/hardening.md).
      cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DDUALMAP_SANITIZE=ON -DDUALMAP_BUILD_BENCH=OFF
      cmake --build build-asan -j "$jobs" --target dualmap_suite
      ASAN_OPTIONS=halt_on_error=1:detect_leaks=1 \
      LSAN_OPTIONS=suppressions=$PWD/tools/sanitizer/lsan.supp \
      UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
        ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 1800
      ;;
    --tsan)
      # ThreadSanitizer needs clang (and libomp + its Archer tool for OpenMP): tests/tsan.
      # The OpenMP + serial cases of the kernel tests and tsan_canary_* (docs/hardening.md).
      missing=$(tsan_missing)
      if [ -n "$missing" ]; then
        if ((tsan_optional)); then
          echo "quickstart: TSan kernel run SKIPPED: $missing not installed (tools/setup.sh)"
          continue
        fi
        echo "quickstart: --tsan needs $missing (tools/setup.sh installs it)" >&2
        exit 1
      fi
      CC=clang CXX=clang++ cmake -S . -B build-tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
        -DDUALMAP_TSAN=ON -DDUALMAP_BUILD_TESTS=OFF -DDUALMAP_BUILD_BENCH=OFF -DDUALMAP_WITH_VULKAN=OFF
      cmake --build build-tsan -j "$jobs" --target tsan_tests
      ctest --test-dir build-tsan --output-on-failure -j "$jobs" --timeout 1800
      ;;
  esac
done
