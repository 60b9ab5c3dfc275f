#!/usr/bin/env python3
"""The effect of one model choice at a time: sweeps of ours against a baseline sweep.

Reads `swarm sweep` directories (each holds sweep.csv, whose columns before `seed` are
the varied keys, and per run `<cell>/seed=<s>/` with summary.json and metrics.csv; the
cell directory is `key=value,...` of the varied keys, or `base`). Groups every sweep's
completed runs by cell (every varied key but the seed), matches the cells of each
setting's sweep to the baseline's by their key=value pairs, and prints, per cell, for
the baseline and the setting:

* <psi_scal>, the run's steady-state mean velocity correlation (`psi_scal_mean`);
* collisions over the whole run (summary.json `collisions`, onsets counted by the world
  at every step);
* collisions after the first --early s (10 s): the total minus metrics.csv's cumulative
  `collisions` at its last row with t <= 10 s;
* the mean nearest-neighbour distance (`mean_nn_dist_mean`);

each as mean +- standard error over the cell's seeds (sample sd / sqrt(n)), and the
difference setting - baseline with z = delta / sqrt(se_b^2 + se_s^2). Then a summary
table: per setting and statistic the mean delta over the cells, the largest |delta| and
the largest |z|, with their cells. A run without a value (e.g. `psi_scal_mean` when the
run is shorter than record.steady_after) adds nothing to its cell.

Run (numpy only):

    swarm sweep scenarios/fig1-flocking.toml --vary flocking.friction=0,20 \\
        --vary agents=10 --seeds 3 --duration 100 --out runs/abl/base
    swarm sweep scenarios/fig1-flocking.toml --set clock.phase=sync \\
        --vary flocking.friction=0,20 --vary agents=10 --seeds 3 --duration 100 \\
        --out runs/abl/sync
    python3 examples/model-choices/ablation.py --baseline runs/abl/base \\
        --setting "clock.phase=sync" runs/abl/sync

Not for: running the sweeps, comparing with another simulator (examples/robotsim/
compare.py), or statistics that summary.json and metrics.csv do not hold.
"""

import argparse
import csv
import json
import math
import os
import sys

import numpy as np

# (key, label, format of a value)
STATS = [
    ("psi", "⟨ψ_scal⟩", "{:.3f}"),
    ("coll", "collisions", "{:.2f}"),
    ("coll_late", "collisions after 10 s", "{:.2f}"),
    ("nn", "mean NN distance (m)", "{:.2f}"),
]


def collisions_at(metrics_csv, t_max):
    """metrics.csv's cumulative `collisions` at its last row with t <= t_max (0 if none)."""
    with open(metrics_csv, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        it, ic = head.index("t"), head.index("collisions")
        value = 0
        for row in r:
            if float(row[it]) > t_max + 1e-9:
                break
            value = int(row[ic])
    return value


def run_values(d, early):
    """The statistics of one run directory."""
    with open(os.path.join(d, "summary.json")) as f:
        s = json.load(f)
    num = lambda x: float("nan") if x is None else float(x)
    total = s.get("collisions")
    late = float("nan")
    if total is not None:
        late = total - collisions_at(os.path.join(d, "metrics.csv"), early)
    return {
        "psi": num(s.get("psi_scal_mean")),
        "coll": num(total),
        "coll_late": float(late),
        "nn": num(s.get("mean_nn_dist_mean")),
    }


def read_sweep(sweep, early):
    """{cell: [run values]}, cells in grid order; a cell is a tuple of (key, value)."""
    path = os.path.join(sweep, "sweep.csv")
    if not os.path.isfile(path):
        sys.exit(f"{sweep}: no sweep.csv (a sweep not yet collected? rerun it without --shard)")
    with open(path, newline="") as f:
        r = csv.reader(f)
        head = next(r)
        keys = head[: head.index("seed")]
        rows = list(r)
    cells = {}
    for row in rows:
        rec = dict(zip(head, row))
        if rec["status"] != "completed":
            print(f"{sweep}: skipping a {rec['status']} run {row[: len(keys) + 1]}", file=sys.stderr)
            continue
        cell = tuple((k, rec[k]) for k in keys)
        name = ",".join(f"{k}={v}" for k, v in cell) or "base"
        d = os.path.join(sweep, name, f"seed={rec['seed']}")
        if not os.path.isdir(d):
            sys.exit(f"{d}: listed in sweep.csv but missing")
        cells.setdefault(cell, []).append(run_values(d, early))
    return cells


def mean_se(runs, key):
    x = np.array([r[key] for r in runs], dtype=float)
    x = x[~np.isnan(x)]
    if x.size == 0:
        return float("nan"), float("nan"), 0
    se = x.std(ddof=1) / math.sqrt(x.size) if x.size > 1 else 0.0
    return x.mean(), se, x.size


def delta_z(b, s):
    (mb, sb, nb), (ms, ss, ns) = b, s
    if nb == 0 or ns == 0:
        return float("nan"), float("nan")
    d = ms - mb
    se = math.hypot(sb, ss)
    if se == 0.0:
        return d, (0.0 if d == 0 else math.copysign(math.inf, d))
    return d, d / se


def cell_name(cell, common):
    """The cell's pairs without the keys that have one value everywhere."""
    parts = [f"{k}={v}" for k, v in cell if k not in common]
    return ", ".join(parts) or "(one cell)"


def fmt_ms(m, se, n, f):
    return "–" if n == 0 else f"{f.format(m)} ± {f.format(se)}"


def fmt_dz(d, z, f):
    if math.isnan(d):
        return "–"
    zs = "=" if z == 0.0 and d == 0 else f"{z:+.1f}"
    return f"{'+' if d >= 0 else ''}{f.format(d)} ({zs})"


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--baseline", required=True, help="the baseline sweep directory")
    p.add_argument("--setting", nargs=2, action="append", metavar=("NAME", "SWEEP"), required=True,
                   help="a setting's name and its sweep directory (repeatable)")
    p.add_argument("--early", type=float, default=10.0, help="collisions after this t (s)")
    args = p.parse_args(argv)

    base = read_sweep(args.baseline, args.early)
    keys_values = {}
    for cell in base:
        for k, v in cell:
            keys_values.setdefault(k, set()).add(v)
    common = {k for k, vs in keys_values.items() if len(vs) == 1}
    summary = []
    for name, sweep in args.setting:
        sett = read_sweep(sweep, args.early)
        by_pairs = {frozenset(c): runs for c, runs in sett.items()}
        print(f"\n**{name}** ({sweep} against {args.baseline}; mean ± s.e. over seeds; Δ (z))\n")
        head = ["cell", "seeds"]
        for _, label, _ in STATS:
            head += [f"{label}: baseline", "setting", "Δ (z)"]
        print("| " + " | ".join(head) + " |")
        print("| " + " | ".join(["---"] * len(head)) + " |")
        deltas = {k: [] for k, _, _ in STATS}
        missing = []
        for cell, bruns in base.items():
            sruns = by_pairs.get(frozenset(cell))
            if sruns is None:
                missing.append(cell_name(cell, common))
                continue
            row = [cell_name(cell, common), f"{len(bruns)}/{len(sruns)}"]
            for key, _, f in STATS:
                b, s = mean_se(bruns, key), mean_se(sruns, key)
                d, z = delta_z(b, s)
                row += [fmt_ms(*b, f), fmt_ms(*s, f), fmt_dz(d, z, f)]
                if not math.isnan(d):
                    deltas[key].append((d, z, row[0]))
            print("| " + " | ".join(row) + " |")
        if missing:
            print(f"\n(cells of the baseline without a match in {sweep}: {'; '.join(missing)})")
        summary.append((name, deltas))

    print("\n**Summary** (over the cells: the mean Δ, the largest |Δ| and the largest |z|)\n")
    print("| setting | statistic | cells | mean Δ | largest \\|Δ\\| (cell) | largest \\|z\\| (cell) |")
    print("| --- | --- | --- | --- | --- | --- |")
    for name, deltas in summary:
        for key, label, f in STATS:
            ds = deltas[key]
            if not ds:
                print(f"| {name} | {label} | 0 | – | – | – |")
                continue
            mean_d = sum(d for d, _, _ in ds) / len(ds)
            dmax = max(ds, key=lambda x: abs(x[0]))
            zmax = max(ds, key=lambda x: abs(x[1]))
            print(f"| {name} | {label} | {len(ds)} | {f.format(mean_d)} | "
                  f"{f.format(dmax[0])} ({dmax[2]}) | {zmax[1]:+.1f} ({zmax[2]}) |")


if __name__ == "__main__":
    main(sys.argv[1:])
