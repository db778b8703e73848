"""Bulk positions from YADE: ``utils.coordsAndDisplacements`` returns one axis of every
existing body in id order (C++, about 30 ns a body, against about 4 us a body for
``O.bodies[i].state.pos`` in Python). ``BodyTable`` keeps the sorted ids of the existing
bodies so that rows can be matched to ids; it must be told of every body erased."""
import numpy as np


class BodyTable:
    def __init__(self):
        from yade import O
        self.ids = np.array([b.id for b in O.bodies if b is not None], dtype=np.int64)

    def erase(self, ids):
        from yade import O
        for i in ids:
            O.bodies.erase(int(i))
        self.ids = np.setdiff1d(self.ids, np.asarray(ids, dtype=np.int64), assume_unique=True)

    def all_positions(self):
        """(len(self.ids), 3) positions of every existing body, in id order."""
        from yade import utils
        xyz = np.column_stack([np.asarray(utils.coordsAndDisplacements(axis)[0]) for axis in range(3)])
        if len(xyz) != len(self.ids):
            raise RuntimeError(f"BodyTable: {len(self.ids)} bodies known, YADE has {len(xyz)}; "
                               "a body was added or erased behind the table's back")
        return xyz

    def positions(self, ids, all_positions=None):
        """(len(ids), 3) positions of the given existing bodies, picked from ``all_positions``
        (one ``all_positions()`` read shared by several callers) or read now."""
        xyz = self.all_positions() if all_positions is None else all_positions
        return xyz[np.searchsorted(self.ids, ids)]

    def velocities(self, ids):
        """(len(ids), 3) velocities: YADE has no bulk accessor, so one Python pass, indexing
        each Vector3 (tuple() of it is 3x slower)."""
        from yade import O
        bodies = O.bodies
        rows = []
        for i in ids:
            v = bodies[int(i)].state.vel
            rows.append((v[0], v[1], v[2]))
        return np.array(rows, dtype=float).reshape(-1, 3)
