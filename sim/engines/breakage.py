"""The combined breakage criterion (Eq. 22) as an engine.

YADE breaks a bond by itself when its tension or shear alone reaches the limit set on the
CohFrictPhys (the fast path); ``BondBreakage`` adds the bending and twist terms. It runs from
a PyRunner labelled ``bond_breakage``. Its interval adapts: after each check the next one is
scheduled ``margin * (1 - u_max) / rate_max`` steps later, where u is the utilisation
max(sigma/sigma_c, tau/tau_c) and the rate is the fastest rise of u per step seen between
the last two checks, never more than ``max_interval_steps`` and never less than 1. A bond
whose load rises steadily is therefore checked before its utilisation can pass 1 by more
than ``margin * (1 - u)`` of the way left, and every step once it is close.
"""
from dataclasses import dataclass

import numpy as np

from base.validate import check_int, check_range

from barrier_builders import parallel_bond as pb

CRITERIA = ("sigma_max", "tau_max", "tension_native", "shear_native")
LOG_FIELDS = ("time_s", "iter", "bond", "component", "cable_id", "x_m", "y_m", "z_m",
              "criterion", "sigma_Pa", "tau_Pa")


@dataclass
class BreakLog:
    """Rows of LOG_FIELDS; criterion is an index into CRITERIA."""
    rows: list

    def as_array(self):
        return np.array(self.rows, dtype=float).reshape(-1, len(LOG_FIELDS))


class BondBreakage:
    """The combined criterion, checked on all intact bonds at an adaptive interval."""

    def __init__(self, placed, reader, max_interval_steps=20, margin=0.5, engine_label="bond_breakage"):
        check_int("breakage_max_interval_steps", max_interval_steps, lo=1)
        check_range("breakage_margin", margin, lo=0.0, hi=1.0, lo_open=True)
        self.placed = placed
        self.reader = reader
        self.max_interval = max_interval_steps
        self.margin = margin
        self.engine_label = engine_label
        self.log = BreakLog([])
        self.checks = 0
        self.bond_reads = 0
        self._last_iter = None
        self._last_u = None
        self.last_sigma_Pa = np.zeros(len(placed.bond_body_ids))   # Eq. 22 at the last check
        self.last_tau_Pa = np.zeros(len(placed.bond_body_ids))

    def state(self):
        return {"rows": list(self.log.rows), "checks": self.checks, "bond_reads": self.bond_reads,
                "last_iter": self._last_iter, "last_u": self._last_u,
                "last_sigma_Pa": self.last_sigma_Pa, "last_tau_Pa": self.last_tau_Pa}

    def restore(self, state):
        self.log.rows = list(state["rows"])
        self.checks, self.bond_reads = state["checks"], state["bond_reads"]
        self._last_iter, self._last_u = state["last_iter"], state["last_u"]
        self.last_sigma_Pa, self.last_tau_Pa = state["last_sigma_Pa"], state["last_tau_Pa"]

    def _record(self, O, bonds, criteria, sigma, tau):
        if len(bonds) == 0:
            return
        pos = 0.5 * np.array([tuple(O.bodies[int(a)].state.pos + O.bodies[int(b)].state.pos)
                              for a, b in self.placed.bond_body_ids[bonds]]).reshape(-1, 3)
        for k, b in enumerate(bonds):
            self.log.rows.append((O.time, O.iter, b, self.placed.component[b], self.placed.cable_id[b],
                                  *pos[k], criteria[k], sigma[k], tau[k]))

    def __call__(self):
        from yade import O
        self.checks += 1
        native = self.reader.take_gone()
        if len(native):
            sig, tau = self.last_sigma_Pa[native], self.last_tau_Pa[native]
            by_tension = sig / self.placed.sigma_c_Pa[native] >= tau / self.placed.tau_c_Pa[native]
            crit = np.where(by_tension, CRITERIA.index("tension_native"), CRITERIA.index("shear_native"))
            self._record(O, native, crit, sig, tau)
        idx, f_n, f_s, m_t, m_b = self.reader.read()
        self.bond_reads += len(idx)
        r = self.placed.bond_radius_m[idx]
        sigma, tau = pb.max_stresses(f_n, f_s, m_t, m_b, r)
        self.last_sigma_Pa[idx], self.last_tau_Pa[idx] = sigma, tau
        sig_c, tau_c = self.placed.sigma_c_Pa[idx], self.placed.tau_c_Pa[idx]
        which = pb.breaking(sigma, tau, sig_c, tau_c)
        broken = which > 0
        if np.any(broken):
            for a, b in self.placed.bond_body_ids[idx[broken]]:
                O.interactions.erase(int(a), int(b))
            self.reader.intact[idx[broken]] = False
            self._record(O, idx[broken], which[broken] - 1, sigma[broken], tau[broken])
        self._schedule(O, idx, pb.utilisation(sigma, tau, sig_c, tau_c))

    def _schedule(self, O, idx, u):
        full = np.zeros(len(self.placed.bond_body_ids))
        full[idx] = u
        interval = self.max_interval
        if self._last_u is not None and len(idx):
            steps = max(O.iter - self._last_iter, 1)
            rate = np.max((full[idx] - self._last_u[idx]) / steps)
            if rate > 0:
                room = max(1.0 - np.max(full[idx]), 0.0)
                interval = int(np.clip(np.floor(self.margin * room / rate), 1, self.max_interval))
        self._last_u, self._last_iter = full, O.iter
        O.labeledEngine(self.engine_label).iterPeriod = interval
