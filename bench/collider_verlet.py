"""What the collider's Verlet distance buys at the paper's scale: bare YADE (the project's
engines dead, the fluid's last forces held) on bench/paper_profile.py's `paper_fast` states
(``--states`` as there, or prepared here), one OpenMP thread, for YADE's default and longer
distances, as interleaved repeats.

    /usr/bin/python3 -m bench.collider_verlet [--states DIR] [--repeats 3] [--window-steps 1500]
        -> bench/collider_verlet_results.json

YADE's default, ``verletDist`` -0.5, is half the smallest sphere's radius: in these scenes the
net's 5 mm nodes, so 2.5 mm, where the grains are 20-40 mm in radius and at `paper_fast`'s
step (6.2e-5 s) a grain at 4 m/s moves 0.25 mm a step. A longer distance sorts less often but
keeps more pairs near contact, each checked every step. YADE sizes each body's sweep from its
speed (``targetInterv``), so bodies at rest keep short ones. Per phase (flow at 0.3 s, impact
at 1.2 s) and distance: the median window's wall time per step, the collider's and the
contact loop's, sorts per 100 steps, pairs; and per repeat the ratio to the default's window
of the same repeat (the host's speed drifts)."""
import argparse
import json
import os
import pathlib
import tempfile
import time

from bench.paper_profile import ensure_states, in_process, interleaved

PHASES = ("flow", "impact")                # bench.paper_profile's first two states
DEFAULT = -0.5                             # YADE's InsertionSortCollider.verletDist
DISTANCES = (DEFAULT, 0.005, 0.0075, 0.01)


def _window(states, phase, verlet, steps):
    w = in_process(1, f"measure('paper_fast', {states!r}, {phase}, 'bare', {steps}, verlet_dist={verlet!r})")
    return {"wall_ms_step": 1e3 * w["wall_s"] / w["steps"], "verlet_m": w["verlet_dist"],
            "collider_ms_step": 1e3 * w["engines_s"]["collider"] / w["steps"],
            "interactions_ms_step": 1e3 * w["engines_s"]["interactions"] / w["steps"],
            "sorts_per_100_steps": w["sorts_per_100_steps"], "pairs": w["interactions"],
            "contacts": w["real_interactions"]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--states", help="bench.paper_profile's paper_fast states folder (prepared there if absent)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--window-steps", type=int, default=1500)
    a = ap.parse_args(argv)
    states = a.states or tempfile.mkdtemp(prefix="collider_verlet_pp_")
    ensure_states("paper_fast", states)
    results = {"date": time.strftime("%Y-%m-%d %H:%M"), "cpus": os.cpu_count(), "omp_threads": 1,
               "load_average_1min_at_start": os.getloadavg()[0],
               "repeats": a.repeats, "window_steps": a.window_steps, "phases": {}}
    for k, phase in enumerate(PHASES):
        rows = interleaved(DISTANCES, lambda v: _window(states, k, v, a.window_steps), a.repeats, "over_default")
        for r in rows.values():
            lo, hi = r["over_default_range"]
            print(f"[collider_verlet] {phase} verlet {r['verlet_m'] * 1e3:.1f} mm: {r['wall_ms_step']:.2f} ms a step "
                  f"(collider {r['collider_ms_step']:.2f}, contacts {r['interactions_ms_step']:.2f}), "
                  f"{r['sorts_per_100_steps']:.1f} sorts per 100 steps, {r['pairs']} pairs; "
                  f"over the default {r['over_default']:.3f} ({lo:.2f}-{hi:.2f})", flush=True)
        results["phases"][phase] = rows
    pathlib.Path(__file__).with_name("collider_verlet_results.json").write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
