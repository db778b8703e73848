"""The debris: what to pack (``DebrisSpec``; ``sim.packing`` packs it), hand-placed spheres,
and the grains' material and removal rule (``Debris``)."""
import math
from dataclasses import dataclass

from .constants import GRAIN_DENSITY_KG_M3, sphere_volume_m3
from .materials import DEBRIS, ContactMaterial
from .validate import ParameterError, check_int, check_range, positive

# The densest target DebrisSpec accepts is estimated_max_solid_fraction: the random close
# packing of the size distribution in Desmond & Weeks' (2014) form (polydispersity delta and
# skewness S of the radii, number-weighted; their fit spans delta <= 0.4, so delta is held
# there), less what the packer's radius inflation (sim.packing) leaves, less a wall layer
# proportional to d_mean S / V. Two constants are this packer's, not theirs: one size jams at
# 0.630 (theirs 0.634), and the polydispersity coefficient keeps their value for the paper's
# 1:2 mixture; WALL_COEF is the largest that keeps the paper's 60.41 % in the study preset's
# block. bench/packing_reach.py measures how far above the bound the packer gets.
RCP_MONODISPERSE = 0.630
RCP_POLYDISPERSITY_COEF = 0.0773
RCP_SKEWNESS_COEF = 0.0857
RCP_MAX_POLYDISPERSITY = 0.4
PACKER_INFLATION = 2.0e-3
WALL_COEF = 0.075
MAX_SIZES = 8
FRACTION_SUM_TOL = 1e-9


def _as_float_tuple(name, value):
    if isinstance(value, (str, bytes)):
        raise ParameterError(f"{name}={value!r}: must be a sequence of numbers")
    try:
        items = tuple(value)
    except TypeError:
        items = (value,)
    out = []
    for i, v in enumerate(items):
        check_range(f"{name}[{i}]", v)
        out.append(float(v))
    return tuple(out)


@dataclass(frozen=True)
class DebrisSpec:
    """What to pack. Lists are accepted and stored as tuples.

    diameters_m: sphere diameters (distinct, positive, each smaller than every block side).
    mass_fractions: one per diameter, each in (0, 1], summing to 1 (within 1e-9).
    solid_fraction: target phi, in [phi_min, phi_max]: phi_min gives every size at least one
        sphere, phi_max is what the packer reaches in the block (``solid_fraction_range``).
    block_m: (length_m, height_m, width_m) = (L1, H1, W1) along x, y, z.
    seed: integer >= 0 for the random positions.
    density_kg_m3: grain density (one for all sizes), for masses only.
    """
    diameters_m: tuple = (0.04, 0.08)
    mass_fractions: tuple = (0.2, 0.8)
    solid_fraction: float = 0.4983
    block_m: tuple = (1.2, 1.05, 1.2)
    seed: int = 0
    density_kg_m3: float = GRAIN_DENSITY_KG_M3

    def __post_init__(self):
        d = _as_float_tuple("diameters_m", self.diameters_m)
        w = _as_float_tuple("mass_fractions", self.mass_fractions)
        b = _as_float_tuple("block_m", self.block_m)
        object.__setattr__(self, "diameters_m", d)
        object.__setattr__(self, "mass_fractions", w)
        object.__setattr__(self, "block_m", b)
        if not 1 <= len(d) <= MAX_SIZES:
            raise ParameterError(f"diameters_m={d!r}: needs 1 to {MAX_SIZES} sizes")
        for i, di in enumerate(d):
            positive(f"diameters_m[{i}]", di)
        if len(set(d)) != len(d):
            raise ParameterError(f"diameters_m={d!r}: sizes must be distinct")
        if len(w) != len(d):
            raise ParameterError(f"mass_fractions={w!r}: needs one value per diameter "
                                 f"({len(d)} diameters, {len(w)} fractions)")
        for i, wi in enumerate(w):
            check_range(f"mass_fractions[{i}]", wi, 0.0, 1.0, lo_open=True)
        if abs(sum(w) - 1.0) > FRACTION_SUM_TOL:
            raise ParameterError(f"mass_fractions={w!r}: must sum to 1 (sum is {sum(w)!r})")
        if len(b) != 3:
            raise ParameterError(f"block_m={b!r}: needs (length_m, height_m, width_m)")
        for name, v in zip(("block_m.length_m", "block_m.height_m", "block_m.width_m"), b):
            positive(name, v)
            if v <= max(d):
                raise ParameterError(f"{name}={v!r}: must exceed the largest diameter "
                                     f"{max(d)!r} m, allowed range is ({max(d):g}, inf)")
        object.__setattr__(self, "seed", check_int("seed", self.seed, lo=0, hi=2 ** 63 - 1))
        positive("density_kg_m3", self.density_kg_m3)
        lo, hi = self.solid_fraction_range()
        check_range("solid_fraction", self.solid_fraction, lo, hi)

    @property
    def block_volume_m3(self):
        L, H, W = self.block_m
        return L * H * W

    def solid_fraction_range(self):
        """(phi_min, phi_max) accepted for this spec.

        phi_min: every size gets at least one sphere (real count >= 1 for each size).
        phi_max: estimated_max_solid_fraction(self)."""
        V = self.block_volume_m3
        lo = max(sphere_volume_m3(di / 2.0) / (wi * V)
                 for di, wi in zip(self.diameters_m, self.mass_fractions))
        return lo, estimated_max_solid_fraction(self)


def random_close_packing(diameters_m, mass_fractions):
    """phi_RCP = 0.630 + 0.0773 delta + 0.0857 S delta^2 of the radii (Desmond & Weeks' form)."""
    d = [float(x) for x in diameters_m]
    counts = [w / x ** 3 for x, w in zip(d, mass_fractions)]
    total = sum(counts)
    n = [c / total for c in counts]
    mean = sum(ni * x / 2 for ni, x in zip(n, d))
    var = sum(ni * (x / 2 - mean) ** 2 for ni, x in zip(n, d))
    if var <= 0.0:
        return RCP_MONODISPERSE
    skew = sum(ni * (x / 2 - mean) ** 3 for ni, x in zip(n, d)) / var ** 1.5
    delta = min(math.sqrt(var) / mean, RCP_MAX_POLYDISPERSITY)
    return RCP_MONODISPERSE + RCP_POLYDISPERSITY_COEF * delta + RCP_SKEWNESS_COEF * skew * delta ** 2


def estimated_max_solid_fraction(spec):
    """The densest target the packer is held to reach in spec's block (DebrisSpec refuses any
    above): random_close_packing / (1 + PACKER_INFLATION)^3 - WALL_COEF d_mean S / V, with
    d_mean the mass-weighted mean diameter and S / V the block's surface over its volume."""
    L, H, W = spec.block_m
    s_over_v = 2.0 * (1.0 / L + 1.0 / H + 1.0 / W)
    d_mean = sum(d * w for d, w in zip(spec.diameters_m, spec.mass_fractions))
    bulk = random_close_packing(spec.diameters_m, spec.mass_fractions) / (1.0 + PACKER_INFLATION) ** 3
    return bulk - WALL_COEF * d_mean * s_over_v


@dataclass(frozen=True)
class LooseSphere:
    """One debris sphere placed by hand (tests, boulders)."""
    centre_m: tuple
    radius_m: float
    velocity_m_s: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        positive("sphere.radius_m", self.radius_m)
        if len(self.centre_m) != 3 or len(self.velocity_m_s) != 3:
            raise ParameterError(f"sphere: centre_m={self.centre_m!r} and velocity_m_s="
                                 f"{self.velocity_m_s!r} must be (x, y, z)")


@dataclass(frozen=True)
class Debris:
    """Debris grains: a packing (``DebrisSpec``, packed by ``sim.packing``) and/or hand-placed spheres.

    In a channel scene a grain that crosses F3 (x > length) or F4 (y > height) counts as
    passed, and is removed from the scene at the next check, every ``removal_interval_s``: soon
    enough that a grain thrown over F4 cannot fall back in (it rises for its speed / g, a tenth
    of a second at 1 m/s), and a grain past F3 has fallen clear of the channel's end.
    ``max_impact_speed_m_s`` is the fastest contact the time step must resolve.
    ``initial_velocity_m_s`` is the packing's grains' velocity at the start (loose spheres
    carry their own); it may not exceed ``max_impact_speed_m_s``."""
    packing: DebrisSpec = None
    spheres: tuple = ()
    material: ContactMaterial = DEBRIS
    removal_interval_s: float = 0.005
    max_impact_speed_m_s: float = 10.0
    initial_velocity_m_s: tuple = (0.0, 0.0, 0.0)

    def __post_init__(self):
        if self.packing is None and not self.spheres:
            raise ParameterError("debris: needs a packing or at least one sphere")
        positive("debris.removal_interval_s", self.removal_interval_s)
        positive("debris.max_impact_speed_m_s", self.max_impact_speed_m_s)
        v = self.initial_velocity_m_s
        if len(v) != 3 or not all(math.isfinite(c) for c in v):
            raise ParameterError(f"debris.initial_velocity_m_s={v!r}: must be a finite "
                                 "(vx, vy, vz)")
        speed = math.sqrt(sum(c * c for c in v))
        if speed > self.max_impact_speed_m_s:
            raise ParameterError(f"debris.initial_velocity_m_s={v!r}: speed {speed:g} m/s above "
                                 f"debris.max_impact_speed_m_s={self.max_impact_speed_m_s!r} (the "
                                 f"time step would not resolve its contacts); allowed range is "
                                 f"[0, {self.max_impact_speed_m_s:g}] m/s")
