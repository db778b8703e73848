"""Dam break: debrisInterFoam against Martin & Moyce (1952) and against Debian's interFoam.

2-D column of width a = 0.05715 m and height 2a against the upstream wall, no-slip bed, open
top, square cells dx = a/16. Front position Z = x/a (furthest bed-row point with alpha = 0.5,
interpolated between cell centres) against T = t sqrt(2g/a).

Tolerances:
- Front speed dZ/dT over the constant-speed part (T = 1.43 ... 3.11) must match the data's within
  8 %: one cell (dx/a = 1/16) of front uncertainty at either end of a span of dZ = 2.2 is 5.7 %,
  and the data are read to a grid of 1/9 in Z (a half step, 0.056, at either end: 2.5 %).
- Position: Martin & Moyce's front lags simulations and theory from the start (their gate takes
  a finite time to clear), a shift in T, not a different flow. The best shift dT (least squares)
  must lie in [0, 0.3] and the remaining error at every data point within one cell plus half the
  data grid, dx/a + 1/18.
- The same holds for the particle form of the pressure equation (pressureForm particle, the
  form of coupled mode), which must leave particle-free water exactly as interFoam has it.
- interFoam: with epsf = 1 and Ksl = 0 the equations are interFoam's; the fronts must agree
  within half a cell at every write time and the alpha fields to 1e-5: debrisInterFoam takes
  the pressure solve's continuity residual out of the fluxes its VOF step uses
  (matchContinuity.H), which interFoam leaves in its alpha, and p_rgh is solved to 1e-8 (an
  alpha error of order dt |div phi| per step, summed over the run's steps).
"""
import math
import shutil

import numpy as np
import pytest

from base.fluid import FluidSpec
from fluid import write_box_case
from fluid.case import Patch
from fluid.foam import run_foam
from fluid.testing import read_field, require_solver, time_dirs

pytestmark = pytest.mark.xdist_group("test_fluid_dambreak")   # module fixtures: one worker runs the file

A_M = 0.05715
G = 9.81
N_PER_A = 16
T_DATA = np.array([0.41, 0.84, 1.19, 1.43, 1.63, 1.83, 1.98, 2.20, 2.32, 2.51, 2.65, 2.83, 2.98,
                   3.11, 3.33])
Z_DATA = np.array([1.11, 1.22, 1.44, 1.67, 1.89, 2.11, 2.33, 2.56, 2.78, 3.00, 3.22, 3.44, 3.67,
                   3.89, 4.11])
T_SCALE = math.sqrt(A_M / (2 * G))


def front_curve(fc):
    """(T, Z) at every written time after 0."""
    nx, ny, _ = fc.n_cells_xyz
    dx = fc.cell_size_m[0]
    xc = (np.arange(nx) + 0.5) * dx
    out = []
    for t, p in time_dirs(fc.path):
        if t == 0:
            continue
        row = read_field(p / "alpha.water", fc.n_cells).reshape(ny, nx)[0]
        i = int(np.where(row >= 0.5)[0].max())
        x = xc[i] if i + 1 >= nx else xc[i] + (row[i] - 0.5) / (row[i] - row[i + 1]) * dx
        out.append((t / T_SCALE, x / A_M))
    return np.array(out)


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    solver = require_solver()
    dx = A_M / N_PER_A
    nx, ny = 5 * N_PER_A, int(2.5 * N_PER_A)
    fluid = FluidSpec(max_co=0.5, max_alpha_co=0.5, max_delta_t_s=1e-3, initial_delta_t_s=1e-4,
                      p_solver="PCG")
    patches = {"ymax": Patch("atmosphere", "atmosphere"),
               "zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    base = tmp_path_factory.mktemp("dambreak")
    fc = write_box_case(base / "debris", (nx * dx, ny * dx, dx), (nx, ny, 1), (0.0, -G, 0.0),
                        fluid, patches, water_boxes=[((0, A_M), (0, 2 * A_M), (0, dx))],
                        end_time_s=3.4 * T_SCALE, write_interval_s=0.1 * T_SCALE)
    shutil.copytree(fc.path, base / "interFoam")
    shutil.copytree(fc.path, base / "particle")
    dp = base / "particle" / "constant" / "debrisProperties"
    dp.write_text(dp.read_text().replace("pressureForm    auto;", "pressureForm    particle;"))
    run_foam([solver], fc.path, timeout_s=120)
    run_foam([solver], base / "particle", timeout_s=120)
    run_foam(["/usr/bin/interFoam"], base / "interFoam", timeout_s=120)   # Debian's
    assert "in the interFoam form" in (fc.path / "log.debrisInterFoam").read_text()
    assert "in the particle form" in (base / "particle" / "log.debrisInterFoam").read_text()

    def alias(path):
        return type(fc)(path, fc.size_m, fc.n_cells_xyz, fc.gravity_m_s2, fc.fluid, fc.patches)
    return {"momentum": fc, "interFoam": alias(base / "interFoam"), "particle": alias(base / "particle")}


@pytest.mark.parametrize("form", ["momentum", "particle"])
def test_dambreak_martin_moyce(runs, form):
    fc = runs[form]
    print(f"\n[{form} form]", end="")
    curve = front_curve(fc)
    Z = np.interp(T_DATA, curve[:, 0], curve[:, 1])
    err = Z - Z_DATA
    print("\nT      Z_data  Z_sim   error")
    for row in zip(T_DATA, Z_DATA, Z, err):
        print("%.2f   %.2f    %.3f   %+.3f" % row)
    print(f"raw error: mean {err.mean():+.3f}, max |.| {np.abs(err).max():.3f}")

    sel = (T_DATA >= 1.43) & (T_DATA <= 3.11)
    s_sim = np.polyfit(T_DATA[sel], Z[sel], 1)[0]
    s_dat = np.polyfit(T_DATA[sel], Z_DATA[sel], 1)[0]
    print(f"front speed dZ/dT: simulation {s_sim:.3f}, data {s_dat:.3f}")
    assert abs(s_sim / s_dat - 1) < 0.08

    shifts = np.linspace(0.0, 0.6, 601)
    rms = [np.sqrt(np.mean((np.interp(T_DATA - s, curve[:, 0], curve[:, 1]) - Z_DATA) ** 2))
           for s in shifts]
    best = shifts[int(np.argmin(rms))]
    shifted = np.interp(T_DATA - best, curve[:, 0], curve[:, 1]) - Z_DATA
    tol = 1.0 / N_PER_A + 1.0 / 18
    print(f"best time shift dT = {best:.3f}; after it max |error| {np.abs(shifted).max():.3f} "
          f"(tolerance {tol:.3f})")
    assert 0.0 <= best <= 0.3
    assert np.abs(shifted).max() <= tol


def test_dambreak_equals_interfoam(runs):
    fc, fi = runs["momentum"], runs["interFoam"]
    a, b = front_curve(fc), front_curve(fi)
    assert a.shape == b.shape and len(a) >= 30
    assert np.allclose(a[:, 0], b[:, 0])
    dz = np.abs(a[:, 1] - b[:, 1]).max()
    last_d = time_dirs(fc.path)[-1][1]
    last_i = time_dirs(fi.path)[-1][1]
    assert last_d.name == last_i.name
    da = np.abs(read_field(last_d / "alpha.water", fc.n_cells)
                - read_field(last_i / "alpha.water", fc.n_cells)).max()
    print(f"\nfront difference max {dz:.2e} (in a), alpha difference at t = {last_d.name}: {da:.2e}")
    assert dz <= 0.5 / N_PER_A
    assert da < 1e-5
