"""The placed net's bonds as YADE holds them: forces and moments in bulk, and stiffnesses."""
from operator import attrgetter, methodcaller

import numpy as np

_NORM = methodcaller("norm")


class BondReader:
    """Forces and moments of a placed net's intact bonds, gathered in one pass. Each read
    costs about one attribute fetch per quantity and bond (YADE has no bulk accessor for
    interactions), so the bonds' IPhys and IGeom are held, not looked up again."""

    def __init__(self, placed):
        from yade import O
        self.placed = placed
        self.intact = np.ones(len(placed.bond_body_ids), dtype=bool)
        self.gone = []      # broken by YADE itself, not yet logged (``take_gone``)
        self._bind(O)

    def _bind(self, O):
        self.interactions = [O.interactions[int(a), int(b)] if ok else None
                             for (a, b), ok in zip(self.placed.bond_body_ids, self.intact)]
        self._phys = [i.phys if i is not None else None for i in self.interactions]
        self._geom = [i.geom if i is not None else None for i in self.interactions]
        if self.placed.law != "wire":
            # a fragile CohFrictPhys bond is elastic about unp: F_n = kn (penetrationDepth - unp),
            # one float read where normalForce . normal is two vectors
            self._kn = np.array([p.kn if p is not None else 0.0 for p in self._phys])
            self._unp = np.array([p.unp if p is not None else 0.0 for p in self._phys])

    def state(self):
        return {"intact": self.intact.copy(), "gone": list(self.gone)}

    def restore(self, state):
        """The saved bonds, bound to the interactions of the scene ``O`` now holds (loaded)."""
        from yade import O
        self.intact, self.gone = state["intact"], list(state["gone"])
        self._bind(O)

    def refresh_intact(self, idx=None):
        """Mark the bonds (of ``idx``, default all intact) that YADE broke since they were last
        looked at: erased (tension, the wire's curve), or with their cohesion broken by the
        shear limit, which leaves a frictional contact for as long as the nodes stay nearer
        than the bond's length: it is erased here, a broken bond is gone for good. They wait
        in ``gone`` for ``take_gone``."""
        from yade import O
        idx = np.flatnonzero(self.intact) if idx is None else idx[self.intact[idx]]
        ks = idx.tolist()
        real = self._each(self.interactions, "isReal", ks)
        whole = real & ~self._each(self._phys, "cohesionBroken", ks) if self.placed.law != "wire" else real
        for k in idx[real & ~whole].tolist():       # cohesion broken, still a contact: erased
            a, b = self.placed.bond_body_ids[k]
            O.interactions.erase(int(a), int(b))
        gone = idx[~whole].tolist()
        self.intact[gone] = False
        self.gone.extend(int(k) for k in gone)

    def take_gone(self, idx=None):
        """Indices of the bonds (of ``idx``, default all) that YADE broke since the last call
        (each returned once)."""
        self.refresh_intact(idx)
        out, self.gone = np.array(self.gone, dtype=np.int64), []
        return out

    def read(self, idx=None):
        """(indices, F_n, |F_s|, |M_twist|, |M_bend|) of the intact bonds (of ``idx``, default
        all); F_n < 0 in tension."""
        idx = np.flatnonzero(self.intact) if idx is None else idx[self.intact[idx]]
        ks = idx.tolist()
        f_s = self._norms("shearForce", ks)
        if self.placed.law == "wire":           # WirePhys carries no moments
            zero = np.zeros(len(ks))
            return idx, self._normal_forces(ks), f_s, zero, zero
        return (idx, self._normal_forces(ks), f_s, self._norms("moment_twist", ks),
                self._norms("moment_bending", ks))

    # one pass of C-level calls per quantity (attrgetter, the Vector3's own norm) instead of a
    # Python loop building a row per bond
    @staticmethod
    def _each(objects, name, ks):
        """Boolean attribute ``name`` of objects[k] for k in ks."""
        get = attrgetter(name)
        return np.fromiter(map(get, map(objects.__getitem__, ks)), bool, len(ks))

    def _norms(self, name, ks):
        """|phys[k].name| for k in ks (a Vector3 attribute of the bonds' IPhys)."""
        get = attrgetter(name)
        return np.fromiter(map(_NORM, map(get, map(self._phys.__getitem__, ks))), float, len(ks))

    def _normal_forces(self, ks):
        """F_n [N] of the bonds ks, < 0 in tension."""
        phys, geom = self._phys, self._geom
        if self.placed.law == "wire":
            return np.fromiter((phys[k].normalForce.dot(geom[k].normal) for k in ks), float, len(ks))
        pen = np.fromiter(map(attrgetter("penetrationDepth"), map(geom.__getitem__, ks)), float, len(ks))
        return self._kn[ks] * (pen - self._unp[ks])

    @staticmethod
    def magnitudes(f_n_N, f_s_N):
        """|F| [N] of bonds from ``read``'s F_n and |F_s|: YADE keeps the shear force in the
        contact's tangent plane, so |F|^2 = F_n^2 + |F_s|^2."""
        return np.hypot(f_n_N, f_s_N)


def bond_stiffness_table(placed):
    """(M, 4) axial, objective shear (k_s A of Eq. 17), bending and twist stiffness of the
    placed bonds, read from YADE. CohFrictPhys.ks carries YADE's (Ra+Rb)/L shear scaling
    (``place._set_parallel_bond``), undone here; the wire law has no moments (kr = ktw = 0)."""
    from yade import O
    inters = (O.interactions[int(a), int(b)] for a, b in placed.bond_body_ids)
    if placed.law == "wire":
        rows = [(i.phys.kn, i.phys.ks, 0.0, 0.0) for i in inters]
    else:
        rows = [(i.phys.kn, i.phys.ks, i.phys.kr, i.phys.ktw) for i in inters]
    k = np.array(rows, dtype=float).reshape(-1, 4)
    if placed.law == "parallel_bond":
        k[:, 1] *= 2 * placed.net.node_radius_m / placed.initial_length_m
    return k
