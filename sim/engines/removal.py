"""Grains leaving the channel (PyRunner ``debris_removal``) and the mass accounting.

Every debris grain is, at any report, exactly one of: retained (upstream of the line where
the barrier was installed, ``sim.reporters.installed_line_x_m``, or anywhere upstream of the
channel end without a barrier), in flight (downstream of that, still in the domain) or passed
(removed at F3 or F4). The three masses add up to the initial mass by construction: each
grain's mass is counted once.
"""
import math

import numpy as np


class DebrisAccounting:
    """Removes grains that leave through F3 or F4 (PyRunner ``debris_removal``) and keeps
    the passed mass; ``split`` partitions the initial mass at any time."""

    def __init__(self, channel, ids, masses, table):
        self.channel = channel
        self.table = table
        self.ids = np.asarray(ids)
        self.masses = np.asarray(masses)
        self.alive = np.ones(len(ids), bool)
        self.initial_mass_kg = float(self.masses.sum())
        self.passed_mass_kg = 0.0
        self.passed_count = {"F3": 0, "F4": 0}

    def state(self):
        return {"alive": self.alive.copy(), "passed_mass_kg": self.passed_mass_kg,
                "passed_count": dict(self.passed_count)}

    def restore(self, state):
        """The saved accounting, over the bodies of the scene ``O`` now holds (loaded)."""
        from ..bulk import BodyTable
        self.alive, self.passed_mass_kg = state["alive"], state["passed_mass_kg"]
        self.passed_count = dict(state["passed_count"])
        self.table = BodyTable()

    def positions(self, all_positions=None):
        """(indices of the grains still in the scene, their positions); ``all_positions``:
        a ``BodyTable.all_positions()`` read of this step, if one was made."""
        idx = np.flatnonzero(self.alive)
        return idx, self.table.positions(self.ids[idx], all_positions)

    def velocities(self, all_read=None):
        """(indices of the grains still in the scene, their velocities); ``all_read``: a
        ``BodyTable.read_all()`` of this step, if one was made."""
        idx = np.flatnonzero(self.alive)
        return idx, self.table.velocities(self.ids[idx], all_read)

    def outside(self, pos):
        """(beyond F3, above F4 and not beyond F3) masks of positions ``pos``."""
        out_end = pos[:, 0] > self.channel.length_m
        return out_end, (pos[:, 1] > self.channel.height_m) & ~out_end

    def __call__(self):
        idx, pos = self.positions()
        out_end, out_top = self.outside(pos)
        gone = idx[out_end | out_top]
        self.table.erase(self.ids[gone])
        self.alive[gone] = False
        self.passed_mass_kg += float(self.masses[gone].sum())
        self.passed_count["F3"] += int(np.count_nonzero(out_end))
        self.passed_count["F4"] += int(np.count_nonzero(out_top))

    def split(self, retained_below_x_m=math.inf, all_positions=None):
        """(retained, in_flight, passed) masses in kg; retained: x < ``retained_below_x_m``;
        passed: removed, or out through F3 or F4 since the last removal (so the split does not
        wait for the removal's interval)."""
        idx, pos = self.positions(all_positions)
        out = np.logical_or(*self.outside(pos))
        upstream = (pos[:, 0] < retained_below_x_m) & ~out
        retained = float(self.masses[idx[upstream]].sum())
        in_flight = float(self.masses[idx[~upstream & ~out]].sum())
        return retained, in_flight, self.passed_mass_kg + float(self.masses[idx[out]].sum())
