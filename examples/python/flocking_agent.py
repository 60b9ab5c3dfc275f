#!/usr/bin/env python3
"""A swarm agent in Python on the agent helper (``swarm.agent``): the paper's controllers
(Virágh et al. 2014), flocking (Eq. 2-7) and target tracking (Eq. 8-10), as an agent
program of ``swarm run --agent-cmd 'python examples/python/flocking_agent.py'`` (or, on
another machine, ``python examples/python/flocking_agent.py --connect ...``).

The helper is our Rust agent with this controller in it (the hello, the sensor clock, the
neighbour table, the v_max cap, the modes, signals), so only the control law is here. It
computes what agent/src/flocking.rs, tracking.rs, pair.rs and sigmoid.rs compute, in the
same floating-point order (nalgebra's ``norm()`` is sqrt(0 + ((x x + y y) + z z))), so a
lockstep run with these agents writes the same trajectory.csv as one with ours. Needs the
package: ``pip install ./tools/python``. The protocol written out on the raw iceoryx2
bindings is examples/python/raw/flocking_agent.py.

Not for: the other controllers of agent.controller (boids, vasarhelyi2018).
"""

import math

import swarm.agent


def norm(v):
    return math.sqrt(0.0 + (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))


def unit_or_zero(v):
    n = norm(v)
    return (v[0] / n, v[1] / n, v[2] / n) if n > 0.0 and math.isfinite(n) else (0.0, 0.0, 0.0)


def saturate(v, v_max):
    n = norm(v)
    if n > v_max and n > 0.0:
        k = v_max / n
        return (v[0] * k, v[1] * k, v[2] * k)
    return v


def sigmoid_eq6(x, r, d):
    if x <= r:
        return 0.0
    if x >= r + d:
        return 1.0
    return 0.5 * (math.sin(math.pi / d * (x - r) - math.pi / 2.0) + 1.0)


class Paper:
    """The paper's controller for the run: flocking for scenario = "flocking" (or
    agent.controller = "flocking"), target tracking for "target" and "hover"."""

    def __init__(self, config):
        name = config["agent"]["controller"]
        if name == "paper":
            name = "flocking" if config["scenario"] == "flocking" else "tracking"
        if name not in ("flocking", "tracking"):
            raise ValueError(f"agent.controller = {name!r}: this agent has flocking and tracking")
        self.tracking = name == "tracking"
        f, t = config["flocking"], config["target"]
        self.v_flock, self.repulsion, self.r0 = f["v_flock"], f["repulsion"], f["r0"]
        self.friction, self.r_min, self.shill = f["friction"], f["r_min"], f["shill"]
        self.arena_size, self.wall_width = f["arena_size"], f["wall_width"]
        self.v0, self.r_com, self.r_trg, self.d = t["v0"], t["r_com"], t["r_trg"], t["transition"]
        self.dims = config["space"]["dims"]

    def pair_terms_eq3_eq4(self, x_i, v_i, xs, vs):
        """The sum over the neighbours (ascending id) of Eq. (3) + Eq. (4)."""
        sx = sy = sz = 0.0
        for x_j, v_j in zip(xs, vs):
            d = (x_j[0] - x_i[0], x_j[1] - x_i[1], x_j[2] - x_i[2])
            dist = norm(d)
            if dist > self.r0 or dist == 0.0:
                rep = (0.0, 0.0, 0.0)
            else:
                k = self.repulsion * (dist - self.r0) / dist
                rep = (d[0] * k, d[1] * k, d[2] * k)
            r = max(dist, self.r_min)
            k = self.friction / (r * r)
            sx += rep[0] + (v_j[0] - v_i[0]) * k
            sy += rep[1] + (v_j[1] - v_i[1]) * k
            sz += rep[2] + (v_j[2] - v_i[2]) * k
        return (sx, sy, sz)

    def flocking_eq7(self, x_i, v_i):
        u = unit_or_zero(v_i)
        spp = (u[0] * self.v_flock, u[1] * self.v_flock, u[2] * self.v_flock)
        # Eq. (5): the shill wall, the arena's centre at the origin.
        to_c = (-x_i[0], -x_i[1], -x_i[2])
        largest = max([0.0] + [abs(c) for c in x_i[: self.dims]])
        edge = self.arena_size / 2.0
        edge = edge if largest == 0.0 else edge * norm(x_i) / largest
        s = sigmoid_eq6(norm(to_c), edge, self.wall_width)
        if s == 0.0:
            return (spp[0] + 0.0, spp[1] + 0.0, spp[2] + 0.0)
        u, k = unit_or_zero(to_c), self.shill * s
        return tuple(spp[c] + (u[c] * self.v_flock - v_i[c]) * k for c in range(3))

    def tracking_eq8_eq9(self, x_i, x_trg, xs):
        com = list(x_i)
        for x in xs:
            com[0], com[1], com[2] = com[0] + x[0], com[1] + x[1], com[2] + x[2]
        n = 1.0 + len(xs)
        com = (com[0] / n, com[1] / n, com[2] / n)
        to_com = (com[0] - x_i[0], com[1] - x_i[1], com[2] - x_i[2])
        to_trg = (x_trg[0] - com[0], x_trg[1] - com[1], x_trg[2] - com[2])
        a = sigmoid_eq6(norm(to_com), self.r_com, self.d)
        b = sigmoid_eq6(norm(to_trg), self.r_trg, self.d)
        u, w = unit_or_zero(to_com), unit_or_zero(to_trg)
        return saturate(tuple((u[c] * a + w[c] * b) * self.v0 for c in range(3)), self.v0)

    def desired_velocity(self, own, neighbours):
        x_i, v_i = own.pos.tolist(), own.vel.tolist()
        xs, vs = neighbours.pos.tolist(), neighbours.vel.tolist()
        if self.tracking:
            a = self.tracking_eq8_eq9(x_i, own.target.tolist(), xs)
        else:
            a = self.flocking_eq7(x_i, v_i)
        p = self.pair_terms_eq3_eq4(x_i, v_i, xs, vs)
        return (a[0] + p[0], a[1] + p[1], a[2] + p[2])


if __name__ == "__main__":
    swarm.agent.run(Paper)
