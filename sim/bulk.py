"""Bulk positions and velocities from YADE: ``utils.coordsAndDisplacements`` returns one axis of
every existing body's position and displacement from its reference position in id order (C++,
against a Python pass over ``O.bodies[i].state``). ``BodyTable`` keeps the sorted ids of the
existing bodies so that rows can be matched to ids; it must be told of every body erased.

YADE has no bulk velocity accessor. NewtonIntegrator moves every body by vel dt after updating
vel, so a step after ``mark_velocities`` (``utils.setRefSe3``: reference = current position)
the displacements are this step's vel dt: the velocities in bulk, to the rounding of the
positions (|x| 1e-16 / dt). Any other step reads them one body at a time.
"""
import numpy as np


class BodyTable:
    def __init__(self):
        from yade import O
        self.ids = np.array([b.id for b in O.bodies if b is not None], dtype=np.int64)
        self._mark = None           # (O.iter, O.dt) of the last mark_velocities()

    def mark_velocities(self):
        """Set every body's reference position to its position now, so that the next step's
        velocities can be read in bulk (``velocities``); run before NewtonIntegrator."""
        from yade import O, utils
        utils.setRefSe3()
        self._mark = (O.iter, O.dt)

    def velocities_in_bulk(self):
        """Whether this step's velocities come from the displacements (marked a step before)."""
        from yade import O
        return self._mark is not None and self._mark == (O.iter - 1, O.dt)

    def erase(self, ids):
        from yade import O
        for i in ids:
            O.bodies.erase(int(i))
        self.ids = np.setdiff1d(self.ids, np.asarray(ids, dtype=np.int64), assume_unique=True)

    def read_all(self):
        """(positions, displacements from the reference positions), (len(self.ids), 3) each:
        one bulk read that ``positions`` and ``velocities`` can share."""
        from yade import utils
        axes = [utils.coordsAndDisplacements(axis) for axis in range(3)]
        n = len(axes[0][0])
        if n != len(self.ids):
            raise RuntimeError(f"BodyTable: {len(self.ids)} bodies known, YADE has {n}; "
                               "a body was added or erased behind the table's back")
        # fromiter with the count: faster than asarray on these lists
        return tuple(np.column_stack([np.fromiter(a[k], float, n) for a in axes]) for k in (0, 1))

    def all_positions(self):
        """(len(self.ids), 3) positions of every existing body, in id order."""
        return self.read_all()[0]

    def positions(self, ids, all_positions=None):
        """(len(ids), 3) positions of the given existing bodies, picked from ``all_positions``
        (one ``all_positions()`` read shared by several callers) or read now."""
        xyz = self.all_positions() if all_positions is None else all_positions
        return xyz[np.searchsorted(self.ids, ids)]

    def velocities(self, ids, all_read=None):
        """(len(ids), 3) velocities: in bulk when ``velocities_in_bulk()`` (from ``all_read``, a
        ``read_all()`` of this step, if one was made), else one Python pass, indexing each
        Vector3 (tuple() of it is 3x slower)."""
        from yade import O
        if not self.velocities_in_bulk():
            return self._velocities_one_by_one(ids)
        disp = (self.read_all() if all_read is None else all_read)[1]
        return disp[np.searchsorted(self.ids, ids)] / O.dt

    def positions_and_velocities(self, ids):
        """(positions, velocities) of the given existing bodies, (len(ids), 3) each, from one
        bulk read when ``velocities_in_bulk()``."""
        from yade import O
        xyz, disp = self.read_all()
        rows = np.searchsorted(self.ids, ids)
        vel = disp[rows] / O.dt if self.velocities_in_bulk() else self._velocities_one_by_one(ids)
        return xyz[rows], vel

    @staticmethod
    def _velocities_one_by_one(ids):
        from yade import O
        bodies = O.bodies
        rows = []
        for i in ids:
            v = bodies[int(i)].state.vel
            rows.append((v[0], v[1], v[2]))
        return np.array(rows, dtype=float).reshape(-1, 3)
