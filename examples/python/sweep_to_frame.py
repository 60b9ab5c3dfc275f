"""A sweep from Python into a pandas (or polars) frame: psi_vel over the friction.

Needs the package (pip install ./tools/python) and pandas or polars.
"""

import swarm

cfg = swarm.Config()
cfg.set("duration", 120.0)
table = swarm.sweep(cfg, grid={"flocking.friction": [10, 20, 50]}, seeds=3)
try:
    df = table.to_pandas()
    print(df.groupby("flocking.friction")["psi_vel_mean"].agg(["mean", "std"]))
except ImportError:
    df = table.to_polars()
    print(df.group_by("flocking.friction").agg(df["psi_vel_mean"].mean()))
print(f"sweep directory: {table.dir}")
