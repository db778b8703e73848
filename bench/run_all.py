"""Every benchmark, one after the other, into ``bench/results.json`` (the README's numbers).

    make bench        (or /usr/bin/python3 -m bench.run_all [--skip NAME ...])

- dem_overhead: the dry pipeline against bare YADE, interleaved repeats, 1 and 2 threads;
- contention: two 1-thread jobs at once against one alone and one 2-thread job (bare YADE);
- engine_parts: the breakage check's and each reporter's time, part by part (dry quick scene);
- cost_model: sim.cost's rates fitted on whole runs of small presets, checked on larger ones;
- row_costs: the kept study rows' wall times (run two at once) against their scene run alone;
- quiet_bed: a settled bed's pore pressure and alpha under still water, every porosity method;
- paper_profile: where a paper-scale coupled run's time goes, flow and impact, against bare YADE;
- wait_policy: YADE's OpenMP threads spinning against sleeping, coupled (paper scale) and dry;
- collider_verlet: the collider's Verlet distance at the paper's scale, flow and impact (bare YADE);
- coupling_interval: a longer coupling interval at the paper's scale, flow and impact (coupled, 2 threads);
- step_bounds: which contact or the net bounds the step at the paper's scale;
- coupling_shares: where a coupled run's wall time goes (the `study` preset's mixture run);
- smoothing: what each smoothing model of the exchange fields costs per exchange (paper mesh);
- porosity: what each porosity method costs per exchange (paper mesh);
- scaling: DEM cost against the body count, fluid cost against the cell count, exponents;
- packing: what a packing costs to generate (spheres, iterations, wall time);
- packing_reach: the packer at its bound (three seeds) and how far above it one start gets;
- memory: peak resident memory of each preset's coupled scene, solver included;
- runner: studies.runner's wall time and own overhead per row on local (1, 2 jobs), a loopback
  Dask cluster (and one worker killed mid-row) and a one-host Slurm, with the ports each opened;
- demo: ``make demo`` in a fresh clone with an empty solver cache (the OpenFOAM source
  download and the solver build included; the apt packages are taken as installed).
Each part runs in its own process; run on an otherwise idle machine.
"""
import argparse
import datetime
import json
import os
import pathlib
import platform
import shutil
import subprocess
import sys
import tempfile
import time

from bench.cost_model import RUNS as COST_RUNS
from base.host import cpu_model

BENCH = pathlib.Path(__file__).parent
REPO = BENCH.parent


def machine():
    mem_kib = next(int(line.split()[1]) for line in open("/proc/meminfo") if line.startswith("MemTotal"))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True).stdout.strip()
    return {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
            "cpu": cpu_model(), "cores": os.cpu_count(), "memory_GiB": round(mem_kib / 2**20, 1),
            "os": platform.platform(), "python": platform.python_version(), "commit": commit}


def _module(name, *args):
    subprocess.run([sys.executable, "-m", f"bench.{name}", *args], cwd=REPO, check=True,
                   env=dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1")))


def demo():
    clone = tempfile.mkdtemp(prefix="bench_demo_")
    cache = tempfile.mkdtemp(prefix="bench_demo_cache_")
    subprocess.run(["git", "clone", "-q", str(REPO), clone], check=True)
    t0 = time.time()
    subprocess.run(["make", "demo"], cwd=clone, check=True, capture_output=True,
                   env=dict(os.environ, DEBRISFLOW_CACHE=cache))
    wall = time.time() - t0
    shutil.rmtree(cache, ignore_errors=True)
    subprocess.run(["bash", "tools/setup.sh"], cwd=REPO, check=True, capture_output=True)  # .pth back here
    return {"make_demo_wall_s": wall, "what": "fresh clone, empty solver cache (source download + build), "
                                              "apt packages already installed"}


PARTS = {
    "dem_overhead": lambda: (_module("dem_overhead"), json.loads((BENCH / "dem_overhead_results.json").read_text()))[1],
    "contention": lambda: (_module("contention"), json.loads((BENCH / "contention_results.json").read_text()))[1],
    "engine_parts": lambda: (_module("engine_parts"), json.loads((BENCH / "engine_parts_results.json").read_text()))[1],
    "cost_model": lambda: (_module("cost_model", "--only", *COST_RUNS),
                           json.loads((BENCH / "cost_model_results.json").read_text()))[1],
    "row_costs": lambda: (_module("row_costs"), json.loads((BENCH / "row_costs_results.json").read_text())["groups"])[1],
    "quiet_bed": lambda: (_module("quiet_bed"), json.loads((BENCH / "quiet_bed_results.json").read_text()))[1],
    "paper_profile": lambda: (_module("paper_profile"), json.loads((BENCH / "paper_profile_results.json").read_text()))[1],
    "wait_policy": lambda: (_module("wait_policy"), json.loads((BENCH / "wait_policy_results.json").read_text()))[1],
    "collider_verlet": lambda: (_module("collider_verlet"),
                                json.loads((BENCH / "collider_verlet_results.json").read_text()))[1],
    "coupling_interval": lambda: (_module("coupling_interval"),
                                  json.loads((BENCH / "coupling_interval_results.json").read_text()))[1],
    "step_bounds": lambda: (_module("step_bounds"), json.loads((BENCH / "step_bounds_results.json").read_text()))[1],
    "coupling_shares": lambda: (_module("coupling_shares", "study", "0.15"),
                                json.loads((BENCH / "coupling_results.json").read_text()))[1],
    "smoothing": lambda: (_module("smoothing"), json.loads((BENCH / "smoothing_results.json").read_text()))[1],
    "porosity": lambda: (_module("porosity"), json.loads((BENCH / "porosity_results.json").read_text()))[1],
    "scaling": lambda: (_module("scaling"), json.loads((BENCH / "scaling_results.json").read_text()))[1],
    "packing": lambda: (_module("packing"), json.loads((BENCH / "packing_results.json").read_text()))[1],
    "packing_reach": lambda: (_module("packing_reach"),
                              json.loads((BENCH / "packing_reach_results.json").read_text()))[1],
    "memory": lambda: (_module("memory"), json.loads((BENCH / "memory_results.json").read_text()))[1],
    "runner": lambda: (_module("runner_bench"), json.loads((BENCH / "runner_results.json").read_text()))[1],
    "demo": demo,
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--skip", nargs="*", default=[], choices=sorted(PARTS))
    a = ap.parse_args(argv)
    path = BENCH / "results.json"
    results = json.loads(path.read_text()) if path.is_file() else {}
    results["machine"] = machine()
    for name, part in PARTS.items():
        if name in a.skip:
            continue
        t0 = time.time()
        print(f"[bench] {name} ...", flush=True)
        results[name] = part()
        results[name]["bench_wall_s"] = time.time() - t0
        path.write_text(json.dumps(results, indent=2))
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
