"""Standalone on 2 MPI ranks (decomposePar, mpirun -np 2 ... -parallel): the seepage column of
test_fluid_seepage.py, split in y so that the processor boundary is the porous block's upper
edge (the particle zone and the particle-form faces then cross processors). The analytic
seepage velocity U = -rho g L / (Ksl Lb) must hold in every cell within 2 %, as in serial, and
the outside flux q = epsf U likewise."""
import shutil

import numpy as np

from base.fluid import FluidSpec
from fluid import write_box_case
from fluid.case import Patch
from fluid.fractions import cell_centres
from fluid.foam import run_foam
from fluid.testing import read_field, require_solver, time_dirs

RHO, G, L = 1000.0, 9.81, 1.0
Y0, Y1 = 0.1, 0.5          # block [0.1, 0.5]: its upper edge is the processor boundary
EPS, KSL = 0.5, 4.905e5


def test_seepage_on_two_ranks(tmp_path):
    solver = require_solver()
    if shutil.which("mpirun") is None:
        raise AssertionError("mpirun missing (openmpi-bin)")
    ny = 80
    size, n = (L / ny, L, L / ny), (1, ny, 1)
    C = cell_centres(size, n)
    blk = (C[:, 1] > Y0) & (C[:, 1] < Y1)
    fluid = FluidSpec(end_time_s=0.2, write_interval_s=0.2, max_delta_t_s=2e-3, p_solver="PCG")
    patches = {f: Patch(f, "empty") for f in ("xmin", "xmax", "zmin", "zmax")}
    patches["ymax"] = Patch("top", "pressure", p_Pa=0.0, inlet_alpha=1.0)
    patches["ymin"] = Patch("bottom", "pressure", p_Pa=0.0, inlet_alpha=1.0)
    fc = write_box_case(tmp_path / "par", size, n, (0.0, -G, 0.0), fluid, patches, alpha=1.0,
                        epsf=np.where(blk, EPS, 1.0), Ksl=np.where(blk, KSL, 0.0),
                        decompose_n=(1, 2, 1))
    run_foam(["decomposePar"], fc.path, timeout_s=60)
    run_foam([solver], fc.path, timeout_s=60, np=2)
    run_foam(["reconstructPar", "-latestTime"], fc.path, timeout_s=60)
    log = (fc.path / "log.debrisInterFoam").read_text()
    assert "nProcs : 2" in log
    t, last = time_dirs(fc.path)[-1]
    assert t > 0.19
    U = read_field(last / "U", fc.n_cells)[:, 1]
    u_exact = -RHO * G * L / (KSL * (Y1 - Y0))
    err_block = np.abs(U[blk] / u_exact - 1).max()
    err_out = np.abs(U[~blk] / (EPS * u_exact) - 1).max()
    print(f"\n2 ranks: block error {100 * err_block:.3f} %, outside {100 * err_out:.3f} %")
    assert err_block < 0.02 and err_out < 0.02
