"""The placed net's bonds as YADE holds them: forces and moments in bulk, and stiffnesses."""
import numpy as np


class BondReader:
    """Forces and moments of a placed net's intact bonds, gathered in one pass."""

    def __init__(self, placed):
        from yade import O
        self.placed = placed
        self.interactions = [O.interactions[int(a), int(b)] for a, b in placed.bond_body_ids]
        self.intact = np.ones(len(self.interactions), dtype=bool)
        self.gone = []      # broken by YADE itself, not yet logged (``take_gone``)

    def state(self):
        return {"intact": self.intact.copy(), "gone": list(self.gone)}

    def restore(self, state):
        """The saved bonds, bound to the interactions of the scene ``O`` now holds (loaded)."""
        from yade import O
        self.intact, self.gone = state["intact"], list(state["gone"])
        self.interactions = [O.interactions[int(a), int(b)] if ok else None
                             for (a, b), ok in zip(self.placed.bond_body_ids, self.intact)]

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
