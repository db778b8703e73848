#!/usr/bin/python3
"""Fluid benchmark (not a test): wall time per fluid step of the default channel mesh
(Channel() at FluidSpec().cell_size_m = 0.15 m: 60 x 13 x 8 = 6,240 cells), water released from
the debris block.

  standalone   serial run, time per step from the solver's own ExecutionTime (start-up excluded);
               once with the default maxDeltaT, once limited to the coupling interval (the
               steps the coupled run takes, for a like-for-like comparison)
  coupled      FluidClient, one coupling step per DEM-like interval; the solver reports the
               wall time of its fluid steps, the rest of each step() call is the exchange cost
               (packing, socket transfer both ways, checks, grad p)
  mpi          decomposePar + mpirun -np 2 ... -parallel, same case and end time; speedup

Writes bench/fluid_results.json. Usage: /usr/bin/python3 bench/fluid_bench.py [--end 0.5]
The machine is shared: figures vary between runs; each mode runs once per call.
"""
import argparse
import json
import platform
import re
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from base.fluid import FluidSpec  # noqa: E402
from base.geometry import Channel  # noqa: E402
from fluid import FluidClient, solver_built, solver_path, write_channel_case  # noqa: E402
from fluid.foam import run_foam  # noqa: E402


def exec_times(log):
    txt = Path(log).read_text()
    t = [float(x) for x in re.findall(r"^ExecutionTime = ([0-9.eE+-]+) s", txt, re.M)]
    return np.array(t)


def per_step_from_log(log, skip=5):
    t = exec_times(log)
    if len(t) <= skip + 1:
        raise RuntimeError(f"too few steps in {log}")
    return (t[-1] - t[skip]) / (len(t) - 1 - skip), len(t)


def standalone(base, end_s, max_dt_s=None, name="serial", cell_m=0.15):
    spec = FluidSpec(end_time_s=end_s, write_interval_s=end_s, cell_size_m=cell_m,
                     max_delta_t_s=max_dt_s or FluidSpec().max_delta_t_s)
    fc = write_channel_case(base / name, Channel(), spec)
    t0 = time.perf_counter()
    run_foam([solver_path()], fc.path, timeout_s=3600)
    wall = time.perf_counter() - t0
    per, n = per_step_from_log(fc.path / "log.debrisInterFoam")
    return fc, {"n_cells": fc.n_cells, "end_time_s": end_s, "max_delta_t_s": spec.max_delta_t_s,
                "n_steps": n, "wall_s": wall, "s_per_step": per}


def mpi(base, end_s, name="mpi", cell_m=0.15):
    fc = write_channel_case(base / name, Channel(),
                            FluidSpec(end_time_s=end_s, write_interval_s=end_s, cell_size_m=cell_m),
                            n_procs=2)
    run_foam(["decomposePar", "-force"], fc.path, timeout_s=600)
    t0 = time.perf_counter()
    run_foam([solver_path()], fc.path, timeout_s=3600, np=2)
    wall = time.perf_counter() - t0
    per, n = per_step_from_log(fc.path / "log.debrisInterFoam")
    return {"n_procs": 2, "n_cells": fc.n_cells, "n_steps": n, "wall_s": wall, "s_per_step": per}


def coupled(base, end_s, dt_couple):
    fc = write_channel_case(base / "coupled", Channel(), FluidSpec(end_time_s=end_s,
                                                                   write_interval_s=10 * end_s))
    n = fc.n_cells
    eps, ksl, us = np.ones(n), np.zeros(n), np.zeros((n, 3))
    fluid_s, exch_s, steps, calls = [], [], 0, 0
    t = 0.0
    with FluidClient(fc) as fl:
        while t < end_s - 1e-12:
            t = min(end_s, t + dt_couple)
            st = fl.step(t, eps, ksl, us)
            calls += 1
            if calls > 5:                       # skip start-up transients of the first steps
                fluid_s.append(st.fluid_wall_s)
                exch_s.append(st.exchange_wall_s)
                steps += st.n_fluid_steps
    fluid_per_step = sum(fluid_s) / steps
    exch_per_call = float(np.median(exch_s))
    return {"coupling_interval_s": dt_couple, "n_coupling_steps": calls,
            "n_fluid_steps": steps, "fluid_steps_per_coupling_step": steps / len(fluid_s),
            "s_per_fluid_step": fluid_per_step,
            "exchange_s_per_coupling_step_median": exch_per_call,
            "exchange_s_per_coupling_step_mean": float(np.mean(exch_s)),
            "exchange_over_fluid_step": exch_per_call / fluid_per_step}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--end", type=float, default=0.5, help="simulated time, s")
    ap.add_argument("--couple", type=float, default=2e-3, help="coupling interval, s")
    ap.add_argument("--fine", type=float, default=0.075,
                    help="also time serial vs 2 ranks at this cell size (0: skip)")
    ap.add_argument("--out", default=str(Path(__file__).with_name("fluid_results.json")))
    args = ap.parse_args()
    if not solver_built():
        sys.exit(f"solver not built at {solver_path()}: run fluid/build_solver.sh")
    base = Path(tempfile.mkdtemp(prefix="fluid-bench-"))
    try:
        fc, serial = standalone(base, args.end)
        print("standalone:", serial, flush=True)
        _, serial2 = standalone(base, args.end, args.couple, "serial_dt")
        print("standalone at the coupling interval:", serial2, flush=True)
        cpl = coupled(base, args.end, args.couple)
        print("coupled:", cpl, flush=True)
        cpl_step = coupled(base, min(args.end, 0.2), 1e-4)   # ~1 fluid step per coupling step
        print("coupled, short interval:", cpl_step, flush=True)
        par = mpi(base, args.end)
        par["speedup"] = serial["s_per_step"] / par["s_per_step"]
        print("mpi:", par, flush=True)
        fine = None
        if args.fine > 0:
            end_f = min(args.end, 0.2)
            _, fs = standalone(base, end_f, name="fine_serial", cell_m=args.fine)
            fp = mpi(base, end_f, name="fine_mpi", cell_m=args.fine)
            fine = {"cell_size_m": args.fine, "serial": fs, "mpi": fp,
                    "speedup": fs["s_per_step"] / fp["s_per_step"]}
            print("fine mesh:", fine, flush=True)
    finally:
        shutil.rmtree(base, ignore_errors=True)
    res = {"case": "Channel() defaults, FluidSpec() defaults, water released from the block",
           "machine": {"cpus": __import__("os").cpu_count(), "python": platform.python_version()},
           "date": time.strftime("%Y-%m-%d %H:%M:%S"),
           "standalone": serial, "standalone_dt_coupling": serial2, "coupled": cpl, "coupled_short_interval": cpl_step, "mpi": par, "mpi_fine_mesh": fine}
    Path(args.out).write_text(json.dumps(res, indent=2) + "\n")
    print("wrote", args.out)


if __name__ == "__main__":
    main()
