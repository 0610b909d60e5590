#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (clang-14, AddressSanitizer + UndefinedBehaviorSanitizer)
# in build-fuzz/ and runs them, each for a bounded time, from the seed corpora in fuzz/corpus/
# (plus small slices of the shared datasets where NAV4D_DATA_DIR, default ../shared/data, has them).
#   bash scripts/fuzz.sh                 # every target (but those run by name only, below), 20 s each
#   bash scripts/fuzz.sh indoor_trace 300
#   bash scripts/fuzz.sh all 60
# A finding stops the script with a non-zero exit; the crashing input is left in
# build-fuzz/findings/<target>/ (reproduce: build-fuzz/fuzz/fuzz_<target> <file>).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${1:-all}"
seconds="${2:-20}"
[[ "$seconds" =~ ^[0-9]+$ ]] || { echo "fuzz.sh: SECONDS must be a whole number, not '$seconds'" >&2; exit 2; }
command -v clang++-14 >/dev/null || { echo "fuzz.sh: clang++-14 is missing (bash scripts/install-deps.sh installs it)" >&2; exit 1; }

CC=clang-14 CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DNAV4D_FUZZ=ON -DNAV4D_SANITIZE="address;undefined;fuzzer-no-link" -DNAV4D_BUILD_TESTS=OFF \
  -DNAV4D_BUILD_BENCH=OFF -DNAV4D_BUILD_APPS=OFF -DNAV4D_PYTHON=OFF >/dev/null
all_targets=$(ls fuzz/fuzz_*.cpp | sed 's|fuzz/fuzz_||; s|\.cpp$||')
# Run by name only, not by `all` (CI): fuzz_broad_hdf5 stops within a minute, often seconds, on memory
# errors inside Debian 12's libhdf5 1.10.8 itself (attribute and object header decoding, known
# upstream: HDFGroup/hdf5 issues 1368, 2529), which no reader can guard against.
by_name_only="broad_hdf5"
if [ "$target" = all ]; then
  targets=$(echo "$all_targets" | grep -vxF "$by_name_only")
  cmake --build build-fuzz -j "$(nproc)" --target nav4d_fuzzers
else
  echo "$all_targets" | grep -qx "$target" || { echo "fuzz.sh: no target '$target' (one of: all" $all_targets")" >&2; exit 2; }
  targets=$target
  cmake --build build-fuzz -j "$(nproc)" --target "fuzz_$target"
fi

data="${NAV4D_DATA_DIR:-../shared/data}"
# Small slices of the shared data (never committed): the first lines of a file of each kind.
slice() {  # slice TARGET FILE LINES
  local dir="build-fuzz/corpus/$1"
  [ -f "$2" ] && head -n "$3" "$2" > "$dir/shared-$(basename "$2")" || true
}
# A small binary file whole (an image cannot be cut at a line); none beyond -max_len.
whole() {  # whole TARGET FILE
  [ -f "$2" ] && [ "$(stat -c %s "$2")" -le 65536 ] && cp "$2" "build-fuzz/corpus/$1/shared-$(basename "$2")" || true
}
status=0
for t in $targets; do
  dir="build-fuzz/corpus/$t"
  rm -rf "build-fuzz/findings/$t"
  mkdir -p "$dir" "build-fuzz/findings/$t"
  cp -n fuzz/corpus/"$t"/* "$dir"/ 2>/dev/null || true
  case "$t" in
    asl_imu) slice "$t" "$data/euroc-v1-02-imu-window/real_data/mav0/imu0/data.csv" 40 ;;
    sensor_yaml) slice "$t" "$data/euroc-mh-01-motion/MachineHall01_reduced/cam1/sensor.yaml" 40 ;;
    indoor_trace) slice "$t" "$(ls "$data"/indoor-magnetic-xyz10-site2-f4/data/site2/F4/path_data_files/*.txt 2>/dev/null | head -1)" 60 ;;
    trajectory) slice "$t" "$data/euroc-mh-01-motion/evaluation/Ground_truth/EuRoC_left_cam/MH01_GT.txt" 20 ;;
    middlebury_calib) slice "$t" "$(ls "$data"/middlebury-2014-trainingQ/MiddEval3/trainingQ/*/calib.txt 2>/dev/null | head -1)" 20 ;;
    png) whole "$t" "$data/middlebury-v2/data/MiddV2/tsukuba/groundtruth.png" ;;  # an 8-bit disparity PNG, 2.4 KB
    npy) whole "$t" "$(ls -d "$data"/comma2k19-example/Example_1/*/40/global_pose/frame_times 2>/dev/null | head -1)" ;;  # 1 200 float64
    # broad_hdf5: none (an HDF5 file cannot be cut, and BROAD's trials are 3-4 MB).
  esac
  # libhdf5 allocates what a corrupt header asks for (4 GiB for an object header) and gives it back
  # at once: for it only the resident limit counts, not the size of one allocation.
  malloc_limit=2048
  [ "$t" = broad_hdf5 ] && malloc_limit=65536
  echo "== fuzz_$t for ${seconds} s ($(ls "$dir" | wc -l) seeds)"
  if ! (cd "build-fuzz/findings/$t" && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
        "../../fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb="$malloc_limit" -max_len=65536 \
        -print_final_stats=1 "../../corpus/$t" 2>&1 | tail -n 25); then
    status=1
  fi
  if ls "build-fuzz/findings/$t"/crash-* "build-fuzz/findings/$t"/leak-* "build-fuzz/findings/$t"/timeout-* \
       "build-fuzz/findings/$t"/oom-* >/dev/null 2>&1; then
    echo "fuzz.sh: fuzz_$t found an input that breaks it: build-fuzz/findings/$t/" >&2
    status=1
  fi
done
exit $status
