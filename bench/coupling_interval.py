"""What a longer coupling interval buys at the paper's scale: the coupled `paper_fast` run as
built (every engine, the fluid and the exchange) on bench/paper_profile.py's states
(``--states`` as there, or prepared here), 2 OpenMP threads with the solver beside (a lone
run), for the automatic interval and longer ones, as interleaved repeats.

    /usr/bin/python3 -m bench.coupling_interval [--states DIR] [--repeats 3] [--window-steps 4000]
        [--intervals 16] -> bench/coupling_interval_results.json

The automatic interval is the shortest slip relaxation time of any dragged body (the 10 mm
nodes': 9 steps at `paper_fast`'s step; the smallest grains' is about twice as long). Each
window resumes the state, which stands at an exchange, and exchanges every N steps from
there. Per phase and interval: the median window's wall time per step, its exchanges, the
time in them (gathering the bodies, porosity and drag) and the solver's beside the DEM; and
per repeat the ratio to the automatic interval's window of the same repeat (the host's speed
drifts). Whether a longer interval keeps the physics is a whole run's question
(studies/paper_twins/interval.table against the twins' spread)."""
import argparse
import json
import os
import pathlib
import tempfile
import time

from bench.paper_profile import ensure_states, in_process, interleaved

PHASES = ("flow", "impact")                # bench.paper_profile's first two states
THREADS = 2


def _window(states, phase, interval, steps):
    w = in_process(THREADS, f"measure('paper_fast', {states!r}, {phase}, 'project', {steps}, interval_steps={interval!r})")
    c = w["coupling_s"]
    return {"wall_ms_step": 1e3 * w["wall_s"] / w["steps"], "interval_steps": w["coupling_interval_steps"],
            "exchanges": w["exchanges"], "exchange_and_gather_s": c["gather_s"] + c["exchange_s"],
            "solver_s": c["fluid_solver_s"], "fluid_wait_s": c["fluid_wait_s"], "steps": w["steps"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", help="bench.paper_profile's paper_fast states folder (prepared there if absent)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--window-steps", type=int, default=4000)
    ap.add_argument("--intervals", type=int, nargs="+", default=[16], help="steps between exchanges, beside the automatic")
    ap.add_argument("--phases", nargs="+", choices=PHASES, default=list(PHASES))
    a = ap.parse_args(argv)
    states = a.states or tempfile.mkdtemp(prefix="coupling_interval_pp_")
    ensure_states("paper_fast", states)
    results = {"date": time.strftime("%Y-%m-%d %H:%M"), "cpus": os.cpu_count(), "omp_threads": THREADS,
               "load_average_1min_at_start": os.getloadavg()[0],
               "repeats": a.repeats, "window_steps": a.window_steps, "phases": {}}
    variants = [None] + a.intervals             # None: the scene's automatic interval
    for phase in a.phases:
        rows = interleaved(variants, lambda v: _window(states, PHASES.index(phase), v, a.window_steps), a.repeats,
                           "over_automatic", name=lambda v: "automatic" if v is None else str(v))
        for r in rows.values():
            lo, hi = r["over_automatic_range"]
            print(f"[coupling_interval] {phase} every {r['interval_steps']} steps: {r['wall_ms_step']:.2f} ms a step, "
                  f"{r['exchanges']} exchanges taking {r['exchange_and_gather_s']:.1f} s, the solver {r['solver_s']:.1f} s "
                  f"beside; over the automatic {r['over_automatic']:.3f} ({lo:.2f}-{hi:.2f})", flush=True)
        results["phases"][phase] = rows
    pathlib.Path(__file__).with_name("coupling_interval_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
