"""What the solver's niceness buys a lone run on 2 OpenMP threads: the coupled `paper_fast` run as
built (every engine, the fluid and the exchange) on bench/paper_profile.py's states (``--states``
as there, or prepared here), its solver at niceness 0 and at
``sim.engines.coupling.SOLVER_NICENESS_BESIDE_THREADS`` (what a run on more than one thread
gets), as interleaved repeats.

    /usr/bin/python3 -m bench.solver_niceness [--states DIR] [--repeats 3] [--window-steps 2000]
        [--phases impact deposit] -> bench/solver_niceness_results.json

YADE's two threads and the solver share the two cores; a thread the solver holds off stalls
the other at every barrier. Per phase and niceness: the median window's wall time per step,
the solver's time beside the DEM and the waits for it; per repeat the ratio to niceness 0's
window of the same repeat (the host's speed drifts)."""
import argparse
import json
import os
import pathlib
import tempfile
import time

from bench.paper_profile import PHASE_TIMES_S, ensure_states, in_process, interleaved
from sim.engines.coupling import SOLVER_NICENESS_BESIDE_THREADS

THREADS = 2


def _window(states, phase, niceness, steps):
    w = in_process(THREADS, f"import sim.engines.coupling as c; c.SOLVER_NICENESS_BESIDE_THREADS = {niceness}; "
                            f"measure('paper_fast', {states!r}, {phase}, 'project', {steps})")
    c = w["coupling_s"]
    return {"wall_ms_step": 1e3 * w["wall_s"] / w["steps"], "steps": w["steps"], "exchanges": w["exchanges"],
            "solver_s": c["fluid_solver_s"], "fluid_wait_s": c["fluid_wait_s"],
            "exchange_and_gather_s": c["gather_s"] + c["exchange_s"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", help="bench.paper_profile's paper_fast states folder (prepared there if absent)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--window-steps", type=int, default=2000)
    ap.add_argument("--phases", nargs="+", choices=list(PHASE_TIMES_S), default=["impact", "deposit"])
    a = ap.parse_args(argv)
    states = a.states or tempfile.mkdtemp(prefix="solver_niceness_pp_")
    ensure_states("paper_fast", states, list(PHASE_TIMES_S.values()))
    results = {"date": time.strftime("%Y-%m-%d %H:%M"), "cpus": os.cpu_count(), "omp_threads": THREADS,
               "repeats": a.repeats, "window_steps": a.window_steps, "phases": {}}
    variants = [0, SOLVER_NICENESS_BESIDE_THREADS]
    for phase in a.phases:
        rows = interleaved(variants, lambda n: _window(states, list(PHASE_TIMES_S).index(phase), n, a.window_steps),
                           a.repeats, "over_niceness_0")
        for n, r in rows.items():
            lo, hi = r["over_niceness_0_range"]
            print(f"[solver_niceness] {phase}, niceness {n}: {r['wall_ms_step']:.2f} ms a step, the solver "
                  f"{r['solver_s']:.1f} s beside, waits {r['fluid_wait_s']:.2f} s; over niceness 0 "
                  f"{r['over_niceness_0']:.3f} ({lo:.2f}-{hi:.2f})", flush=True)
        results["phases"][phase] = rows
    pathlib.Path(__file__).with_name("solver_niceness_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
