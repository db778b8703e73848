"""The drag's response to each body's own velocity, applied by YADE at every step
(``Coupling.drag_response = "per_step"``).

The exchange computes F_i = c_i (U_i - u_i) at the velocity u_i it read. Held over the
interval, that force ignores how the body's velocity changes within it: a free body's slip
overshoots beyond tau_p (``coupling.drag.relaxation_time_s``), and a net's modes whose period
lies between one and two intervals grow at about 0.3 / tau_p at any interval from 3 steps
(``studies.held_drag``). Here the part of the drag that answers the velocity, -b_i (u - u_i)
with b_i the drag's response along the slip (V_p (k + Re_p dk/dRe_p),
``coupling.exchange``'s ``with_response``), is applied every step by YADE's LinearDragEngine
(F = -6 pi nu r u, in C++), and the exchange holds F_i + b_i u_i. There is one engine per
level of nu = b / (6 pi r), the levels LEVEL_RATIO apart, so each body's b is within
LEVEL_RATIO^(1/2) of its own; a body's slip then relaxes as exp(-t b / m) to within that
factor, at any interval. A body whose response over an interval, b dt_c / m, is below
MIN_RESPONSE keeps the held drag alone (a net mode it pumps grows by under 0.3 MIN_RESPONSE
an interval); one above the top level is held at the top level's b.

The fluid was handed minus the exchanged drag for its step. What the per-step part gave a
body beyond it over the interval, -b_i sum_k (u_k - u_i) dt, goes to the fluid with the
opposite sign at the next exchange (``reaction_on_fluid_N``, spread over the body's cells
then): the momentum exchanged balances an interval late. The engine reads at step k the
velocity that moved the body at step k - 1, so the sum over the interval's steps is the
displacement between the steps before the two exchanges, (x' - x) - dt (u' - u), with x, u
read at one exchange and x', u' at the next.
"""
import math

import numpy as np

LEVEL_RATIO = math.sqrt(2.0)
MIN_RESPONSE = 0.01
LABEL = "drag_response_{}"


def response_levels(top_nu, bottom_nu):
    """(top_nu, count): levels top_nu LEVEL_RATIO^-k, k = 0..count-1, reaching bottom_nu."""
    count = 1 + max(0, math.ceil(math.log(top_nu / bottom_nu) / math.log(LEVEL_RATIO)))
    return top_nu, count


def level_of(nu, top_nu, count):
    """Each body's level index (nearest in ln nu, the top one for nu above it), or -1 below
    the last level's half-step."""
    k = np.maximum(np.rint(np.log(top_nu / np.asarray(nu, float)) / math.log(LEVEL_RATIO)), 0)
    return np.where(k < count, k, -1).astype(np.int64)


class DragResponse:
    """The levels' engines and what the exchange needs to hold the rest of the drag."""

    def __init__(self, top_nu, count, interval_steps):
        self.top_nu, self.count, self.interval_steps = top_nu, count, interval_steps
        self.last = None     # (ids, positions, velocities, b applied) at the last exchange

    def level_nu(self):
        return self.top_nu * LEVEL_RATIO ** -np.arange(self.count)

    def engines(self):
        """The LinearDragEngines, one per level (no bodies until the first exchange)."""
        from yade import LinearDragEngine
        return [LinearDragEngine(nu=float(nu), ids=[], label=LABEL.format(k))
                for k, nu in enumerate(self.level_nu())]

    def reaction_on_fluid_N(self, ids, positions_m, velocities_m_s, dt_s):
        """(len(ids), 3): minus the force the per-step part gave each body beyond its exchanged
        drag over the last interval, for the fluid's coming step (0 for bodies new since)."""
        out = np.zeros((len(ids), 3))
        if self.last is None:
            return out
        last_ids, x0, u0, b = self.last
        common, now, then = np.intersect1d(ids, last_ids, assume_unique=True, return_indices=True)
        if not len(common):
            return out
        interval_s = self.interval_steps * dt_s
        moved = (positions_m[now] - x0[then]) - dt_s * (velocities_m_s[now] - u0[then])
        out[now] = b[then, None] * (moved - interval_s * u0[then]) / interval_s
        return out

    def hold(self, ids, radii_m, masses_kg, velocities_m_s, response_kg_s, positions_m, dt_s):
        """Put each body on its level's engine; returns b applied per body [kg/s] (0 where the
        drag stays held alone), the exchange then holds F + b u."""
        from yade import O
        nu = np.asarray(response_kg_s, float) / (6.0 * math.pi * np.asarray(radii_m, float))
        enough = response_kg_s * self.interval_steps * dt_s >= MIN_RESPONSE * masses_kg
        level = level_of(np.where(nu > 0, nu, self.top_nu), self.top_nu, self.count)
        level = np.where(enough & (nu > 0), level, -1)
        nus = self.level_nu()
        applied = np.where(level >= 0, 6.0 * math.pi * radii_m * nus[np.maximum(level, 0)], 0.0)
        for k in range(self.count):
            O.labeledEngine(LABEL.format(k)).ids = ids[level == k].tolist()
        self.last = (np.asarray(ids).copy(), np.asarray(positions_m, float).copy(),
                     np.asarray(velocities_m_s, float).copy(), applied)
        return applied

    def state(self):
        return {"last": self.last}

    def restore(self, state):
        self.last = state["last"]
