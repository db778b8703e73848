"""Two changes to YADE's contact loop that might shorten a paper-scale step, on bare YADE, 1
OpenMP thread, as interleaved repeats.

    /usr/bin/python3 -m bench.contact_loop [--states DIR] [--repeats 3] [--window-steps 1000]
        -> bench/contact_loop_results.json

- ``order``: the dry `paper_fast` 35 deg scene built afresh with its grains appended in the
  packing's order (a grain's neighbours scattered through YADE's body container) or sorted
  along a Z-order curve of their centres (neighbours near each other in it); the
  window starts 500 steps after the build, the block settling on the bed.
- ``rotations``: bench.paper_profile's `paper_fast` deposit state (t = 5 s, about 18,000
  contacts at rest against the net), bare, with ``Ig2_Sphere_Sphere_ScGeom6D.updateRotations``
  as built (True: the bonds' bending and twist need it) and False: what the rotations cost,
  which YADE computes for every sphere pair, the grains' Hertz contacts too, since grains and
  nodes are both spheres. The bonds' moments are wrong in that window; it is only timed.
Per window: the wall time and the interaction loop's time per step, pairs and contacts; per
variant the median window and the median over the repeats of its ratio to the reference
variant's window of the same repeat (the host's speed drifts)."""
import argparse
import dataclasses
import json
import os
import pathlib
import shutil
import tempfile
import time

import numpy as np

from bench.dem_overhead import timed_run
from bench.paper_profile import PHASE_TIMES_S, ensure_states, in_process, interleaved

WARMUP_STEPS = 500
VARIANTS = {"order": ("packing", "z_order"), "rotations": ("updated", "not_updated")}
DEPOSIT = list(PHASE_TIMES_S).index("deposit")


def z_order(points_m, cell_m):
    """The permutation that sorts ``points_m`` (N, 3) along a Z-order (Morton) curve of cells
    ``cell_m`` wide: points in one cell, then in neighbouring cells, come together."""
    cells = np.floor((points_m - points_m.min(axis=0)) / cell_m).astype(np.uint64)
    code = np.zeros(len(points_m), dtype=np.uint64)
    for bit in range(21):                           # 3 x 21 bits fit in 64
        for axis in range(3):
            code |= ((cells[:, axis] >> np.uint64(bit)) & np.uint64(1)) << np.uint64(3 * bit + axis)
    return np.argsort(code, kind="stable")


def _timed(steps):
    from yade import O
    wall = timed_run(steps)
    return {"wall_ms_step": 1e3 * wall / steps,
            "interactions_ms_step": 1e-6 * O.labeledEngine("interactions").execTime / steps,
            "pairs": len(O.interactions), "contacts": O.interactions.countReal()}


def order_window(variant, steps, out_dir):
    """One window of the dry scene with its grains in ``variant``'s order; prints a JSON line."""
    import sim.packing
    from sim import debris_impact
    from sim.build import build
    make_packing = sim.packing.make_packing

    def sorted_packing(spec, *args, **kw):
        pk = make_packing(spec, *args, **kw)
        x, r = np.asarray(pk.centres_m), np.asarray(pk.radii_m)
        perm = z_order(x, 2.0 * float(r.max()))
        return dataclasses.replace(pk, centres_m=x[perm], radii_m=r[perm], species=np.asarray(pk.species)[perm])

    if variant == "z_order":
        sim.packing.make_packing = sorted_packing      # sim.debris imports it at the call
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["paper_fast"], "preset": "paper_fast",
         "fluid": "dry", "out_dir": out_dir}
    from yade import O
    built = build(debris_impact.scene_from_params(p))
    O.run(WARMUP_STEPS, True)
    out = {"variant": variant, **_timed(steps)}
    built.writer.close()
    print(json.dumps(out))


def rotations_window(variant, states, steps):
    """One bare window from the deposit state with the rotations ``variant``; prints a JSON line."""
    from yade import O
    from bench.paper_profile import PROJECT_ENGINES, _scene, drag_response_labels
    from sim.checkpoint import resume
    shutil.rmtree(states)
    shutil.copytree(f"{states}_{DEPOSIT}", states)
    built = resume(_scene("paper_fast", states))
    for label in PROJECT_ENGINES + drag_response_labels(built):
        O.labeledEngine(label).dead = True
    geom = [f for f in O.labeledEngine("interactions").geomDispatcher.functors
            if type(f).__name__ == "Ig2_Sphere_Sphere_ScGeom6D"][0]
    geom.updateRotations = variant == "updated"
    O.run(built.coupling_interval_steps, True)
    out = {"variant": variant, **_timed(steps)}
    built.coupling.client.kill()
    built.writer.close()
    print(json.dumps(out))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", help="bench.paper_profile's paper_fast states folder (prepared there if absent)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--window-steps", type=int, default=1000)
    a = ap.parse_args(argv)
    states = a.states or tempfile.mkdtemp(prefix="contact_loop_pp_")
    ensure_states("paper_fast", states, list(PHASE_TIMES_S.values()))
    out_dir = tempfile.mkdtemp(prefix="contact_loop_dry_")
    calls = {"order": lambda v: f"order_window({v!r}, {a.window_steps}, {out_dir!r})",
             "rotations": lambda v: f"rotations_window({v!r}, {states!r}, {a.window_steps})"}
    results = {"date": time.strftime("%Y-%m-%d %H:%M"), "cpus": os.cpu_count(), "omp_threads": 1,
               "repeats": a.repeats, "window_steps": a.window_steps, "changes": {}}
    for change, variants in VARIANTS.items():
        rows = interleaved(variants, lambda v: in_process(1, calls[change](v), "bench.contact_loop"), a.repeats,
                           "over_reference")
        for v, r in rows.items():
            lo, hi = r["over_reference_range"]
            print(f"[contact_loop] {change} {v}: {r['wall_ms_step']:.2f} ms a step (interaction loop "
                  f"{r['interactions_ms_step']:.2f}), {r['pairs']} pairs, {r['contacts']} contacts; "
                  f"over {variants[0]} {r['over_reference']:.3f} ({lo:.2f}-{hi:.2f})", flush=True)
        results["changes"][change] = rows
    pathlib.Path(__file__).with_name("contact_loop_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
