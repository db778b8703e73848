"""The fluid side of the CFD-DEM framework: the OpenFOAM solver debrisInterFoam, its case writer
and the coupled-mode client. The fluid's description is ``base.fluid.FluidSpec``.

    solver_path(), solver_built()      installed solver binary (fluid/build_solver.sh)
    write_channel_case, write_box_case case writer (fluid/case.py)
    FluidClient                        persistent coupled solver (fluid/client.py)
"""
from .case import FluidCase, write_box_case, write_channel_case
from .client import FluidClient, FluidSolverError, FluidState
from .foam import cache_dir, foam_env, run_foam, solver_built, solver_path

__all__ = ["solver_path", "solver_built", "cache_dir", "FluidCase", "write_box_case",
           "write_channel_case", "foam_env", "run_foam", "FluidClient", "FluidSolverError",
           "FluidState"]
