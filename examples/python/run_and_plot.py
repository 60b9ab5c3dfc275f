"""One run from Python, plotted: the trajectories and psi_vel of the Fig. 1 preset.

Needs the package (pip install ./tools/python) and matplotlib. Writes run.png.
"""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import swarm  # noqa: E402

cfg = swarm.Config.preset("fig1-flocking")
cfg.set("duration", 120.0)
r = swarm.run(cfg)
fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
a.plot(r.x[:, :, 0], r.x[:, :, 1], lw=0.5)
a.set_aspect("equal")
a.set_xlabel("x (m)")
a.set_ylabel("y (m)")
b.plot(r.metrics["t"], r.metrics["psi_vel"])
b.set_xlabel("t (s)")
b.set_ylabel("psi_vel (m/s)")
fig.tight_layout()
fig.savefig("run.png")
print(f"run.png: {r.x.shape[1]} agents, {r.t.shape[0]} instants, from {r.run_dir}")
