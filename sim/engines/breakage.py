"""The combined breakage criterion (Eq. 22) as an engine.

YADE breaks a bond by itself when its tension or shear alone reaches the limit set on the
CohFrictPhys (the fast path); ``BondBreakage`` adds the bending and twist terms. It runs from
a PyRunner labelled ``bond_breakage`` and checks each bond on its own schedule: after a bond
is read, its next check is ``margin * (1 - u) / rate`` steps later, where u is its
utilisation max(sigma/sigma_c, tau/tau_c) and the rate is the fastest rise of u per step that
any bond showed between its last two reads, never more than ``max_interval_steps`` and never
less than 1. When that rate grows, every bond's next check is brought forward to match. A
bond whose load rises steadily, no faster than the fastest seen, is therefore checked before
its utilisation can pass 1 by more than ``margin * (1 - u)`` of the way left, and every step
once it is close; the bonds far from their limit are read only every ``max_interval_steps``.
A break moves load to its neighbours within a step, faster than any rate seen: after one,
every intact bond is read at the next step. Every ``sweep_interval_steps`` (at most
``max_interval_steps``) all bonds are looked at for the breaks YADE made itself (two flags
a bond, where a read takes four quantities).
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

    def __init__(self, placed, reader, max_interval_steps, sweep_interval_steps, margin,
                 engine_label="bond_breakage"):
        check_int("breakage_max_interval_steps", max_interval_steps, lo=1)
        check_int("breakage_sweep_interval_steps", sweep_interval_steps, lo=1)
        check_range("breakage_margin", margin, lo=0.0, hi=1.0, lo_open=True)
        self.placed = placed
        self.reader = reader
        self.max_interval = max_interval_steps
        self.sweep_interval = min(sweep_interval_steps, max_interval_steps)
        self.margin = margin
        self.engine_label = engine_label
        self.log = BreakLog([])
        self.checks = 0
        self.bond_reads = 0
        n = len(placed.bond_body_ids)
        self.next_check_iter = np.zeros(n, dtype=np.int64)     # per bond
        self.last_read_iter = np.full(n, -1, dtype=np.int64)
        self.last_u = np.zeros(n)
        self.u_rate_per_step = np.zeros(n)     # each bond's rise of u between its last two reads
        self.next_sweep_iter = 0
        self.last_sigma_Pa = np.zeros(n)       # Eq. 22 at each bond's last check
        self.last_tau_Pa = np.zeros(n)

    _STATE = ("checks", "bond_reads", "next_check_iter", "last_read_iter", "last_u", "u_rate_per_step",
              "next_sweep_iter", "last_sigma_Pa", "last_tau_Pa")

    def state(self):
        out = {k: getattr(self, k) for k in self._STATE}
        out["rows"] = list(self.log.rows)
        return {k: v.copy() if isinstance(v, np.ndarray) else v for k, v in out.items()}

    def restore(self, state):
        self.log.rows = list(state["rows"])
        for k in self._STATE:
            setattr(self, k, state[k])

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
        now = O.iter
        self.checks += 1
        due = np.flatnonzero(self.reader.intact & (self.next_check_iter <= now))
        sweep = now >= self.next_sweep_iter
        if sweep:
            self.next_sweep_iter = now + self.sweep_interval
        native = self.reader.take_gone(None if sweep else due)
        if len(native):
            sig, tau = self.last_sigma_Pa[native], self.last_tau_Pa[native]
            by_tension = sig / self.placed.sigma_c_Pa[native] >= tau / self.placed.tau_c_Pa[native]
            crit = np.where(by_tension, CRITERIA.index("tension_native"), CRITERIA.index("shear_native"))
            self._record(O, native, crit, sig, tau)
        elif not len(due):      # a sweep that found nothing: no bond read, the schedule stands
            self._next_call(O, np.flatnonzero(self.reader.intact))
            return
        idx, f_n, f_s, m_t, m_b = self.reader.read(due)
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
        self._schedule(O, idx, pb.utilisation(sigma, tau, sig_c, tau_c), len(native) > 0 or np.any(broken))

    def _schedule(self, O, idx, u, after_break):
        now = O.iter
        seen = self.last_read_iter[idx] >= 0
        steps = np.maximum(now - self.last_read_iter[idx], 1)
        self.u_rate_per_step[idx] = np.where(seen, (u - self.last_u[idx]) / steps, 0.0)
        self.last_u[idx], self.last_read_iter[idx] = u, now
        intact = np.flatnonzero(self.reader.intact)
        rate = float(np.max(self.u_rate_per_step[intact])) if len(intact) else 0.0
        if rate > 0:      # every bond, from its last read, at the fastest rate now known
            room = np.maximum(1.0 - self.last_u[intact], 0.0)
            interval = np.clip(np.floor(self.margin * room / rate), 1, self.max_interval).astype(np.int64)
        else:
            interval = np.full(len(intact), self.max_interval, dtype=np.int64)
        earliest = self.last_read_iter[intact] + interval
        read_now = self.last_read_iter[intact] == now
        self.next_check_iter[intact] = np.where(read_now, earliest,
                                                np.minimum(self.next_check_iter[intact], earliest))
        if after_break:
            self.next_check_iter[intact] = now + 1
        self._next_call(O, intact)

    def _next_call(self, O, intact):
        """Run the engine again at the next bond due or the next sweep, whichever comes first."""
        now = O.iter
        nxt = min(int(self.next_check_iter[intact].min()) if len(intact) else now + self.max_interval,
                  self.next_sweep_iter)
        O.labeledEngine(self.engine_label).iterPeriod = max(nxt - now, 1)
