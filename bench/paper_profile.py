"""Where a coupled run's time goes at the paper's scale, during the flow and during impact,
against bare YADE on the same saved state and step.

    /usr/bin/python3 -m bench.paper_profile [--preset paper] [--flow-s 0.3] [--impact-s 1.2]
                                            [--deposit-s 5.0] [--window-steps 3000] [--repeats 1]
                                            [--phases flow impact deposit]
                                            -> bench/paper_profile_results.json

The 35 deg mixture (phi 0.4983, Barrier I) is run once to ``--flow-s``, ``--impact-s`` (the
debris reaches the net at about 0.9 s) and ``--deposit-s`` (the grains at rest against the net,
about 18,000 contacts at the paper's scale) and checkpointed at each. Then fresh processes
resume each state, with 1 and with 2 OpenMP threads, and run ``--window-steps`` steps with
YADE's ``O.timingEnabled``: once as built (``project``: every engine, the fluid and the
exchange) and once with the project's engines and the fluid coupling dead (``bare``: YADE's
collider, contact laws and integrator on the same bodies, the fluid's last forces held; the
per-step drag response's engines dead too).
Per run: wall time, particle-steps per second (grains and nodes), each engine's time, and the
coupling's split of its engine time into gathering the bodies, the exchange (porosity, drag,
forces) and waiting for the solver. With ``--repeats R`` the four windows of a phase are run R
times interleaved (the host's speed drifts); the table shows each variant's median window, the
ratios are the medians over the repeats, with their range."""
import argparse
import json
import math
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from bench.dem_overhead import timed_run

# the states' times: flowing, on the net (the debris reaches it at about 0.9 s), the deposit
PHASE_TIMES_S = {"flow": 0.3, "impact": 1.2, "deposit": 5.0}
PROJECT_ENGINES = ("reporters", "bond_breakage", "debris_removal", "watchdog", "fluid_coupling", "velocity_mark")


def _scene(preset, out_dir):
    from sim import debris_impact
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset,
         "fluid": "mixture", "out_dir": out_dir}
    return debris_impact.scene_from_params(p)


def _run_to(built, time_s):
    """Run to the first exchange at or after ``time_s`` and checkpoint there (the fluid's
    fields written at that exchange, as ``sim.run`` does)."""
    from yade import O
    from sim.checkpoint import save_checkpoint
    unit = built.coupling_interval_steps
    n = unit * math.ceil((time_s - O.time) / O.dt / unit)
    built.coupling.write_fields_at_iter = O.iter + n
    O.run(n, True)
    save_checkpoint(built)


def prepare(preset, out_dir, times_s):
    """Checkpoints at each of ``times_s``: ``out_dir`` copied to ``out_dir``_<k> after each."""
    from sim.build import build
    built = build(_scene(preset, out_dir))
    for k, t in enumerate(times_s):
        _run_to(built, t)
        shutil.rmtree(f"{out_dir}_{k}", ignore_errors=True)     # a state of an earlier preparation
        shutil.copytree(out_dir, f"{out_dir}_{k}")
    built.coupling.stop()
    built.writer.close()
    print(json.dumps({"prepared": list(times_s)}))


def ensure_states(preset, states, times_s=(PHASE_TIMES_S["flow"], PHASE_TIMES_S["impact"])):
    """Prepare the states at ``times_s`` (``states``_0, _1, ...) unless all are there, in a
    1-thread process."""
    if not all(os.path.isdir(f"{states}_{k}") for k in range(len(times_s))):
        os.makedirs(states, exist_ok=True)
        in_process(1, f"prepare({preset!r}, {states!r}, {list(times_s)!r})")


def measure(preset, out_dir, phase, variant, steps, verlet_dist=None, interval_steps=None):
    """One window of ``variant`` ('project' or 'bare') from checkpoint ``phase`` of
    ``prepare``: put back in ``out_dir`` (the scene names its folder). ``verlet_dist``: the
    collider's ``verletDist`` for the window (YADE's meaning: < 0 a multiple of the smallest
    sphere's radius, > 0 a length in m), the scene's if None. ``interval_steps``: the DEM steps
    between two exchanges from the resumed state on, the scene's if None."""
    from yade import O
    from sim.checkpoint import resume
    shutil.rmtree(out_dir)
    shutil.copytree(f"{out_dir}_{phase}", out_dir)
    built = resume(_scene(preset, out_dir))
    if variant == "bare":
        for label in PROJECT_ENGINES + drag_response_labels(built):
            O.labeledEngine(label).dead = True
    collider = O.labeledEngine("collider")
    if verlet_dist is not None:
        collider.verletDist = verlet_dist
    if interval_steps is not None:       # the state stands at an exchange: the next is that far on
        built.coupling_interval_steps = interval_steps
        O.labeledEngine("fluid_coupling").iterPeriod = interval_steps
    unit = built.coupling_interval_steps
    O.run(unit, True)                      # one exchange, so the solver is warm (and the bounds redone)
    wall0, exchanges0 = dict(built.coupling.wall), built.coupling.exchanges
    steps = unit * max(1, steps // unit)
    sorts0 = collider.numAction
    wall = timed_run(steps)
    bodies = int(built.debris.alive.sum()) + len(built.placed.body_ids)
    out = {"variant": variant, "time_s": O.time, "steps": steps, "wall_s": wall, "bodies": bodies,
           "interactions": len(O.interactions), "real_interactions": O.interactions.countReal(),
           "particle_steps_per_s": bodies * steps / wall, "dt_s": O.dt,
           "coupling_interval_steps": unit, "exchanges": built.coupling.exchanges - exchanges0,
           "verlet_dist": collider.verletDist,
           "sorts_per_100_steps": 100.0 * (collider.numAction - sorts0) / steps,
           "engines_s": {e.label: e.execTime * 1e-9 for e in O.engines if e.label},
           "coupling_s": {k: built.coupling.wall[k] - wall0[k] for k in wall0}}
    built.coupling.client.kill()
    built.writer.close()
    print(json.dumps(out))


def drag_response_labels(built):
    """The per-step drag response's engines (``sim.engines.drag_response``): the coupling's,
    dead in the bare run with the exchange."""
    from sim.engines.drag_response import LABEL
    return () if built.drag_response is None else tuple(LABEL.format(k) for k in range(built.drag_response.count))


def in_process(threads, call, module="bench.paper_profile"):
    """Run ``call`` (with ``module``'s names) in a fresh process on ``threads`` OpenMP threads;
    its last line of output, as JSON."""
    code = f"from {module} import *; {call}"
    proc = subprocess.run([sys.executable, "-c", code], check=True, capture_output=True, text=True,
                          env=dict(os.environ, OMP_NUM_THREADS=str(threads)))
    return json.loads(proc.stdout.strip().splitlines()[-1])


def against_reference(windows, reference):
    """The median window of ``windows`` (by ``wall_ms_step``) with every repeat's wall time, and
    the median and range of each repeat's ratio to ``reference``'s window of the same repeat."""
    med = sorted(windows, key=lambda w: w["wall_ms_step"])[len(windows) // 2]
    ratios = sorted(w["wall_ms_step"] / r["wall_ms_step"] for w, r in zip(windows, reference))
    return ({**med, "wall_ms_step_all": [w["wall_ms_step"] for w in windows]},
            statistics.median(ratios), [ratios[0], ratios[-1]])


def interleaved(variants, window, repeats, ratio_key, name=str):
    """``window(v)`` for every variant, ``repeats`` rounds in turn (the host's speed drifts);
    per variant, keyed ``name(v)``, its median window (``against_reference``) with the median
    and the range of each repeat's ratio to the first variant's window, as ``ratio_key`` and
    ``<ratio_key>_range``."""
    reps = {v: [] for v in variants}
    for _ in range(repeats):
        for v in variants:
            reps[v].append(window(v))
    rows = {}
    for v, ws in reps.items():
        med, ratio, lo_hi = against_reference(ws, reps[variants[0]])
        rows[name(v)] = {**med, ratio_key: ratio, f"{ratio_key}_range": lo_hi}
    return rows


def median_window(reps):
    """Per variant, the repeat with the median wall time (its engine split shown in the table)."""
    out = {}
    for key in reps[0]:
        runs = sorted((r[key] for r in reps), key=lambda w: w["wall_s"])
        out[key] = dict(runs[len(runs) // 2], wall_s_all=[w["wall_s"] for w in runs])
    return out


def markdown(results):
    """The README's table: per phase and thread count, each part's share of the project run's
    wall time, the run's rate, and its cost against bare YADE on the same state."""
    cols = [(phase, threads) for phase in results["phases"] for threads in (1, 2)]
    reps = max(results["phases"][ph].get("repeats", 1) for ph in results["phases"])
    head = "| part | " + " | ".join(f"{ph}, {th} thread{'s' * (th > 1)}" for ph, th in cols) + " |"
    lines = [head, "|---" * (len(cols) + 1) + "|"]
    runs = [results["phases"][ph][f"project_threads_{th}"] for ph, th in cols]
    bare = [results["phases"][ph][f"bare_threads_{th}"] for ph, th in cols]
    def grouped(engines_s):        # the drag response's levels as one row
        out = {}
        for label, t in engines_s.items():
            key = "drag_response_*" if label.startswith("drag_response_") else label
            out[key] = out.get(key, 0.0) + t
        return out
    shares = [grouped(r["engines_s"]) for r in runs]
    parts = [k for k in shares[0] if any(sh.get(k, 0.0) > 0 for sh in shares)]
    for part in parts:
        lines.append(f"| `{part}` | " + " | ".join(f"{100 * sh.get(part, 0.0) / r['wall_s']:.1f} %"
                                                   for sh, r in zip(shares, runs)) + " |")
    for key in ("gather_s", "exchange_s", "fluid_wait_s", "fluid_solver_s"):
        lines.append(f"| coupling: {key[:-2].replace('_', ' ')} | "
                     + " | ".join(f"{100 * r['coupling_s'][key] / r['wall_s']:.1f} %" for r in runs) + " |")
    lines.append("| ms per step (project) | " + " | ".join(f"{1e3 * r['wall_s'] / r['steps']:.2f}" for r in runs) + " |")
    lines.append("| ms per step (bare YADE) | " + " | ".join(f"{1e3 * b['wall_s'] / b['steps']:.2f}" for b in bare) + " |")
    def ratio(ph, th):
        rows = results["phases"][ph]
        lo_hi = rows.get(f"ratio_threads_{th}_range")
        return f"{rows[f'ratio_threads_{th}']:.3f}" + (f" ({lo_hi[0]:.2f}-{lo_hi[1]:.2f})" if lo_hi and rows.get("repeats", 1) > 1 else "")
    lines.append("| project / bare (median over repeats, range) | " + " | ".join(ratio(ph, th) for ph, th in cols) + " |")
    def one_over_two(ph):
        rows = results["phases"][ph]
        if "project_1_over_2_threads" not in rows:       # measured before the bench kept it
            return ""
        lo, hi = rows["project_1_over_2_threads_range"]
        return f"{rows['project_1_over_2_threads']:.3f} ({lo:.2f}-{hi:.2f})"
    if reps > 1:
        lines.append("| project 1 thread / 2 threads (median over repeats, range) | " + " | ".join(
            one_over_two(ph) if th == 1 else "" for ph, th in cols) + " |")
    lines.append("| bare M particle-steps/s | " + " | ".join(f"{b['particle_steps_per_s'] / 1e6:.2f}" for b in bare) + " |")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--flow-s", type=float, default=PHASE_TIMES_S["flow"])
    ap.add_argument("--impact-s", type=float, default=PHASE_TIMES_S["impact"])
    ap.add_argument("--deposit-s", type=float, default=PHASE_TIMES_S["deposit"])
    ap.add_argument("--window-steps", type=int, default=3000)
    ap.add_argument("--out", default=str(pathlib.Path(__file__).with_name("paper_profile_results.json")))
    ap.add_argument("--states", help="a folder to keep the prepared states in (and reuse them from: "
                                     "the slow part, which need not run on an idle machine)")
    ap.add_argument("--prepare-only", action="store_true")
    ap.add_argument("--repeats", type=int, default=1, help="interleaved repeats of the four windows of a phase")
    ap.add_argument("--phases", nargs="*", choices=("flow", "impact", "deposit"),
                    help="measure only these phases (the others' results in --out are kept)")
    a = ap.parse_args(argv)
    base = a.states or tempfile.mkdtemp(prefix="paper_profile_")
    phases = {"flow": a.flow_s, "impact": a.impact_s, "deposit": a.deposit_s}
    ensure_states(a.preset, base, list(phases.values()))
    if a.prepare_only:
        return
    before = json.loads(pathlib.Path(a.out).read_text()) if a.phases and os.path.exists(a.out) else {}
    results = {"preset": a.preset, "scene": "35 deg mixture, phi 0.4983, Barrier I",
               "date": time.strftime("%Y-%m-%d"), "cpus": os.cpu_count(),
               "phases": {ph: {"date": before.get("date"), **rows} for ph, rows in before.get("phases", {}).items()
                          if before.get("preset") == a.preset and ph not in a.phases}}
    for k, (phase, t) in enumerate(phases.items()):
        if a.phases and phase not in a.phases:
            continue
        reps = []
        for _ in range(a.repeats):         # interleaved: the host's speed drifts between windows
            rep = {}
            for threads in (1, 2):
                for variant in ("project", "bare"):
                    rep[f"{variant}_threads_{threads}"] = in_process(
                        threads, f"measure({a.preset!r}, {base!r}, {k}, {variant!r}, {a.window_steps!r})")
            reps.append(rep)
        rows = median_window(reps)
        for threads in (1, 2):
            ratios = sorted(r[f"project_threads_{threads}"]["wall_s"] / r[f"bare_threads_{threads}"]["wall_s"] for r in reps)
            rows[f"ratio_threads_{threads}"] = ratios[len(ratios) // 2]
            rows[f"ratio_threads_{threads}_range"] = [ratios[0], ratios[-1]]
        one_two = sorted(r["project_threads_1"]["wall_s"] / r["project_threads_2"]["wall_s"] for r in reps)
        rows["project_1_over_2_threads"], rows["project_1_over_2_threads_range"] = one_two[len(one_two) // 2], [one_two[0], one_two[-1]]
        rows["repeats"], rows["date"] = a.repeats, time.strftime("%Y-%m-%d")
        results["phases"][phase] = rows
        print(f"[paper_profile] {phase} (t = {t:g} s), {a.repeats} interleaved repeats: project/bare "
              f"{rows['ratio_threads_1']:.3f} (1 thread), {rows['ratio_threads_2']:.3f} (2 threads); "
              f"project 1 thread / 2 threads {rows['project_1_over_2_threads']:.3f}", flush=True)
    results["phases"] = {ph: results["phases"][ph] for ph in phases if ph in results["phases"]}
    pathlib.Path(a.out).write_text(json.dumps(results, indent=2))
    print(markdown(results))


if __name__ == "__main__":
    main()
