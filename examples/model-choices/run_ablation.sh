#!/usr/bin/env bash
# The ablation of the model's open choices (docs/EXPERIMENTS.md, *The model's open
# choices*): the Fig. 1 grid (N 10/20 x C_frict 0-160 x t_del 0/1 x noise on/off, 10
# seeds per cell, 600 s) once with every key at its default and once per choice with that
# one key switched, then the table of each choice against the baseline.
#   examples/model-choices/run_ablation.sh [OUT]     (OUT defaults to runs/ablation)
# Each sweep is 560 in-process runs, about a minute on two cores. Rerunning with the same
# OUT resumes (finished runs are kept).
# Not for: the 2018 model's choices (examples/robotsim/ compares those with robotsim).
set -euo pipefail
SWARM=${SWARM:-./target/release/swarm}
OUT=${1:-runs/ablation}
GRID=(scenarios/fig1-flocking.toml
  --vary robot.outer_noise,robot.gps_sigma=0.2:0.005,0:0
  --vary radio.delay=0,1
  --vary flocking.friction=0,5,10,20,40,80,160
  --vary agents=10,20 --seeds 10 -q)
sweep() { # name, extra --set options
  local name=$1; shift
  "$SWARM" sweep "${GRID[@]}" "$@" --out "$OUT/$name"
}
sweep base
sweep init-rest --set init.velocity=rest
sweep message-independent --set radio.message_error=independent
sweep gps-tick --set robot.gps_update=tick
sweep gps-zero --set robot.gps_start=zero
sweep range-current --set radio.range_test=current
sweep phase-sync --set clock.phase=sync
sweep robotsim-like --set init.velocity=rest --set radio.message_error=independent \
  --set robot.gps_update=tick --set robot.gps_start=zero --set radio.range_test=current \
  --set clock.phase=sync
PY=${PYTHON:-python3}
"$PY" examples/model-choices/ablation.py --baseline "$OUT/base" \
  --setting "init.velocity = rest" "$OUT/init-rest" \
  --setting "radio.message_error = independent" "$OUT/message-independent" \
  --setting "robot.gps_update = tick" "$OUT/gps-tick" \
  --setting "robot.gps_start = zero" "$OUT/gps-zero" \
  --setting "radio.range_test = current" "$OUT/range-current" \
  --setting "clock.phase = sync" "$OUT/phase-sync" \
  --setting "all of robotsim's choices" "$OUT/robotsim-like"
