#!/usr/bin/env bash
# The main job: install what is missing, build, and run the paper's three cases distributed over
# Fast DDS (`coop launch`: a simulator, a controller per arm and a recorder, each its own
# process, lockstep over shared memory). Then the in-process reference (`coop run`) of the same
# cases, a check that both wrote the same numbers, the figures and the comparison table.
# Results land in results/<case>/ (distributed) and results/reference/<case>/ (in process).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
coop=./build/src/programs/coop
cases=(centralized impedance decentralized)
for c in "${cases[@]}"; do
  "$coop" launch "scenarios/$c.yaml" --out "results/$c"
done
scenarios=()
for c in "${cases[@]}"; do scenarios+=("scenarios/$c.yaml"); done
"$coop" run "${scenarios[@]}" --out results/reference --quiet >/dev/null
for c in "${cases[@]}"; do
  if cmp -s "results/$c/timeseries.csv" "results/reference/$c/timeseries.csv"; then
    echo "$c: the distributed run's time series is bit-identical to the in-process reference"
  else
    echo "$c: the distributed run differs from the in-process reference" >&2
    exit 1
  fi
done
# Debian's interpreter: it has python3-matplotlib, whatever else is first on PATH.
/usr/bin/python3 scripts/plot_run.py "${cases[@]/#/results/}" --out results
"$coop" summary "${cases[@]/#/results/}"
echo "figures: results/<case>/*.png, results/comparison_world.png"
