"""Helpers for the fluid tests and benchmark: solver gating, reading OpenFOAM ascii fields."""
import os
import re
from pathlib import Path

import numpy as np

from .foam import solver_built, solver_path


def require_solver():
    """Path of the built solver. Not built: skip, except under CI (CI set) where it fails."""
    import pytest
    if solver_built():
        return solver_path()
    msg = f"debrisInterFoam not built at {solver_path()} (run fluid/build_solver.sh)"
    if os.environ.get("CI"):
        pytest.fail(msg + " and CI is set: a missing solver is a failure")
    pytest.skip(msg)


_NUM = r"[-+0-9.eE]+"


def read_field(path, n=None):
    """internalField of an ascii volScalarField/volVectorField: (n,) or (n, 3) array."""
    s = Path(path).read_text()
    m = re.search(r"internalField\s+uniform\s+(\([^)]*\)|" + _NUM + r")\s*;", s)
    if m:
        v = m.group(1)
        if n is None:
            raise ValueError(f"{path}: uniform field, give n")
        if v.startswith("("):
            return np.tile(np.array(v.strip("()").split(), float), (n, 1))
        return np.full(n, float(v))
    m = re.search(r"internalField\s+nonuniform\s+List<(scalar|vector)>\s*(\d+)\s*\(", s)
    if not m:
        raise ValueError(f"{path}: no internalField")
    count = int(m.group(2))
    start = m.end()
    if m.group(1) == "scalar":
        end = s.index(")", start)
        a = np.array(s[start:end].split(), float)
        assert a.size == count
        return a
    end = s.index("\n)", start)
    a = np.array(s[start:end].replace("(", " ").replace(")", " ").split(), float).reshape(-1, 3)
    assert len(a) == count
    return a


def time_dirs(case):
    """Written time directories (excluding 0 unless keep_zero), sorted by time."""
    out = []
    for p in Path(case).iterdir():
        if p.is_dir():
            try:
                out.append((float(p.name), p))
            except ValueError:
                pass
    return sorted(out)


def log_values(log, key):
    """Every number following 'key = ' in a solver log, in order."""
    pat = re.compile(re.escape(key) + r"\s*=\s*(" + _NUM + ")")
    return np.array([float(m.group(1)) for m in pat.finditer(Path(log).read_text())])
