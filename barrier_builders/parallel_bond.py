"""The PFC-style parallel bond of SPEC "Parallel bonds" (Eqs. 15-23), as pure numpy.

A bond of radius R = lambda * min(RA, RB) has A = pi R^2, I = pi R^4 / 4, J = pi R^4 / 2 and
stiffnesses axial k_n A, shear k_s A, bending k_n I, twist k_s J, where k_n and k_s are
stiffnesses per unit area (N/m^3, the SPEC's reading of the paper's "N/m"). It breaks when

    sigma_max = -F_n / A + |M_s| R / I >= sigma_c   or   tau_max = |F_s| / A + |M_n| R / J >= tau_c

with F_n < 0 in tension (YADE's sign: CohFrictPhys pushes the bodies apart for F_n > 0).

The bond is carried by YADE's CohFrictPhys; this module holds only the numbers, so it is
tested without YADE; the properties are ``base.materials.BondProperties``.
"""
import math

import numpy as np


def section(radius_m):
    """(A, I, J) of a circular bond section of radius R (Eq. 21)."""
    r = np.asarray(radius_m, dtype=float)
    return math.pi * r**2, math.pi * r**4 / 4.0, math.pi * r**4 / 2.0


def bond_radius(props, radius_a_m, radius_b_m):
    """R = lambda min(RA, RB) (Eq. 20)."""
    return props.radius_multiplier * np.minimum(radius_a_m, radius_b_m)


def stiffnesses(props, bond_radius_m):
    """Axial, shear (N/m), bending and twist (N m/rad) stiffnesses of bonds of radius R."""
    area, inertia, polar = section(bond_radius_m)
    k_n = props.k_n_total_N_m / area if props.k_n_total_N_m else props.k_n_per_area_N_m3
    k_s = props.shear_to_normal * k_n
    return k_n * area, k_s * area, k_n * inertia, k_s * polar


def max_stresses(f_n_N, f_s_N, m_twist_Nm, m_bend_Nm, bond_radius_m):
    """(sigma_max, tau_max) in Pa of Eq. 22, elementwise; F_n < 0 is tension."""
    area, inertia, polar = section(bond_radius_m)
    r = np.asarray(bond_radius_m, dtype=float)
    sigma = -np.asarray(f_n_N) / area + np.abs(m_bend_Nm) * r / inertia
    tau = np.abs(f_s_N) / area + np.abs(m_twist_Nm) * r / polar
    return sigma, tau


def breaking(sigma_Pa, tau_Pa, sigma_c_Pa, tau_c_Pa):
    """Criterion per bond: 0 intact, 1 broken by sigma_max, 2 by tau_max (sigma wins ties)."""
    by_sigma = np.asarray(sigma_Pa) >= sigma_c_Pa
    by_tau = np.asarray(tau_Pa) >= tau_c_Pa
    return np.where(by_sigma, 1, np.where(by_tau, 2, 0))


def utilisation(sigma_Pa, tau_Pa, sigma_c_Pa, tau_c_Pa):
    """max(sigma/sigma_c, tau/tau_c): 1 at breakage."""
    return np.maximum(np.asarray(sigma_Pa) / sigma_c_Pa, np.asarray(tau_Pa) / tau_c_Pa)

