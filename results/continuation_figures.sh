#!/usr/bin/env bash
# Regenerates the continuation figures of README.md and results/README.md (about 1 minute).
set -euo pipefail
cd "$(dirname "$0")/.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# cfdyn never overwrites a file it did not make in this run: the old figures go first
rm -f results/continuation_{sdof,gear,duffing,gear_pd}.png results/limit_curves_k_n1.png \
    results/limit_curve_{T2,e_r}.png results/map_grazing.png
sdof=(--model sdof --set zeta=0.02 --set kappa= --set psi=)
cfdyn bifurcation "${sdof[@]}" --start 0.4 --stop 0.8 --points 41 --transient 300 --record 20 \
    --out "$tmp/sdof.h5" --plot "$tmp/sdof_sweep.png" -q
cfdyn continue "${sdof[@]}" --start 0.4 --stop 0.8 --over "$tmp/sdof.h5" \
    --plot results/continuation_sdof.png
cfdyn bifurcation --param omega_h --out "$tmp/gear.h5" --plot "$tmp/gear_sweep.png" -q
cfdyn continue --over "$tmp/gear.h5" --plot results/continuation_gear.png
cfdyn continue --model duffing --param gamma --start 0.25 --stop 0.2925 --switch \
    --plot results/continuation_duffing.png
# a gear where stability changes: half the paper's damping, twice its error (results/README.md)
pd=(--set c_m=1250 --set c_x1=1130 --set c_y1=1055 --set c_x2=8000 --set c_y2=7750 --set e_r=1e-5)
cfdyn bifurcation "${pd[@]}" --start 1.22 --stop 1.25 --points 61 --out "$tmp/pd.h5" \
    --plot "$tmp/pd_sweep.png" -q
cfdyn continue "${pd[@]}" --start 1.22 --stop 1.25 --switch --over "$tmp/pd.h5" \
    --plot results/continuation_gear_pd.png
# limit curves: the reverse-contact grazing followed in k (Fig. 9 as curves), in T2 and in e_r
cfdyn limit --method grazing --over k=0:0.3:31 --over n1=1,2,3 --plot results/limit_curves_k_n1.png
cfdyn limit --method grazing --over T2=100:1500:15 --plot results/limit_curve_T2.png
cfdyn limit --method grazing --over e_r=1e-6:2e-5:20 --plot results/limit_curve_e_r.png
# the regime map with the exact grazing curves over it
cfdyn map --x omega_h=0.1:1.2:34 --y k=0:0.3:7 --grazing --out "$tmp/map.h5" \
    --plot results/map_grazing.png -q
# the hysteresis region of the light-damping sdof pair: both folds followed in zeta to the cusp
cfdyn continue "${sdof[@]}" --start 0.35 --stop 0.9 --follow zeta=0.02:0.2:37 \
    --plot "$tmp/sdof_branch.png"
cp "$tmp/sdof_branch_folds.png" results/folds_sdof_zeta.png
