"""The fluid side of the CFD-DEM framework: the OpenFOAM solver debrisInterFoam, its case writer
and the coupled-mode client.

    solver_path()                      installed solver binary (fluid/build_solver.sh)
    FluidSpec, Phase                   fluid description (fluid/spec.py)
    write_channel_case, write_box_case case writer (fluid/case.py)
    FluidClient                        persistent coupled solver (fluid/client.py)
"""
import os
from pathlib import Path

SOLVER_NAME = "debrisInterFoam"


def cache_dir():
    """Where build_solver.sh keeps the OpenFOAM source tree and the binary."""
    return Path(os.environ.get("DEBRISFLOW_CACHE", "/var/cache/debrisflow"))


def solver_path():
    """Path of the built solver (it may not exist yet: see solver_built())."""
    return cache_dir() / "bin" / SOLVER_NAME


def solver_built():
    p = solver_path()
    return p.is_file() and os.access(p, os.X_OK)


from .spec import FluidSpec, Phase  # noqa: E402
from .case import FluidCase, write_box_case, write_channel_case  # noqa: E402
from .foam import foam_env, run_foam  # noqa: E402
from .client import FluidClient, FluidSolverError, FluidState  # noqa: E402


__all__ = ["solver_path", "solver_built", "cache_dir", "FluidSpec", "Phase", "FluidCase",
           "write_box_case", "write_channel_case", "foam_env", "run_foam", "FluidClient",
           "FluidSolverError", "FluidState"]
