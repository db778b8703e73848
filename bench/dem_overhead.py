"""DEM throughput of the project's dry pipeline against bare YADE on the same scene.

    /usr/bin/python3 -m bench.dem_overhead        -> bench/dem_overhead_results.json

The `quick` 35 deg dry impact is run once to t = 1 s (grains on the net) and checkpointed;
then, in fresh processes with 1 and 2 OpenMP threads, the same state runs STEPS steps twice:
with the project's engines (reporters, breakage check, grain removal, progress) and with
them dead (bare YADE: collider, contact laws, integrator). Particle-steps per second count
grains and barrier nodes."""
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

STEPS = 20000
PROJECT_ENGINES = ("reporters", "bond_breakage", "debris_removal", "progress")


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


def measure(out_dir):
    from yade import O
    from sim.checkpoint import resume
    out = {}
    for variant in ("project", "bare"):
        built = resume(_scene(out_dir))
        for label in PROJECT_ENGINES:
            O.labeledEngine(label).dead = variant == "bare" or label == "progress"
        bodies = len(built.debris.ids) + len(built.placed.body_ids)
        t0 = time.perf_counter()
        O.run(STEPS, True)
        wall = time.perf_counter() - t0
        out[variant] = {"particle_steps_per_s": bodies * STEPS / wall, "wall_s": wall, "bodies": bodies}
        built.writer.close()
    out["overhead_ratio"] = out["bare"]["particle_steps_per_s"] / out["project"]["particle_steps_per_s"]
    print(json.dumps(out))


def main():
    out_dir = tempfile.mkdtemp(prefix="dem_overhead_")
    subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import prepare; prepare({out_dir!r})"],
                   check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    results = {"steps": STEPS, "scene": "quick, 35 deg, phi 0.4983, Barrier I, from t = 1 s"}
    for threads in (1, 2):
        proc = subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import measure; measure({out_dir!r})"],
                              check=True, capture_output=True, text=True,
                              env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
        results[f"threads_{threads}"] = json.loads(proc.stdout.strip().splitlines()[-1])
    path = pathlib.Path(__file__).with_name("dem_overhead_results.json")
    path.write_text(json.dumps(results, indent=2))
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
