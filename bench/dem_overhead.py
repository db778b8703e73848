"""The project's own cost over bare YADE on the same dry scene, as interleaved repeats.

    /usr/bin/python3 -m bench.dem_overhead [--repeats 5]   -> bench/dem_overhead_results.json

The `quick` 35 deg dry impact is run once to t = 1 s (grains on the net) and checkpointed.
Then, with 1 and with 2 OpenMP threads, fresh processes resume that state and run STEPS
steps, alternating project (the scene's engines as built: reporters, breakage check, grain
removal, watchdog) and bare (those engines dead: YADE's collider, contact laws and
integrator alone), ``--repeats`` times each, every other pair in the reverse order. Each (project, bare) pair gives a wall-time
ratio; the median and the range of the ratios are reported, with the particle-steps per
second (grains and barrier nodes) of each run. One more project run with YADE's
``O.timingEnabled`` gives the share of each engine."""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

from base.host import stolen_cpu_s

STEPS = 20000
WARMUP_STEPS = 500
PROJECT_ENGINES = ("reporters", "bond_breakage", "debris_removal", "watchdog", "velocity_mark")


def _scene(out_dir):
    from sim import debris_impact
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS["quick"], "preset": "quick",
         "out_dir": out_dir}
    return debris_impact.scene_from_params(p)


def prepare(out_dir):
    from yade import O
    from sim.build import build
    from sim.checkpoint import save_checkpoint
    built = build(_scene(out_dir))
    O.run(int(1.0 / O.dt), True)
    save_checkpoint(built)
    built.writer.close()


def timed_run(steps, timing=True):
    """Run ``steps`` DEM steps as ``sim.run.run`` does (the heap frozen); their wall time [s].
    With ``timing``, YADE's per-engine timing is on and zeroed first, so each engine's execTime
    covers these steps alone."""
    from yade import O
    from sim.run import heap_frozen
    if timing:
        O.timingEnabled = True
        for e in O.engines:
            e.execTime, e.execCount = 0, 0
    with heap_frozen():
        t0 = time.perf_counter()
        O.run(steps, True)
        return time.perf_counter() - t0


def measure(out_dir, variant, timing=False, steps=STEPS):
    """One run of ``variant`` ('project' or 'bare') from the checkpoint; prints a JSON line."""
    from yade import O
    from sim.checkpoint import resume
    built = resume(_scene(out_dir))
    for label in PROJECT_ENGINES:
        if variant == "bare":
            O.labeledEngine(label).dead = True
    bodies = len(built.debris.ids) + len(built.placed.body_ids)
    O.run(WARMUP_STEPS, True)
    wall = timed_run(steps, timing)
    out = {"variant": variant, "wall_s": wall, "bodies": bodies,
           "particle_steps_per_s": bodies * steps / wall}
    if timing:
        out["engine_share"] = {e.label: e.execTime * 1e-9 / wall for e in O.engines if e.label}
    built.writer.close()
    print(json.dumps(out))


def _run(out_dir, threads, variant, timing=False, steps=STEPS):
    code = f"from bench.dem_overhead import measure; measure({out_dir!r}, {variant!r}, {timing!r}, {steps!r})"
    stolen0 = stolen_cpu_s()
    proc = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    out["stolen_cpu_s"] = stolen_cpu_s() - stolen0      # other guests' share of the host meanwhile
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=5, help="runs of each variant per thread count")
    ap.add_argument("--threads", type=int, nargs="*", default=[1, 2], help="OpenMP thread counts")
    a = ap.parse_args(argv)
    out_dir = tempfile.mkdtemp(prefix="dem_overhead_")
    subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import prepare; prepare({out_dir!r})"],
                   check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    results = {"steps": STEPS, "repeats": a.repeats, "project_engines": list(PROJECT_ENGINES),
               "scene": "quick, 35 deg, phi 0.4983, Barrier I, dry, from t = 1 s",
               "date": time.strftime("%Y-%m-%d"), "cpus": os.cpu_count()}
    path = pathlib.Path(__file__).with_name("dem_overhead_results.json")
    if path.exists() and set(a.threads) != {1, 2}:      # the other counts' figures are kept
        old = json.loads(path.read_text())
        results.update({k: v for k, v in old.items() if k.startswith("threads_")})
    for threads in a.threads:
        runs = []
        for i in range(a.repeats):     # the order alternates so that a steady drift of the host cancels
            order = ("project", "bare") if i % 2 == 0 else ("bare", "project")
            pair = {v: _run(out_dir, threads, v) for v in order}
            runs.append((pair["project"], pair["bare"]))
        ratios = sorted(p["wall_s"] / b["wall_s"] for p, b in runs)
        results[f"threads_{threads}"] = {
            "overhead_ratio_median": statistics.median(ratios),
            "overhead_ratio_min": ratios[0], "overhead_ratio_max": ratios[-1],
            "project_particle_steps_per_s": [p["particle_steps_per_s"] for p, _ in runs],
            "bare_particle_steps_per_s": [b["particle_steps_per_s"] for _, b in runs],
            "date": results["date"], "repeats": a.repeats,
            "stolen_cpu_s": [[p["stolen_cpu_s"], b["stolen_cpu_s"]] for p, b in runs],
            "engine_share": _run(out_dir, threads, "project", timing=True)["engine_share"]}
        print(f"[dem_overhead] {threads} thread(s): project/bare median "
              f"{results[f'threads_{threads}']['overhead_ratio_median']:.3f} "
              f"(range {ratios[0]:.3f}-{ratios[-1]:.3f})", flush=True)
    path.write_text(json.dumps(results, indent=2))
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
