"""The DEM time step from the stiffest thing in the scene: 2 / omega_max of its fastest mode.

A contact between spheres a and b has two modes: normal, omega^2 = k_n / m* (1/m* = 1/m_a +
1/m_b), and tangential with rotation, where the contact point's slip u_b - u_a + R_a phi_a +
R_b phi_b stretches the shear spring k_s: omega^2 = k_s (1/m_a + 1/m_b + R_a^2/J_a + R_b^2/J_b)
= 3.5 k_s / m* for solid spheres (J = 2/5 m R^2; a fixed body or a wall drops its terms).
With Mindlin's k_s / k_n = 4 G* / E* (2 (1 - nu) / (2 - nu) = 0.82 for like materials at
nu = 0.3) the tangential mode is 1.7x faster than the normal one, and sets a contact's step
(``contact_critical_dt``). Both bounds hold for the undamped system: dt_safety < 1 is stable
for an isolated contact and for the whole bonded net alike.

For bonds the bound is Gershgorin's on the mass-scaled stiffness matrix M^-1/2 K M^-1/2 of
the linearised net: each node's largest row sum bounds omega_max^2, and the central
difference scheme is stable for dt < 2 / omega_max. A bond of length L (arm a = L/2 from each
node to the bond's mid-point) couples, per node i and neighbour j (masses m, inertias J):
  axial          k_n (1/m_i + 1/sqrt(m_i m_j))
  shear (w rows) k_s (1/m_i + 1/sqrt(m_i m_j) + a/sqrt(m_i J_i) + a/sqrt(m_i J_j))
  rotation rows  (k_s a^2 + k_b)/J_i + k_s a (1/sqrt(J_i m_i) + 1/sqrt(J_i m_j))
                 + |k_s a^2 - k_b|/sqrt(J_i J_j)    (and k_t (1/J_i + 1/sqrt(J_i J_j)) for twist)
from the energy 1/2 k_s (dw - a (phi_i + phi_j))^2 + 1/2 k_b (phi_j - phi_i)^2 (k_s is the
objective shear stiffness k_s A of Eq. 17). A node's translational rows add its bonds' axial
and twice their shear terms (a bond's axis may point anywhere), its rotational rows twice the
bending and once the twist terms; the bound is therefore conservative, never optimistic.
Anchored nodes are not unknowns: their rows are left out and their coupling terms drop from
their neighbours' rows.
"""
import numpy as np

# 1 + m R^2 / J for a solid sphere: its spin adds 2.5x its translation to a tangential slip
SPHERE_SPIN_FACTOR = 3.5


def contact_critical_dt(m_eff_kg, k_normal_N_m, k_shear_N_m):
    """2 / omega_max (s) of a sphere contact: the faster of its normal mode and its tangential
    mode with rotation (module docstring)."""
    omega2 = max(k_normal_N_m, SPHERE_SPIN_FACTOR * k_shear_N_m) / m_eff_kg
    return 2.0 / np.sqrt(omega2)


def bond_critical_dt(mass_kg, inertia_kg_m2, bonds, k_axial_N_m, k_shear_N_m, k_bend_Nm,
                     k_twist_Nm, length_m, free=None):
    """Gershgorin bound 2/omega_max (s) for a bonded net; ``free`` masks the nodes that move."""
    m = np.asarray(mass_kg, float)
    J = np.asarray(inertia_kg_m2, float)
    b = np.asarray(bonds, int).reshape(-1, 2)
    if len(b) == 0:
        return np.inf
    a = 0.5 * np.asarray(length_m, float)
    kn, ks, kb, kt = (np.broadcast_to(np.asarray(x, float), a.shape)
                      for x in (k_axial_N_m, k_shear_N_m, k_bend_Nm, k_twist_Nm))
    moving = np.ones(len(m), bool) if free is None else np.asarray(free, bool)
    trans = np.zeros(len(m))
    rot = np.zeros(len(m))
    for i, j in ((b[:, 0], b[:, 1]), (b[:, 1], b[:, 0])):
        mi, mj, Ji, Jj = m[i], m[j], J[i], J[j]
        # a fixed neighbour's DOFs are not unknowns: its off-diagonal terms drop out
        off = moving[j].astype(float)
        axial = kn * (1 / mi + off / np.sqrt(mi * mj))
        shear = ks * (1 / mi + a / np.sqrt(mi * Ji) + off * (1 / np.sqrt(mi * mj) + a / np.sqrt(mi * Jj)))
        bend = ((ks * a**2 + kb) / Ji + ks * a / np.sqrt(Ji * mi)
                + off * (ks * a / np.sqrt(Ji * mj) + np.abs(ks * a**2 - kb) / np.sqrt(Ji * Jj)))
        twist = kt * (1 / Ji + off / np.sqrt(Ji * Jj))
        np.add.at(trans, i, axial + 2 * shear)
        np.add.at(rot, i, 2 * bend + twist)
    rows = np.maximum(trans, rot)[moving]
    omega_max = np.sqrt(rows.max()) if rows.size else 0.0
    return 2.0 / omega_max if omega_max > 0 else np.inf

