#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz with clang in build-fuzz/ and fuzzes each for a
# bounded time, one after another (docs/fuzzing.md). Exits nonzero on any crash, sanitizer report,
# leak, out-of-memory or timeout, naming the target and the saved input.
set -euo pipefail
cd "$(dirname "$0")/.."

all_targets="scenario arm_file profiles experiment wire"

usage() {
  cat <<USAGE
usage: scripts/fuzz.sh [--seconds N] [--targets "a b"] [--build-only] [--help]

Configures build-fuzz/ with clang++ (-DCOOP_FUZZ=ON: ASan, UBSan, libFuzzer), builds the fuzz
targets and runs each for N seconds (-max_total_time), one after another, on a working corpus in
build-fuzz/work/<target>/corpus (seeded from the shipped files, tests/fuzz/corpus/<target> and
tests/fuzz/regressions/<target>; kept between runs). Prints executions, exec/s, coverage and
corpus size per target. A failing input is saved in build-fuzz/work/<target>/artifacts/.

  --seconds N      fuzzing time per target (default 60)
  --targets LIST   targets to run, space or comma separated (default: $all_targets)
  --build-only     configure and build, do not fuzz
  --help           this text

Environment: CXX (default clang++), FUZZ_ARGS (extra libFuzzer flags, e.g. "-dict=...").
USAGE
}

seconds=60
targets="$all_targets"
build_only=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --seconds)
      [[ $# -ge 2 && "$2" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz.sh: error: --seconds needs a positive whole number" >&2; exit 2; }
      seconds="$2"; shift 2 ;;
    --targets)
      [[ $# -ge 2 ]] || { echo "fuzz.sh: error: --targets needs a list" >&2; exit 2; }
      targets="${2//,/ }"; shift 2 ;;
    --build-only) build_only=1; shift ;;
    --help|-h) usage; exit 0 ;;
    *) echo "fuzz.sh: error: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
for t in $targets; do
  [[ " $all_targets " == *" $t "* ]] || { echo "fuzz.sh: error: unknown target '$t' (targets: $all_targets)" >&2; exit 2; }
done

# The shipped files each target is seeded with.
seeds_of() {
  case "$1" in
    scenario) ls scenarios/*.yaml ;;
    arm_file) ls scenarios/arms/*.yaml ;;
    profiles) ls profiles/*.xml ;;
    experiment) ls experiments/*.yaml ;;
    wire) ;;
  esac
}

build=build-fuzz
cxx="${CXX:-clang++}"
command -v "$cxx" >/dev/null || { echo "fuzz.sh: error: $cxx not found (apt-get install clang libclang-rt-14-dev)" >&2; exit 1; }
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$cxx" \
  -DCOOP_FUZZ=ON -DCOOP_BUILD_TESTS=OFF -DCOOP_BUILD_BENCHMARKS=OFF >/dev/null
binaries=""
for t in $targets; do binaries+=" fuzz_$t"; done
# shellcheck disable=SC2086
cmake --build "$build" -j"$(nproc)" --target $binaries
[[ $build_only -eq 1 ]] && exit 0

# The value of a libFuzzer "stat::<name>: value" line, or of "<name>: value" in its last status line.
stat() { grep -o "stat::$1: *[0-9]*" "$2" | tail -1 | grep -o '[0-9]*$' || echo "?"; }
status_field() { grep -E '^#[0-9]+' "$2" | tail -1 | grep -oE "$1: *[0-9/]+[KMG]?b?" | awk '{print $2}' || echo "?"; }

failed=0
summary=""
for t in $targets; do
  work="$build/work/$t"
  mkdir -p "$work/corpus" "$work/artifacts"
  for f in $(seeds_of "$t"); do cp -n "$f" "$work/corpus/seed_$(basename "$f")"; done
  for f in $(find "tests/fuzz/corpus/$t" -type f ! -name '.*'); do cp -n "$f" "$work/corpus/"; done
  for f in $(find "tests/fuzz/regressions/$t" -type f ! -name '.*'); do
    cp -n "$f" "$work/corpus/regression_$(basename "$f")"
  done
  rm -f "$work"/artifacts/*
  log="$work/fuzz.log"
  echo "fuzz.sh: fuzz_$t for ${seconds} s (log: $log)"
  set +e
  # Run inside the work directory: anything a fuzzed input makes a loader write lands there.
  # shellcheck disable=SC2086
  (cd "$work" && "../../tests/fuzz/fuzz_$t" corpus -max_total_time="$seconds" -print_final_stats=1 \
     -timeout=10 -rss_limit_mb=2048 -artifact_prefix=artifacts/ ${FUZZ_ARGS:-}) >"$log" 2>&1
  rc=$?
  set -e
  line=$(printf '%-10s executions %-9s exec/s %-6s cov %-5s ft %-6s corpus %s' "$t" \
    "$(stat number_of_executed_units "$log")" "$(stat average_exec_per_sec "$log")" \
    "$(status_field cov "$log")" "$(status_field ft "$log")" "$(status_field corp "$log")")
  summary+="$line"$'\n'
  echo "$line"
  if [[ $rc -ne 0 ]]; then
    failed=1
    saved=$(find "$work/artifacts" -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | head -1)
    echo "fuzz.sh: FAILED: fuzz_$t (libFuzzer exit $rc); input: ${saved:-none saved}" >&2
    grep -E "ERROR|SUMMARY|fuzz finding|runtime error|terminate called|what\(\)" "$log" | head -8 >&2 || true
    echo "  reproduce: $build/tests/fuzz/fuzz_$t ${saved:-<input>}" >&2
  fi
done
echo "fuzz.sh: summary (${seconds} s per target)"
printf '%s' "$summary"
exit $failed
