#!/usr/bin/env bash
# Installs the Debian packages nav4d needs, then configures and builds it in build/ (Release).
# Extra arguments go to CMake's configure step, e.g. -DNAV4D_WERROR=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@"
cmake --build build -j "$(nproc)"
