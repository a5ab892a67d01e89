#!/usr/bin/env bash
# Regenerates the continuation figures of README.md and results/README.md (about 1 minute).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
sdof=(--model sdof --set zeta=0.02 --set kappa= --set psi=)
cfdyn bifurcation "${sdof[@]}" --start 0.4 --stop 0.8 --points 41 --transient 300 --record 20 \
    --out "$tmp/sdof.h5" --plot "$tmp/sdof_sweep.png" -q
cfdyn continue "${sdof[@]}" --start 0.4 --stop 0.8 --over "$tmp/sdof.h5" \
    --plot results/continuation_sdof.png
cfdyn bifurcation --param omega_h --out "$tmp/gear.h5" --plot "$tmp/gear_sweep.png" -q
cfdyn continue --over "$tmp/gear.h5" --plot results/continuation_gear.png
cfdyn continue --model duffing --param gamma --start 0.25 --stop 0.2925 --switch \
    --plot results/continuation_duffing.png
