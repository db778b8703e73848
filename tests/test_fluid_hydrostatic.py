"""Water at rest in the tilted channel (slope 35 deg, gravity g = 9.81 (sin, -cos, 0)), over a
packed bed: SPEC "Fluid-particle forces" requires the hydrostatic pressure rho g h, grains or
no grains (model B keeps the full rho g; a drag-only exchange adds nothing at rest).

Closed box 0.6 x 0.6 m (2-D, dx = 0.025 m) with an open top; the free surface is the plane
through (0.3, 0.3) normal to g (exact cell fractions); cells with y < 0.15 m hold grains:
epsf = 0.6, Ksl = 1e4 kg/m3/s, Us = 0. After 1 s:

- pressure in every fully wet cell equals rho |g| d, d the depth below the surface along g
  (along the bed normal at fixed x that is rho g cos(theta) (y_s(x) - y)), within a quarter of
  rho |g| dx: the free surface is only known to a fraction of a cell;
- spurious velocity: a VOF surface inclined to the mesh is not an exact discrete equilibrium
  (interFoam shows the same currents). Bound: in the water, no more than the speed of a fall
  through an eighth of a cell, sqrt(2 |g| dx/8); more than 3 cells below the surface, 5 % of
  sqrt(|g| dx).
"""
import numpy as np
import pytest

from base.fluid import FluidSpec
from base.geometry import Channel
from fluid import write_box_case
from fluid.case import Patch
from fluid.foam import run_foam
from fluid.testing import read_field, require_solver, time_dirs

DX = 0.025
RHO = 1000.0


def test_hydrostatic_tilted_channel_with_packed_bed(tmp_path):
    solver = require_solver()
    ch = Channel(length_m=0.6, width_m=DX, height_m=0.6, slope_deg=35.0, block_length_m=0.1,
                 block_height_m=0.1, barrier_x_m=0.3)
    g = np.array(ch.gravity_m_s2())
    gm = np.linalg.norm(g)
    n = (round(ch.length_m / DX), round(ch.height_m / DX), 1)
    r0 = np.array([0.3, 0.3, 0.0])
    up = -g / gm
    fluid = FluidSpec(end_time_s=1.0, write_interval_s=0.5, max_delta_t_s=5e-3, p_solver="PCG")
    patches = {"ymax": Patch("atmosphere", "atmosphere"),
               "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    # cell centres in blockMesh order, to place the bed before writing
    from fluid.fractions import cell_centres
    C = cell_centres((ch.length_m, ch.height_m, DX), n)
    bed = C[:, 1] < 0.15
    fc = write_box_case(tmp_path / "hs", (ch.length_m, ch.height_m, DX), n, tuple(g), fluid,
                        patches, water_below_plane=(tuple(r0), tuple(up)),
                        epsf=np.where(bed, 0.6, 1.0), Ksl=np.where(bed, 1e4, 0.0), Us=0.0)
    run_foam([solver], fc.path, timeout_s=60)

    t, last = time_dirs(fc.path)[-1]
    assert t == pytest.approx(1.0)
    U = read_field(last / "U", fc.n_cells)
    a = read_field(last / "alpha.water", fc.n_cells)
    p = read_field(last / "p", fc.n_cells)
    depth = -(C - r0) @ up
    wet = a > 0.999
    assert wet.sum() > 150 and (wet & bed).sum() > 50
    p_exact = RHO * gm * depth
    err = np.abs(p - p_exact)[wet]
    speed = np.linalg.norm(U, axis=1)
    bulk = depth > 3 * DX
    print(f"\nmax |p - rho g d| = {err.max():.2f} Pa (bed cells {np.abs(p - p_exact)[wet & bed].max():.2f}),"
          f" rho g d at the bed {p_exact.max():.0f} Pa; max |U| water {speed[wet].max():.4f},"
          f" bulk {speed[bulk].max():.4f} m/s")
    assert err.max() <= 0.25 * RHO * gm * DX
    assert speed[wet].max() <= np.sqrt(2 * gm * DX / 8)
    assert speed[bulk].max() <= 0.05 * np.sqrt(gm * DX)
    # the bed-normal profile at the middle column: slope rho g cos(theta)
    col = wet & (np.abs(C[:, 0] - 0.3 - DX / 2) < 1e-9)
    slope = np.polyfit(C[col, 1], p[col], 1)[0]
    exact = -RHO * gm * np.cos(np.radians(ch.slope_deg))
    span = np.ptp(C[col, 1])
    # the pressure bound at both ends of the column, over its span
    assert abs(slope - exact) <= 2 * 0.25 * RHO * gm * DX / span
