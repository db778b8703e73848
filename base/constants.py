"""Physical constants and formulas that more than one package uses."""
import math

STANDARD_GRAVITY_M_S2 = 9.81
GRAIN_DENSITY_KG_M3 = 2500.0    # Table 1: the debris grains, and the walls' contact material


def sphere_volume_m3(radius_m):
    """4/3 pi r^3 (a float, or elementwise on a numpy array)."""
    return 4.0 / 3.0 * math.pi * radius_m ** 3
