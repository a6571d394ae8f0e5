#!/usr/bin/env bash
# The test command: install what is missing, build with warnings as errors, run every test
# (the slow paper-case tests included).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test  # with the fuzzing pass's compiler
bash scripts/build.sh -DCOOP_WARNINGS_AS_ERRORS=ON
# -LE engine: the test on a real Docker engine (scripts/test_containers.sh) runs apart.
# No retries: every test passes at its first run on both Fast DDS versions, and a test that does
# not is a defect to find (docs/fastdds_versions.md, The test runs and their times).
# --timeout 300: no test takes a tenth of that (the slowest, about 20 s); a hung one is killed
# and printed instead of holding the run until CI gives up on it.
ctest --test-dir build -j"$(nproc)" --output-on-failure --timeout 300 -LE engine
# A short fuzzing pass (docs/fuzzing.md): the clang build in build-fuzz/, 10 s per target. The
# seeds and regressions also replay in the ctest run above (label fuzz), with or without clang.
bash scripts/fuzz.sh --seconds 10
