"""Gravity-driven seepage through a fixed porous block (epsf < 1, Ksl > 0, Us = 0).

Vertical 1-D column of water, height L = 1 m, gravity (0, -g, 0), static pressure p = 0 at the
top and at the bottom (water enters at the top, leaves at the bottom). A porous block of
height Lb = 0.4 m (epsf = 0.5, Ksl = 4.905e5 kg/m3/s) sits in the middle, its edges on faces.

Analytic balance. Steady, uniform superficial velocity q = epsf U along the column (continuity).
Momentum per unit volume (model B): 0 = -dp/dy - rho g - Ksl U in the block, 0 = -dp/dy - rho g
outside. The convective flux d(rho q U)/dy only moves momentum between the block's ends (it
integrates to rho q (U_bottom - U_top) = 0), viscosity has nothing to act on (plug flow).
Integrating over the column with p(0) = p(L) = 0:

    0 = -rho g L - Ksl U Lb   =>   U = -rho g L / (Ksl Lb)    (interstitial, in the block)

and q = epsf U outside. Here U = -0.05 m/s, q = -0.025 m/s; the time constant
rho L epsf / (Ksl Lb) is 2.5 ms, so 0.2 s is steady. Required: within 2 % in every cell.
The block edge costs an O(dx/Lb) error (how much drag the edge faces carry); 32 cells across the
block keep it well below that.

With the exchange's smoothing (coupling.exchange.smoothed_coefficients) over 1 and 4 cells the
block's edges spread, U is no longer piecewise uniform, but q = epsf U is, and the smoothing
keeps sum Ksl / epsf (the unsmoothed epsf's), so q stays the analytic value: within 2 % in
every cell.
"""
import numpy as np
import pytest

from coupling import BoxMesh
from coupling.exchange import smoothed_coefficients
from coupling.smoothing import smoother

from base.fluid import FluidSpec
from fluid import write_box_case
from fluid.case import Patch
from fluid.fractions import cell_centres
from fluid.foam import run_foam
from fluid.testing import read_field, require_solver, time_dirs

RHO, G = 1000.0, 9.81
L, Y0, Y1 = 1.0, 0.3, 0.7
EPS, KSL = 0.5, 4.905e5


@pytest.mark.parametrize("smoothing_cells", [0, 1, 4])
def test_seepage_velocity_matches_analytic(tmp_path, smoothing_cells):
    solver = require_solver()
    ny = 80
    size, n = (L / ny, L, L / ny), (1, ny, 1)
    C = cell_centres(size, n)
    blk = (C[:, 1] > Y0) & (C[:, 1] < Y1)
    assert blk.sum() == 32
    eps, ksl = np.where(blk, EPS, 1.0), np.where(blk, KSL, 0.0)
    if smoothing_cells:
        smooth = smoother("implicit_diffusion", BoxMesh(size, n), smoothing_cells * L / ny)
        eps_raw, eps = eps, 1.0 - smooth(1.0 - eps)
        ksl = smoothed_coefficients(smooth, eps_raw, eps, ksl, np.zeros((ny, 3)))[0]
        assert np.ptp(eps[blk]) > 0.01           # the edges are spread
    fluid = FluidSpec(end_time_s=0.2, write_interval_s=0.1, max_delta_t_s=2e-3, p_solver="PCG")
    patches = {f: Patch(f, "empty") for f in ("xmin", "xmax", "zmin", "zmax")}
    patches["ymax"] = Patch("top", "pressure", p_Pa=0.0, inlet_alpha=1.0)
    patches["ymin"] = Patch("bottom", "pressure", p_Pa=0.0, inlet_alpha=1.0)
    fc = write_box_case(tmp_path / "seep", size, n, (0.0, -G, 0.0), fluid, patches, alpha=1.0,
                        epsf=eps, Ksl=ksl, Us=0.0)
    run_foam([solver], fc.path, timeout_s=60)

    t, last = time_dirs(fc.path)[-1]
    U = read_field(last / "U", fc.n_cells)[:, 1]
    u_exact = -RHO * G * L / (KSL * (Y1 - Y0))
    err_q = np.abs(eps * U / (EPS * u_exact) - 1).max()
    print(f"\nseepage, smoothing over {smoothing_cells} cells: q = epsf U off the exact {EPS * u_exact:.5f} m/s "
          f"by at most {100 * err_q:.4f} %")
    assert err_q < 0.02
    if smoothing_cells:
        return
    err_block = np.abs(U[blk] / u_exact - 1).max()
    err_out = np.abs(U[~blk] / (EPS * u_exact) - 1).max()
    print(f"seepage U: exact {u_exact:.5f} m/s, block {U[blk].mean():.5f} "
          f"(max error {100 * err_block:.4f} %), outside q {U[~blk].mean():.5f} "
          f"(max error {100 * err_out:.4f} %)")
    assert err_block < 0.02
    assert err_out < 0.02
    # the pressure inside the block follows the drag gradient Ksl*U - rho*g... (dp/dy = -rho g - Ksl U)
    p = read_field(last / "p", fc.n_cells)
    inner = blk & (C[:, 1] > Y0 + 0.05) & (C[:, 1] < Y1 - 0.05)
    slope = np.polyfit(C[inner, 1], p[inner], 1)[0]
    assert abs(slope / (-RHO * G - KSL * u_exact) - 1) < 0.02
