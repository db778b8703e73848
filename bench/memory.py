"""Peak resident memory of each preset's coupled scene, the fluid solver included.

    /usr/bin/python3 -m bench.memory [preset ...]      -> bench/memory_results.json

Each preset's mixture scene is built in a fresh process (packing, net, fluid case, solver)
and run for three exchanges (timed: the cost per step at the release, and the whole run's
estimate from it; the impact phase costs up to about 2x more); the peaks are YADE's process high-water mark (``ru_maxrss``)
and the solver's (``VmHWM``), read before it stops. Target: the paper-scale scene under 4 GiB."""
import json
import os
import pathlib
import resource
import subprocess
import sys
import tempfile
import time

PRESETS = ("test", "reference", "study", "quick", "design", "paper")
TARGET_GIB = 4.0


def vm_hwm_mib(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    return float("nan")


def point(preset):
    from yade import O
    from sim import debris_impact
    from sim.build import build
    t0 = time.time()
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset,
         "fluid": "mixture", "out_dir": tempfile.mkdtemp(prefix="memory_")}
    built = build(debris_impact.scene_from_params(p))
    steps = 3 * built.coupling_interval_steps
    t1 = time.time()
    O.run(steps, True)
    s_per_step = (time.time() - t1) / steps
    solver = vm_hwm_mib(built.coupling.client.proc.pid)
    built.coupling.stop()
    yade = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps({"preset": preset, "grains": len(built.debris.ids), "nodes": len(built.placed.body_ids),
                      "cells": int(built.coupling.mesh.n_cells), "yade_peak_MiB": yade,
                      "solver_peak_MiB": solver, "total_peak_MiB": yade + solver,
                      "build_and_3_exchanges_wall_s": time.time() - t0, "s_per_step_at_release": s_per_step,
                      "dt_s": built.dt_s,
                      "whole_run_estimate_h": built.scene.run.end_time_s / built.dt_s * s_per_step / 3600}))


def main(presets=PRESETS):
    out = {}
    for preset in presets:
        proc = subprocess.run([sys.executable, "-c", f"from bench.memory import point; point({preset!r})"],
                              capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        if proc.returncode != 0:
            out[preset] = {"error": proc.stderr.strip().splitlines()[-1] if proc.stderr.strip() else "failed"}
            continue
        out[preset] = json.loads(proc.stdout.strip().splitlines()[-1])
    if "paper" in out and "total_peak_MiB" in out["paper"]:
        out["paper_under_target"] = out["paper"]["total_peak_MiB"] / 1024 < TARGET_GIB
    path = pathlib.Path(__file__).with_name("memory_results.json")
    path.write_text(json.dumps(out, indent=2))
    print(json.dumps(out, indent=2))
    return out


if __name__ == "__main__":
    main(tuple(sys.argv[1:]) or PRESETS)
