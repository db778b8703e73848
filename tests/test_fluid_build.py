"""fluid/build_solver.sh is idempotent: with everything in place a second run does nothing,
and the installed binary carries the hash of the current solver sources."""
import hashlib
import os
import subprocess
from pathlib import Path

from fluid import cache_dir, solver_path
from fluid.testing import require_solver

SRC = Path(__file__).resolve().parents[1] / "fluid" / "solvers" / "debrisInterFoam"
SCRIPT = Path(__file__).resolve().parents[1] / "fluid" / "build_solver.sh"


def sources_hash():
    """The script's hash: sha256sum lines of the sorted files, hashed again."""
    lines = []
    files = sorted(p for p in SRC.rglob("*") if p.is_file()
                   and not str(p.relative_to(SRC)).startswith("Make/linux"))
    for p in sorted(files, key=lambda p: ("./" + str(p.relative_to(SRC))).encode()):
        lines.append(f"{hashlib.sha256(p.read_bytes()).hexdigest()}  ./{p.relative_to(SRC)}\n")
    return hashlib.sha256("".join(lines).encode()).hexdigest()


def test_build_is_idempotent_and_tracks_the_sources():
    binary = require_solver()
    stamp = Path(str(binary) + ".sha256")
    assert stamp.read_text().strip() == sources_hash(), \
        "installed solver is older than its sources: run fluid/build_solver.sh"
    mtime = os.stat(binary).st_mtime_ns
    r = subprocess.run(["bash", str(SCRIPT)], capture_output=True, text=True, timeout=120,
                       env={**os.environ, "DEBRISFLOW_CACHE": str(cache_dir())})
    assert r.returncode == 0, r.stderr
    assert "solver up to date" in r.stdout
    for step in ("source package present", "source tree present", "wmake tools present"):
        assert step in r.stdout
    assert os.stat(solver_path()).st_mtime_ns == mtime
