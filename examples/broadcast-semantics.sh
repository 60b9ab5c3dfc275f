#!/usr/bin/env bash
# The paper's synchronous model (radio.broadcast_at = sense: each robot's fix leaves at
# its sensing instant) against a robot that broadcasts after it computes (command), with
# synchronous clocks and no radio delay, in the hovering state at C_frict = 80 m².
# Prints, per semantics, the mean age of information and psi_vel from sweep.csv.
set -euo pipefail
out=${1:-runs/example-broadcast-semantics}
./target/release/swarm sweep scenarios/fig3-hovering-state.toml \
  --set clock.phase=sync --set radio.delay=0 --set flocking.friction=80 \
  --vary radio.broadcast_at=sense,command --seeds 3 --set record.interval=0 \
  --out "$out"
python3 - "$out/sweep.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for at in ("sense", "command"):
    r = [x for x in rows if x["radio.broadcast_at"] == at and x["status"] == "completed"]
    age = sum(float(x["aoi_mean_s"]) for x in r) / len(r)
    psi = sum(float(x["psi_vel_mean"]) for x in r) / len(r)
    print(f"broadcast_at = {at:7}  mean age of information {age:.3f} s  psi_vel {psi:.4f} m/s  ({len(r)} runs)")
PY
