#!/usr/bin/env python3
"""One estimator for two simulators: robotsim's runs and ours, side by side.

Reads the true trajectories of runs of either simulator, sampled every 0.1 s, and
computes the same statistics for each run:

* robotsim (github.com/csviragh/robotsim, built outside this repository, see
  README.md): a run's output directory (or the directory holding its ``out/``) with
  ``posandvel.dat`` (``SaveTrajectories=true``): one row per 10 ms step,
  ``time_s`` then ``x y z vx vy vz`` of every agent in cm and cm/s, tab-separated,
  ``#`` comments. The rows whose time is a multiple of 0.1 s are taken. robotsim places
  its agents again in its first step, so its ``t = 0`` row holds a placement that is
  never flown; the reader takes the ``t = 0.01`` row (the real start, at rest) as the
  sample at t = 0.
* ours: a run directory with ``trajectory.csv`` (``t,agent,x,y,z,vx,vy,vz``, m and m/s,
  one row per agent every ``record.interval``, 0.1 s by default).

Per run, over the samples with t >= --steady (60 s; t = 60 included, as our recorder
does) unless noted:

* mean speed (mean over agents and samples of |v_i|; our ``psi_vel_mean``);
* polarization, |sum_i v_i/|v_i|| / N;
* velocity correlation over all pairs, the mean over i < j of v_i.v_j/(|v_i||v_j|)
  (our psi_scal; an agent at rest counts 0 in each of its pairs);
* velocity correlation within clusters: the same over the pairs in a common cluster,
  clusters being single-linkage with links at distance <= --link-range (45.6668 m,
  robotsim's interaction range R_0 + R_0_Offset_Frict + V_Flock/Slope_Frict); a
  sample without such a pair adds no term;
* the largest cluster (agents) and the fraction of agents alone in theirs;
* the mean nearest-neighbour distance;
* the minimum pair distance: its time mean and its minimum over t >= 60 s, and its
  minimum over the whole run (every sample);
* collisions: onsets of a pair closer than --collision-distance (3 m) between two
  consecutive samples (a pair already close at the first sample is no onset), over the
  whole run and after the first --early s (onsets at t > 10 s);
* agent-time outside the arena: the fraction of agent-samples with |x| or |y| above
  --arena-half (m; the square of half side ArenaRadius).

Then prints a markdown table: per statistic, each group's mean +- sample standard
deviation over its runs and, for each group after the first,
z = (mean_g - mean_1) / sqrt(sd_1^2/n_1 + sd_g^2/n_g) (= sqrt((sd_1^2 + sd_g^2)/n) at
equal n).

Run (numpy only):

    python3 examples/robotsim/compare.py --arena-half 230 \\
        --label "robotsim" /work/rs-data/shipped-n10/seed* \\
        --label "ours" runs/robotsim/shipped-n10/*/

``--check`` also compares, per run, the estimator with what the simulator itself
wrote: for ours ``summary.json`` (``psi_scal_mean``, ``psi_vel_mean``,
``mean_nn_dist_mean``, ``min_dist_mean``, ``min_dist_min``, ``outside_frac_mean``, and
with the links at the run's ``radio.range`` ``vel_corr_cluster_mean``,
``largest_cluster_frac_mean``, ``isolated_frac_mean``; ``collisions``, counted by the
world every step, may exceed the estimator's count at 0.1 s); for robotsim its
``dist_between_units.dat`` (the whole-run minimum distance, every 10 ms) and
``collisions.dat``, when they were saved as ``timeline``. ``--per-run`` prints every
run's figures.

Not for: running either simulator (see run_ours.sh and README.md), robotsim's own
statistics files beyond the checks, or runs of other scenarios than flocking in an arena
(no target, no 3D arena test).
"""

import argparse
import json
import math
import os
import sys
import tomllib

import numpy as np

# robotsim's interaction range of its shipped flockingparams.dat (m):
# R_0 + R_0_Offset_Frict + V_Flock / Slope_Frict = 25.6668 + 10 + 4 / 0.4.
ROBOTSIM_RANGE = 45.6668

# (key, row label, format)
STATS = [
    ("speed", "mean speed (m/s)", "{:.3f}"),
    ("polarization", "polarization", "{:.3f}"),
    ("corr_all", "velocity correlation, all pairs (ψ_scal)", "{:.3f}"),
    ("corr_within", "velocity correlation within clusters", "{:.3f}"),
    ("largest", "largest cluster (agents)", "{:.2f}"),
    ("isolated", "isolated agents (fraction)", "{:.3f}"),
    ("nn", "mean NN distance (m)", "{:.2f}"),
    ("min_mean", "min pair distance, time mean (m)", "{:.2f}"),
    ("min_steady", "min pair distance, min over t ≥ 60 s (m)", "{:.2f}"),
    ("min_all", "min pair distance, whole run (m)", "{:.2f}"),
    ("coll_all", "collisions, whole run (pair onsets < 3 m)", "{:.1f}"),
    ("coll_late", "collisions after the first 10 s", "{:.1f}"),
    ("outside", "agent-time outside the arena (fraction)", "{:.4f}"),
]


def kind_of(d):
    """'ours', 'robotsim' or None, and the file to read."""
    if os.path.isfile(os.path.join(d, "trajectory.csv")):
        return "ours", os.path.join(d, "trajectory.csv")
    for sub in ("", "out"):
        p = os.path.join(d, sub, "posandvel.dat")
        if os.path.isfile(p):
            return "robotsim", p
    return None, None


def read_ours(path):
    """(t, pos, vel) of trajectory.csv: t (T,), pos and vel (T, N, 3) in m, m/s."""
    a = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    n = int(a[:, 1].max()) + 1
    if a.shape[0] % n:
        raise ValueError(f"{path}: {a.shape[0]} rows are not whole instants of {n} agents")
    a = a.reshape(-1, n, 8)
    if not (a[:, :, 1] == np.arange(n)).all():
        raise ValueError(f"{path}: agents not in order 0..{n - 1} at every instant")
    return a[:, 0, 0], a[:, :, 2:5], a[:, :, 5:8]


def read_robotsim(path, every=0.1):
    """(t, pos, vel) of posandvel.dat at every multiple of `every` s, in m and m/s; its
    t = 0 row (a placement robotsim replaces in its first step) is replaced by the row
    at t = 0.01, the state the run starts from."""
    kept, times, first_step = [], [], None
    with open(path) as f:
        for line in f:
            if not line.strip() or line.startswith("#"):
                continue
            t = float(line.split("\t", 1)[0])
            if first_step is None and t > 0:
                first_step = line
            k = t / every
            if abs(k - round(k)) < 1e-6:
                kept.append(line)
                times.append(round(k) * every)
    if times and times[0] == 0.0 and first_step is not None:
        kept[0] = first_step
    cols = len(kept[0].split())
    n = (cols - 1) // 6
    a = np.array(" ".join(kept).split(), dtype=float).reshape(len(kept), cols)
    xv = a[:, 1:].reshape(-1, n, 6) / 100.0
    return np.array(times), xv[:, :, 0:3], xv[:, :, 3:6]


def run_stats(t, pos, vel, arena_half, link_range, coll_dist, steady, early, chunk=500):
    """The statistics of one run (a dict keyed as STATS, plus 'largest_frac')."""
    T, n, _ = pos.shape
    iu = np.triu_indices(n, 1)
    speed = np.linalg.norm(vel, axis=2)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(speed[:, :, None] > 0, vel / speed[:, :, None], 0.0)
    st = t >= steady - 1e-9
    corr_all = np.empty(T)
    corr_within = np.full(T, np.nan)
    largest = np.empty(T)
    isolated = np.empty(T)
    nn = np.empty(T)
    dmin = np.empty(T)
    close = np.empty((T, len(iu[0])), dtype=bool)
    for a in range(0, T, chunk):
        b = min(T, a + chunk)
        c = np.einsum("tik,tjk->tij", u[a:b], u[a:b])
        cp = c[:, iu[0], iu[1]]
        corr_all[a:b] = cp.mean(axis=1)
        diff = pos[a:b, :, None, :] - pos[a:b, None, :, :]
        d = np.sqrt((diff * diff).sum(axis=3))
        dp = d[:, iu[0], iu[1]]
        dmin[a:b] = dp.min(axis=1)
        close[a:b] = dp < coll_dist
        dd = d.copy()
        dd[:, np.arange(n), np.arange(n)] = np.inf
        nn[a:b] = dd.min(axis=2).mean(axis=1)
        # Single-linkage clusters: the transitive closure of the link matrix, by squaring.
        r = (d <= link_range).astype(np.float32)
        for _ in range(max(1, math.ceil(math.log2(max(n, 2)))) + 1):
            r2 = (np.matmul(r, r) > 0).astype(np.float32)
            if np.array_equal(r2, r):
                break
            r = r2
        size = r.sum(axis=2)
        largest[a:b] = size.max(axis=1)
        isolated[a:b] = (size == 1).sum(axis=1) / n
        w = r[:, iu[0], iu[1]] > 0
        npairs = w.sum(axis=1)
        s = (cp * w).sum(axis=1)
        ok = npairs > 0
        corr_within[a:b][ok] = s[ok] / npairs[ok]
    pol = np.linalg.norm(u.sum(axis=1), axis=1) / n
    onset = close[1:] & ~close[:-1]
    onsets_at = onset.sum(axis=1)
    outside = (np.abs(pos[:, :, :2]) > arena_half).any(axis=2)
    cw = corr_within[st]
    cw = cw[~np.isnan(cw)]
    return {
        "speed": speed[st].mean(),
        "polarization": pol[st].mean(),
        "corr_all": corr_all[st].mean(),
        "corr_within": cw.mean() if cw.size else float("nan"),
        "largest": largest[st].mean(),
        "largest_frac": largest[st].mean() / n,
        "isolated": isolated[st].mean(),
        "nn": nn[st].mean(),
        "min_mean": dmin[st].mean(),
        "min_steady": dmin[st].min(),
        "min_all": dmin.min(),
        "coll_all": float(onsets_at.sum()),
        "coll_late": float(onsets_at[t[1:] > early + 1e-9].sum()),
        "outside": outside[st].mean(),
        "samples": T,
        "agents": n,
    }


def check_ours(d, args):
    """Estimator against the run's own summary.json; returns (key, ours, estimator) rows."""
    with open(os.path.join(d, "summary.json")) as f:
        summ = json.load(f)
    with open(os.path.join(d, "config.toml"), "rb") as f:
        cfg = tomllib.load(f)
    rc = cfg["radio"]["range"]
    steady = summ.get("steady_after", args.steady)
    t, pos, vel = read_ours(os.path.join(d, "trajectory.csv"))
    e = run_stats(t, pos, vel, args.arena_half, rc, args.collision_distance, steady, args.early)
    pairs = [
        ("psi_scal_mean", "corr_all"),
        ("psi_vel_mean", "speed"),
        ("mean_nn_dist_mean", "nn"),
        ("min_dist_mean", "min_mean"),
        ("min_dist_min", "min_all"),
        ("outside_frac_mean", "outside"),
        ("vel_corr_cluster_mean", "corr_within"),
        ("largest_cluster_frac_mean", "largest_frac"),
        ("isolated_frac_mean", "isolated"),
        ("collisions", "coll_all"),
    ]
    return [(k, summ.get(k), e[m]) for k, m in pairs]


def numeric_rows(path):
    """The numeric rows of one of robotsim's statistics files (it heads some with a line
    of column names that is no comment)."""
    with open(path) as f:
        rows = [ln for ln in f if ln[:1].isdigit() or ln[:1] == "-"]
    return np.array(" ".join(rows).split(), dtype=float).reshape(len(rows), -1)


def check_robotsim(path, e):
    """Estimator against robotsim's own timeline files next to posandvel.dat."""
    out = os.path.dirname(path)
    rows = []
    p = os.path.join(out, "dist_between_units.dat")
    if os.path.isfile(p):
        a = numeric_rows(p)
        a = a[a[:, 0] > 0.005]  # its t = 0 row is the replaced placement
        rows.append(("dist_between_units.dat min, whole run (m)", a[:, 3].min() / 100.0, e["min_all"]))
    p = os.path.join(out, "collisions.dat")
    if os.path.isfile(p):
        a = numeric_rows(p)
        rows.append(("collisions.dat, last value", a[-1, 1], e["coll_all"]))
    return rows


def fmt_z(m1, s1, n1, m2, s2, n2):
    if any(math.isnan(x) for x in (m1, m2)):
        return "–"
    se = math.sqrt((s1 * s1 / n1 if n1 > 1 else 0.0) + (s2 * s2 / n2 if n2 > 1 else 0.0))
    if se == 0.0:
        return "=" if m1 == m2 else ("+inf" if m2 > m1 else "-inf")
    return f"{(m2 - m1) / se:+.1f}"


def parse_groups(argv):
    """Splits `--label NAME dir...` groups off the other arguments."""
    rest, groups = [], []
    i = 0
    while i < len(argv):
        if argv[i] == "--label":
            if i + 1 >= len(argv):
                sys.exit("--label needs a name")
            groups.append((argv[i + 1], []))
            i += 2
        elif groups and not argv[i].startswith("--"):
            groups[-1][1].append(argv[i])
            i += 1
        else:
            rest.append(argv[i])
            if argv[i] in ("--arena-half", "--link-range", "--collision-distance", "--steady", "--early",
                           "--robotsim-every"):
                rest.append(argv[i + 1])
                i += 1
            i += 1
    return rest, groups


def main(argv):
    p = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0],
        epilog="groups: --label NAME DIR... [--label NAME DIR...]",
    )
    p.add_argument("--arena-half", type=float, required=True, help="half side of the square arena (m)")
    p.add_argument("--link-range", type=float, default=ROBOTSIM_RANGE, help="cluster link distance (m)")
    p.add_argument("--collision-distance", type=float, default=3.0)
    p.add_argument("--steady", type=float, default=60.0, help="time averages from this t (s)")
    p.add_argument("--early", type=float, default=10.0, help="collisions after this t (s)")
    p.add_argument("--robotsim-every", type=float, default=0.1,
                   help="sample robotsim's rows every this many s (0.01: every row)")
    p.add_argument("--per-run", action="store_true", help="print every run's figures")
    p.add_argument("--check", action="store_true", help="compare with each simulator's own figures")
    rest, groups = parse_groups(argv)
    args = p.parse_args(rest)
    if not groups or any(not dirs for _, dirs in groups):
        p.error("give at least one --label NAME DIR... group, each with run directories")

    results = []
    for name, dirs in groups:
        runs = []
        for d in dirs:
            kind, path = kind_of(d)
            if kind is None:
                sys.exit(f"{d}: neither trajectory.csv nor posandvel.dat")
            if kind == "ours":
                t, pos, vel = read_ours(path)
            else:
                t, pos, vel = read_robotsim(path, args.robotsim_every)
            e = run_stats(t, pos, vel, args.arena_half, args.link_range,
                          args.collision_distance, args.steady, args.early)
            runs.append(e)
            if args.per_run:
                print(f"{name} {d}: " + ", ".join(f"{k}={e[k]:.6g}" for k, _, _ in STATS), file=sys.stderr)
            if args.check:
                rows = check_ours(d, args) if kind == "ours" else check_robotsim(path, e)
                for k, own, est in rows:
                    diff = "" if own is None else f"  diff {est - own:+.3e}"
                    print(f"check {kind} {d}: {k}: own {own} estimator {est}{diff}", file=sys.stderr)
        results.append((name, runs))

    names = [g for g, _ in results]
    head = ["statistic"] + [f"{g} (n = {len(r)})" for g, r in results]
    head += [f"z({g} − {names[0]})" for g in names[1:]]
    print("| " + " | ".join(head) + " |")
    print("| " + " | ".join(["---"] * len(head)) + " |")
    for key, label, f in STATS:
        cells, ms = [label], []
        for _, runs in results:
            x = np.array([r[key] for r in runs], dtype=float)
            x = x[~np.isnan(x)]
            m = x.mean() if x.size else float("nan")
            s = x.std(ddof=1) if x.size > 1 else 0.0
            ms.append((m, s, max(x.size, 1)))
            cells.append("–" if math.isnan(m) else f"{f.format(m)} ± {f.format(s)}")
        for m, s, n in ms[1:]:
            cells.append(fmt_z(*ms[0], m, s, n))
        print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv[1:])
