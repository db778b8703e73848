"""Reading bond forces in bulk, and the combined breakage criterion (Eq. 22) as an engine.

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

from . import parallel_bond as pb

CRITERIA = ("sigma_max", "tau_max", "tension_native", "shear_native")
LOG_FIELDS = ("time_s", "iter", "bond", "component", "cable_id", "x_m", "y_m", "z_m",
              "criterion", "sigma_Pa", "tau_Pa")


class BondReader:
    """Forces and moments of a placed net's intact bonds, gathered in one pass."""

    def __init__(self, placed):
        from yade import O
        self.placed = placed
        self.interactions = [O.interactions[int(a), int(b)] for a, b in placed.bond_body_ids]
        self.intact = np.ones(len(self.interactions), dtype=bool)
        self.gone = []      # broken by YADE itself, not yet logged (``take_gone``)

    def refresh_intact(self):
        """Mark the bonds that YADE broke since the last call: erased (tension, the wire's
        curve), or with their cohesion broken by the shear limit, which leaves a frictional
        contact for as long as the nodes stay nearer than the bond's length: it is erased
        here, a broken bond is gone for good. They wait in ``gone`` for ``take_gone``."""
        from yade import O
        idx = np.flatnonzero(self.intact)
        inter = self.interactions
        if self.placed.law == "wire":
            gone = [k for k in idx if not inter[k].isReal]
        else:
            gone = [k for k in idx if not inter[k].isReal or inter[k].phys.cohesionBroken]
        for k in gone:
            if inter[k].isReal:
                a, b = self.placed.bond_body_ids[k]
                O.interactions.erase(int(a), int(b))
        self.intact[gone] = False
        self.gone.extend(int(k) for k in gone)

    def take_gone(self):
        """Indices of the bonds YADE broke since the last call (each returned once)."""
        self.refresh_intact()
        out, self.gone = np.array(self.gone, dtype=np.int64), []
        return out

    def read(self):
        """(indices, F_n, |F_s|, |M_twist|, |M_bend|) of the intact bonds; F_n < 0 in tension."""
        idx, f_n, f_s, _, m_t, m_b = self.read_all()
        return idx, f_n, np.linalg.norm(f_s, axis=1), m_t, m_b

    def read_all(self):
        """One pass over the intact bonds: (indices, F_n [N], shear force vectors (k, 3) [N],
        normal force vectors (k, 3) [N], |M_twist|, |M_bend| [N m]); the force on body 2 is
        the normal plus the shear vector."""
        idx = np.flatnonzero(self.intact)
        inter = self.interactions
        moments = self.placed.law != "wire"     # WirePhys carries no moments
        rows = []
        for k in idx:                           # index Vector3s: unpacking them is 10x slower
            i = inter[k]
            p, n = i.phys, i.geom.normal
            fn, fs = p.normalForce, p.shearForce
            rows.append((fn[0], fn[1], fn[2], fs[0], fs[1], fs[2], n[0], n[1], n[2],
                         p.moment_twist.norm() if moments else 0.0,
                         p.moment_bending.norm() if moments else 0.0))
        a = np.array(rows, dtype=float).reshape(-1, 11)
        f_n = np.einsum("ij,ij->i", a[:, 0:3], a[:, 6:9])
        return idx, f_n, a[:, 3:6], a[:, 0:3], a[:, 9], a[:, 10]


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
        self._last_sigma = np.zeros(len(placed.bond_body_ids))
        self._last_tau = np.zeros(len(placed.bond_body_ids))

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
            sig, tau = self._last_sigma[native], self._last_tau[native]
            by_tension = sig / self.placed.sigma_c_Pa[native] >= tau / self.placed.tau_c_Pa[native]
            crit = np.where(by_tension, CRITERIA.index("tension_native"), CRITERIA.index("shear_native"))
            self._record(O, native, crit, sig, tau)
        idx, f_n, f_s, m_t, m_b = self.reader.read()
        self.bond_reads += len(idx)
        r = self.placed.bond_radius_m[idx]
        sigma, tau = pb.max_stresses(f_n, f_s, m_t, m_b, r)
        self._last_sigma[idx], self._last_tau[idx] = sigma, tau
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
