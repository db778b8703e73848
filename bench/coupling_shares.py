"""Where a coupled run's wall time goes: DEM, the coupling's own work (gathering bodies,
porosity, drag and forces, the exchange with the solver) and the fluid solver.

    /usr/bin/python3 -m bench.coupling_shares [preset] [cell_size_m]   -> bench/coupling_results.json

Runs the 35 deg mixture (phi 0.4983, Barrier I, divided porosity) with YADE's engine timing on."""
import json
import pathlib
import sys
import tempfile
import time


def main(preset="test", cell_size_m=0.075):
    from yade import O
    from sim import debris_impact
    from sim.build import build
    from sim.run import run
    out_dir = tempfile.mkdtemp(prefix="coupling_bench_")
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset,
         "fluid": "mixture", "porosity_method": "divided", "cell_size_m": cell_size_m, "out_dir": out_dir}
    built = build(debris_impact.scene_from_params(p))
    O.timingEnabled = True
    t0 = time.perf_counter()
    run(built, progress=False)
    total = time.perf_counter() - t0
    engines = {e.label: e.execTime / 1e9 for e in O.engines if e.label}
    c = built.coupling
    coupling_own = c.wall["gather_s"] + c.wall["exchange_s"]
    dem = sum(v for k, v in engines.items() if k not in ("fluid_coupling",))
    out = {"preset": preset, "cell_size_m": cell_size_m, "cells": c.mesh.n_cells,
           "bodies": int(len(c.all_ids)), "exchanges": c.exchanges,
           "interval_steps": built.coupling_interval_steps, "wall_total_s": total,
           "fluid_solver_s": c.wall["fluid_solver_s"], "fluid_wait_s": c.wall["fluid_wait_s"],
           "coupling_own_s": coupling_own,
           "coupling_gather_s": c.wall["gather_s"], "coupling_exchange_s": c.wall["exchange_s"],
           "dem_engines_s": dem, "engines_s": engines,
           "share_fluid": c.wall["fluid_solver_s"] / total, "share_coupling_own": coupling_own / total,
           "share_dem": dem / total,
           "per_exchange_ms": {"gather": 1e3 * c.wall["gather_s"] / c.exchanges,
                               "exchange": 1e3 * c.wall["exchange_s"] / c.exchanges,
                               "fluid": 1e3 * c.wall["fluid_solver_s"] / c.exchanges}}
    path = pathlib.Path(__file__).with_name("coupling_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main(*(sys.argv[1:2] or ["test"]), *([float(sys.argv[2])] if len(sys.argv) > 2 else []))
