#!/usr/bin/env bash
# Configures and builds coop-dds in build/ (Release). Extra arguments go to CMake's configure
# step, e.g. scripts/build.sh -DCOOP_WARNINGS_AS_ERRORS=ON.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build build -j"$(nproc)"
