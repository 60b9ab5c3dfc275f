#!/usr/bin/env python3
"""Reads a swarm run directory with the standard library only and prints what it holds.

usage: python3 examples/read_run.py RUN_DIR

summary.json is one JSON object (docs/DESIGN.md §7); metrics.csv has the header
t,psi_scal,psi_vel,min_dist,mean_nn_dist,collisions (distances empty with one agent);
aoi.csv is age_s,count per age that occurred, then possibly overflow,<count>.
"""
import csv
import json
import sys
from pathlib import Path

run = Path(sys.argv[1])
s = json.loads((run / "summary.json").read_text())
print(f"{s['status']} {s['engine']} run, {s['scenario']}, {s['agents']} agents, seed {s['seed']}")
print(f"  psi_scal mean {s['psi_scal_mean']}, psi_vel mean {s['psi_vel_mean']} (t >= {s['steady_after']} s)")
aoi = s.get("age_of_information_s")
if aoi:
    print(f"  age of information: mean {aoi['mean']:.3f} s, p99 {aoi['p99']} s over {aoi['count']} messages")

rows = list(csv.DictReader(open(run / "metrics.csv")))
psi = [float(r["psi_scal"]) for r in rows]
print(f"  metrics.csv: {len(rows)} rows, t = {rows[0]['t']} .. {rows[-1]['t']} s, "
      f"psi_scal min {min(psi):.3f} max {max(psi):.3f}, collisions {rows[-1]['collisions']}")

ages = [(r["age_s"], int(r["count"])) for r in csv.DictReader(open(run / "aoi.csv"))]
common = max(ages, key=lambda a: a[1]) if ages else None
if common:
    print(f"  aoi.csv: {len(ages)} distinct ages, the most common {common[0]} s ({common[1]} messages)")
