#!/usr/bin/env bash
# The main job: install what is missing, build, run the paper's three cases in one process,
# draw their figures and print the comparison table. Results land in results/<case>/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
./build/src/programs/coop run scenarios/centralized.yaml scenarios/impedance.yaml \
  scenarios/decentralized.yaml --out results
# Debian's interpreter: it has python3-matplotlib, whatever else is first on PATH.
/usr/bin/python3 scripts/plot_run.py results/centralized results/impedance results/decentralized \
  --out results
echo "figures: results/<case>/*.png, results/comparison_world.png"
