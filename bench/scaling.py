"""How cost grows with work: DEM time per step against the body count, fluid time per
exchange against the cell count, and the power-law exponents fitted to both.

    /usr/bin/python3 -m bench.scaling      -> bench/scaling_results.json

DEM: the dry 35 deg impact at the study geometry with the channel (so the block and the net)
1x, 2x and 4x as wide: grains and nodes grow in proportion, the contact physics does not
change. Each size runs WARMUP steps, then STEPS timed steps, from the release (the block
packed: every grain in contact), in a fresh process, one thread.
Fluid: the mixture at the study geometry with cells of 0.3, 0.15 and 0.075 m (8x the cells
each halving), EXCHANGES exchanges timed after the first ten."""
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

WIDTH_FACTORS = (1, 2, 4)
CELL_SIZES_M = (0.3, 0.15, 0.075)
WARMUP, STEPS = 300, 2000
EXCHANGES = 30


def _params(out_dir, **over):
    from sim import debris_impact
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["study"], "preset": "study", "out_dir": out_dir,
         "snapshot_interval_s": 0.0}
    p.update(over)
    return p


def dem_point(width_factor):
    from yade import O
    from sim import debris_impact
    from sim.build import build
    out_dir = tempfile.mkdtemp(prefix="scaling_dem_")
    base = debris_impact.PRESETS["study"]["channel_width_m"]
    built = build(debris_impact.scene_from_params(_params(out_dir, channel_width_m=base * width_factor)))
    O.run(WARMUP, True)
    t0 = time.perf_counter()
    O.run(STEPS, True)
    wall = time.perf_counter() - t0
    bodies = len(built.debris.ids) + len(built.placed.body_ids)
    print(json.dumps({"width_factor": width_factor, "grains": len(built.debris.ids),
                      "nodes": len(built.placed.body_ids), "bodies": bodies,
                      "s_per_step": wall / STEPS, "interactions": len(O.interactions)}))


def fluid_point(cell_size_m):
    from yade import O
    from sim import debris_impact
    from sim.build import build
    out_dir = tempfile.mkdtemp(prefix="scaling_fluid_")
    built = build(debris_impact.scene_from_params(_params(out_dir, fluid="mixture", cell_size_m=cell_size_m)))
    c, interval = built.coupling, built.coupling_interval_steps
    O.run(10 * interval, True)
    fluid0, own0, n0 = c.wall["fluid_solver_s"], c.wall["gather_s"] + c.wall["exchange_s"], c.exchanges
    t0 = time.perf_counter()
    O.run(EXCHANGES * interval, True)
    wall = time.perf_counter() - t0
    n = c.exchanges - n0
    c.stop()
    print(json.dumps({"cell_size_m": cell_size_m, "cells": int(c.mesh.n_cells), "exchanges": n,
                      "fluid_s_per_exchange": (c.wall["fluid_solver_s"] - fluid0) / n,
                      "coupling_own_s_per_exchange": (c.wall["gather_s"] + c.wall["exchange_s"] - own0) / n,
                      "wall_s_per_exchange": wall / n}))


def exponent(x, y):
    """b of y = a x^b, least squares in log-log."""
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def _child(call):
    proc = subprocess.run([sys.executable, "-c", f"from bench.scaling import dem_point, fluid_point; {call}"],
                          check=True, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main():
    t0 = time.time()
    dem = [_child(f"dem_point({f})") for f in WIDTH_FACTORS]
    fluid = [_child(f"fluid_point({c})") for c in CELL_SIZES_M]
    out = {"dem": dem, "fluid": fluid,
           "dem_exponent_s_per_step_vs_bodies": exponent([d["bodies"] for d in dem], [d["s_per_step"] for d in dem]),
           "fluid_exponent_s_per_exchange_vs_cells": exponent([f["cells"] for f in fluid],
                                                              [f["fluid_s_per_exchange"] for f in fluid]),
           "bench_wall_s": time.time() - t0}
    out["notes"] = ("DEM cost per step grows as bodies^{:.2f}; the fluid's per exchange as cells^{:.2f}"
                    .format(out["dem_exponent_s_per_step_vs_bodies"], out["fluid_exponent_s_per_exchange_vs_cells"]))
    path = pathlib.Path(__file__).with_name("scaling_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main()
