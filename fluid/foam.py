"""Running OpenFOAM utilities and the solver with Debian's environment."""
import os
import subprocess
from pathlib import Path

FOAM_PROJECT_DIR = "/usr/share/openfoam"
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


def foam_env(extra=None):
    """Environment for Debian's OpenFOAM binaries and for debrisInterFoam (linked to them).

    Only WM_PROJECT_DIR is needed (etc/controlDict); the source tree's variables must not leak
    in, so they are dropped."""
    env = {k: v for k, v in os.environ.items()
           if not (k.startswith("WM_") or k.startswith("FOAM_"))}
    env["WM_PROJECT_DIR"] = FOAM_PROJECT_DIR
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    if extra:
        env.update(extra)
    return env


class FoamRunError(RuntimeError):
    pass


def run_foam(args, case_dir, log_name=None, timeout_s=600, np=1):
    """Run an OpenFOAM application (args[0] a name on PATH or a path) in case_dir.

    np > 1 runs it under mpirun with -parallel (the case must be decomposed). Output goes to
    case_dir/log.<name>; a non-zero exit raises FoamRunError with the log's last lines."""
    case_dir = Path(case_dir)
    args = [str(a) for a in args]
    name = log_name or Path(args[0]).name
    log = case_dir / f"log.{name}"
    cmd = list(args)
    if np > 1:
        cmd = ["mpirun", "-np", str(np), "--allow-run-as-root", "--oversubscribe"] + cmd + ["-parallel"]
    with open(log, "w") as fh:
        try:
            r = subprocess.run(cmd, cwd=case_dir, env=foam_env(), stdout=fh,
                               stderr=subprocess.STDOUT, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            raise FoamRunError(f"{' '.join(cmd)} timed out after {timeout_s} s; "
                               f"log: {log}\n{tail(log)}") from None
    if r.returncode != 0:
        raise FoamRunError(f"{' '.join(cmd)} failed (exit {r.returncode}) in {case_dir}:\n"
                           f"{tail(log)}")
    return log


def tail(path, n=25):
    try:
        lines = Path(path).read_text(errors="replace").splitlines()
    except OSError:
        return ""
    return "\n".join(lines[-n:])
