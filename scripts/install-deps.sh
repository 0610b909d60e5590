#!/usr/bin/env bash
# Installs every Debian package nav4d needs to build, test and benchmark.
# The README's Quick start and .ci/run both call this script; it is the only place
# where dependencies are listed. Safe to run again (apt-get skips what is installed).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev          # linear algebra (spacetime, imu)
  libcli11-dev           # command-line parsing (apps/nav4d)
  nlohmann-json3-dev     # summary.json, eval --json
  libyaml-cpp-dev        # ASL/EuRoC sensor.yaml
  libhdf5-dev            # BROAD .hdf5 trials
  libopencv-dev          # stereo: images, rectification, StereoSGBM baseline
  libpng-dev             # image: PNG files (not OpenCV's imgcodecs, which loads ~120 libraries)
  libgeographiclib-dev   # geo: WGS84 ECEF <-> geodetic <-> local ENU, normal gravity
  gpsbabel               # tests: GPX and KML outputs validated by an independent reader
  proj-data              # the EGM96 geoid grid (egm96_15.gtx) for nav4d run --geoid and its tests
  libabsl-dev            # perception: the 4D cloud's flat hash map (absl::flat_hash_map)
  libcairo2-dev fonts-dejavu-core  # viz: SVG, PDF and PNG pictures
  chromium               # report test: headless browser (tests/viz)
  pybind11-dev python3-dev python3-numpy  # the Python module nav4d (python/)
  python3-pytest         # tests/python, registered in ctest
  python3-matplotlib     # examples/python draw their figures (tested in ctest)
  libgtest-dev libgmock-dev libbenchmark-dev
  clang-format           # scripts/format.sh, checked by CI
  clang-14 libclang-rt-14-dev  # scripts/fuzz.sh: libFuzzer harnesses of the readers (fuzz/), run in CI
)

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
