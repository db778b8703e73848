"""Debris contacts (SPEC "DEM"): YADE's Hertz-Mindlin law with restitution per material pair.

Pairs: debris-debris (70 GPa each side), debris-wall (the wall 700 GPa: stiffer, not rigid),
debris-barrier node (the node 5 MPa, e = 0.3). ``Ip2_FrictMat_FrictMat_MindlinPhys`` turns
each pair's restitution into its viscous damping through ``MatchMaker`` on material ids; the
friction angle is the smaller of the pair's (all 0.7 in Table 1).
"""
import math

from base.constants import sphere_volume_m3

from .timestep import contact_critical_dt


def yade_material(material, label):
    """YADE's FrictMat for a ``base.materials.ContactMaterial``."""
    from yade.wrapper import FrictMat
    return FrictMat(young=material.young_Pa, poisson=material.poisson,
                    density=material.density_kg_m3,
                    frictionAngle=math.atan(material.friction_coefficient), label=label)


def effective_modulus(young_a, poisson_a, young_b, poisson_b):
    """E* of a Hertz pair: 1/E* = (1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b."""
    return 1.0 / ((1 - poisson_a**2) / young_a + (1 - poisson_b**2) / young_b)


def hertz_peak(m_eff_kg, r_eff_m, e_eff_Pa, speed_m_s):
    """Peak overlap (m) and force (N) of an undamped Hertz impact at ``speed_m_s``:
    (8/15) E* sqrt(R*) d^(5/2) = (1/2) m* v^2 and F = (4/3) E* sqrt(R*) d^(3/2)."""
    overlap = (15.0 * m_eff_kg * speed_m_s**2 / (16.0 * e_eff_Pa * math.sqrt(r_eff_m)))**0.4
    return overlap, 4.0 / 3.0 * e_eff_Pa * math.sqrt(r_eff_m) * overlap**1.5


def mindlin_shear_modulus(young_a, poisson_a, young_b, poisson_b):
    """G* of a Mindlin pair: 1/G* = (2 - nu_a)/G_a + (2 - nu_b)/G_b; YADE's MindlinPhys has
    k_s = 8 G* sqrt(R* d) beside k_n = 2 E* sqrt(R* d)."""
    g_a, g_b = young_a / (2 * (1 + poisson_a)), young_b / (2 * (1 + poisson_b))
    return 1.0 / ((2 - poisson_a) / g_a + (2 - poisson_b) / g_b)


def hertz_critical_dt(m_eff_kg, r_eff_m, e_eff_Pa, g_eff_Pa, speed_m_s):
    """Step bound of a Hertz-Mindlin contact at its stiffest, the peak overlap d of an impact
    at ``speed_m_s``: tangent k_n = 2 E* sqrt(R* d), k_s = 8 G* sqrt(R* d), and the faster of
    the normal and the tangential-with-rotation mode (``timestep.contact_critical_dt``)."""
    overlap, _ = hertz_peak(m_eff_kg, r_eff_m, e_eff_Pa, speed_m_s)
    root = math.sqrt(r_eff_m * overlap)
    return contact_critical_dt(m_eff_kg, 2.0 * e_eff_Pa * root, 8.0 * g_eff_Pa * root)


def pair_dt(radius_a_m, mat_a, radius_b_m, mat_b, speed_m_s, b_is_fixed=False):
    """Hertz step bound of a pair of spheres (b of infinite radius for a wall: radius None)."""
    m_a = mat_a.density_kg_m3 * sphere_volume_m3(radius_a_m)
    if radius_b_m is None:
        m_eff, r_eff = m_a, radius_a_m
    else:
        m_b = mat_b.density_kg_m3 * sphere_volume_m3(radius_b_m)
        m_eff = m_a if b_is_fixed else m_a * m_b / (m_a + m_b)
        r_eff = radius_a_m * radius_b_m / (radius_a_m + radius_b_m)
    e_eff = effective_modulus(mat_a.young_Pa, mat_a.poisson, mat_b.young_Pa, mat_b.poisson)
    g_eff = mindlin_shear_modulus(mat_a.young_Pa, mat_a.poisson, mat_b.young_Pa, mat_b.poisson)
    return hertz_critical_dt(m_eff, r_eff, e_eff, g_eff, speed_m_s)
