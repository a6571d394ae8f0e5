#!/usr/bin/env bash
# The test command: install what is missing, build with warnings as errors, run every test
# (the slow paper-case tests included).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh -DCOOP_WARNINGS_AS_ERRORS=ON
# -LE engine: the test on a real Docker engine (scripts/test_containers.sh) runs apart.
ctest --test-dir build -j"$(nproc)" --output-on-failure -LE engine
