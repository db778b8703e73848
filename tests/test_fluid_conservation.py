"""Water volume, integral of epsf*alpha dV, in a closed box over many steps.

MULES updates epsf*alpha by face fluxes only, so in a box with walls all round the water volume
changes by round-off alone, whatever the pressure solver's tolerance: per step about 1e-15
relative, plus the 12 digits the log is written with (1e-12). The water sloshes in tilted
gravity through a fixed porous block (epsf = 0.5, Ksl = 500 kg/m3/s), so alpha is advected
across epsf jumps, where a non-conservative form (epsf outside the time derivative) would lose
or gain water. Bound: 1e-11 + 1e-14 per step, relative.
"""
import numpy as np

from base.fluid import FluidSpec
from fluid import write_box_case
from fluid.case import Patch
from fluid.fractions import cell_centres
from fluid.foam import run_foam
from fluid.testing import log_values, read_field, require_solver, time_dirs


def test_water_volume_conserved_closed_box(tmp_path):
    solver = require_solver()
    size, n = (0.4, 0.3, 0.01), (40, 30, 1)
    C = cell_centres(size, n)
    porous = (C[:, 0] > 0.2) & (C[:, 0] < 0.3) & (C[:, 1] < 0.2)
    fluid = FluidSpec(end_time_s=0.6, write_interval_s=0.3, max_delta_t_s=2e-3, p_solver="PCG")
    patches = {"zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    fc = write_box_case(tmp_path / "box", size, n, (3.0, -9.3, 0.0), fluid, patches,
                        water_boxes=[((0, 0.15), (0, 0.2), (0, 0.01))],
                        epsf=np.where(porous, 0.5, 1.0), Ksl=np.where(porous, 500.0, 0.0))
    assert fc.closed
    run_foam([solver], fc.path, timeout_s=60)

    vols = log_values(fc.path / "log.debrisInterFoam", "water volume")
    steps = len(vols)
    assert steps >= 250
    v0 = 0.15 * 0.2 * 0.01
    drift = np.abs(vols - v0).max() / v0
    # and from the written fields at the end
    t, last = time_dirs(fc.path)[-1]
    a = read_field(last / "alpha.water", fc.n_cells)
    e = np.where(porous, 0.5, 1.0)
    v_end = (e * a * fc.cell_volumes()).sum()
    # the water did move through the block
    assert (a[porous] > 0.5).sum() >= 10
    print(f"\n{steps} steps, max relative drift {drift:.2e}, end {abs(v_end - v0) / v0:.2e}")
    assert drift <= 1e-11 + 1e-14 * steps
    assert abs(v_end - v0) / v0 <= 1e-11 + 1e-14 * steps


def test_alpha_out_of_its_bounds_stops_the_solver_with_the_cell_and_time(tmp_path):
    """alpha outside [-tol, 1 + tol] (debrisProperties alphaBoundTolerance) is a solver error
    naming the time and the worst cell, not a drift: here one cell of still water starts at
    1 + 2 tol; the same case at 1 + tol / 2 runs."""
    import pytest
    from fluid.foam import FoamRunError
    solver = require_solver()
    size, n = (0.3, 0.3, 0.01), (3, 3, 1)
    fluid = FluidSpec(end_time_s=0.01, write_interval_s=0.01, max_delta_t_s=2e-3, p_solver="PCG")
    patches = {"zmin": Patch("front", "empty"), "zmax": Patch("back", "empty")}
    tol = fluid.alpha_bound_tolerance
    for excess, fails in ((2 * tol, True), (tol / 2, False)):
        alpha = np.zeros(9)
        alpha[:3] = 1.0
        alpha[1] = 1.0 + excess            # bottom row of water, its middle cell over-full
        fc = write_box_case(tmp_path / f"box{fails}", size, n, (0.0, -9.81, 0.0), fluid, patches, alpha=alpha)
        if not fails:
            run_foam([solver], fc.path, timeout_s=60)
            continue
        with pytest.raises(FoamRunError) as err:
            run_foam([solver], fc.path, timeout_s=60)
        text = (fc.path / "log.debrisInterFoam").read_text()
        assert "alpha left [0, 1] at t = " in text and "in cell 1 at (0.150000 0.050000" in text, text[-2000:]
