"""What OpenMP's wait policy buys: YADE's threads spinning between parallel regions (libgomp's
default, 300,000 spins) against sleeping (``OMP_WAIT_POLICY=PASSIVE``, which importing ``sim``
sets), on 2 OpenMP threads, as interleaved repeats.

    /usr/bin/python3 -m bench.wait_policy [--repeats 3] [--states DIR]
        -> bench/wait_policy_results.json

Four windows: the coupled `paper_fast` 35 deg mixture at impact (bench/paper_profile.py's
state at 1.2 s, the project's engines and the solver beside YADE; ``--states`` as there, or its
flow and impact states prepared here), alone and with one and two one-core busy loops beside
it (other jobs on the machine), and the dry `quick` scene bare (bench/dem_overhead.py's state
at 1 s: YADE alone, no solver). The spinning variant sets ``OMP_WAIT_POLICY=ACTIVE`` with
``GOMP_SPINCOUNT=300000``, which is libgomp's default when no policy is given (sim keeps a
policy already set). Per window and variant: the median wall time over the repeats and the
ratio spinning / passive."""
import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

from bench.paper_profile import ensure_states

SPINNING = {"OMP_WAIT_POLICY": "ACTIVE", "GOMP_SPINCOUNT": "300000"}
IMPACT_PHASE = 1          # bench.paper_profile's states: 0 flow, 1 impact, 2 deposit
COUPLED_STEPS = 1494      # paper_profile's impact window (its 3,000 steps less, in whole exchanges)
DRY_STEPS = 20000


def _window(call, spinning, beside):
    env = {k: v for k, v in os.environ.items() if k not in ("OMP_WAIT_POLICY", "GOMP_SPINCOUNT")}
    env.update(OMP_NUM_THREADS="2", **(SPINNING if spinning else {}))
    loads = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(beside)]
    try:
        proc = subprocess.run([sys.executable, "-c", call], check=True, capture_output=True, text=True, env=env)
    finally:
        for load in loads:
            load.kill()
            load.wait()
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--states", help="bench.paper_profile's states folder (prepared there if absent)")
    a = ap.parse_args(argv)
    states = a.states or tempfile.mkdtemp(prefix="wait_policy_pp_")
    ensure_states("paper_fast", states)
    dry = tempfile.mkdtemp(prefix="wait_policy_dry_")
    subprocess.run([sys.executable, "-c", f"from bench.dem_overhead import prepare; prepare({dry!r})"],
                   check=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    coupled = f"from bench.paper_profile import measure; measure('paper_fast', {states!r}, {IMPACT_PHASE}, 'project', {COUPLED_STEPS})"
    windows = {   # name: (the window, how many one-core busy loops run beside it)
        "coupled paper_fast impact (project, solver beside)": (coupled, 0),
        "the same with a one-core job beside it": (coupled, 1),
        "the same with two one-core jobs beside it": (coupled, 2),
        "dry quick (bare YADE)":
            (f"from bench.dem_overhead import measure; measure({dry!r}, 'bare', False, {DRY_STEPS})", 0),
    }
    results = {"date": time.strftime("%Y-%m-%d"), "cpus": os.cpu_count(), "omp_threads": 2, "repeats": a.repeats,
               "spinning_env": SPINNING, "windows": {}}
    for name, (call, beside) in windows.items():
        walls = {"spinning": [], "passive": []}
        for _ in range(a.repeats):           # interleaved: the host's speed drifts
            for variant in walls:
                walls[variant].append(_window(call, variant == "spinning", beside)["wall_s"])
        med = {v: statistics.median(w) for v, w in walls.items()}
        ratios = sorted(s / p for s, p in zip(walls["spinning"], walls["passive"]))
        results["windows"][name] = {"wall_s": walls, "median_wall_s": med, "spinning_over_passive": ratios}
        print(f"[wait_policy] {name}: spinning {med['spinning']:.2f} s, passive {med['passive']:.2f} s "
              f"(spinning / passive {statistics.median(ratios):.2f}, {ratios[0]:.2f}-{ratios[-1]:.2f})", flush=True)
    pathlib.Path(__file__).with_name("wait_policy_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
