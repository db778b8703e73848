"""The cost model of ``sim.cost``: its rates fitted on whole runs of a few presets, then checked
on whole runs of others, each alone on the machine, with 1 and with 2 OpenMP threads.

    /usr/bin/python3 -m bench.cost_model [--threads N ...] [--only NAME ...] [--fit]
        -> bench/cost_model_results.json (every run and the check), sim/cost_rates.json (the rates)

Each run is a fresh process (``run_one``) that builds the 35 deg, phi 0.4983, Barrier I scene
and runs it whole; its record keeps what the fit needs from its HDF5 ``series/cost`` (wall time,
steps, bodies, interactions and real ones at every report) and ``series/fluid`` (the coupling's
gather, exchange, waiting and solver times), by report interval (``segments``), so that ``--fit``
needs no run file. Rates, from the CALIBRATION runs (whole runs, one or more per scene size):
the DEM's time per step as t_0 + c_pair (I - R) + c_real R per size, a least-squares fit over
the report intervals of that size's runs (flow and deposit), relative to each interval's time,
with c_move N dt, the collider's part, fitted on the size run at two steps (the paper's:
`design` for 1.5 s and `paper_fast` whole); the solver's share k of the cores (the DEM's time
per second of the solver's beside it) from the dry and the coupled runs of each size that has
both, linear in log G between them; the interactions per grain (beyond
the bonds), the exchange's time and the fluid step's, each at the runs' sizes (grains, cells);
and the contacts per grain along each size's longest run.
The check predicts every run from its scene alone (steps, grains, nodes, bonds, end time,
exchanges, cells, fluid steps per exchange) and compares with its measured stepping wall time,
whole and by part, and each report interval's DEM time from that interval's own state
(``interval_ratios``: their spread shows a host that changed speed during the run); the whole
runs' checks go to the rates as ``whole_runs``, which describe() quotes beside its estimate of
the same preset and fluid. Runs already in the results file are not rerun unless named with
--only; a record without report intervals (an older one) is checked, not fitted. This host's
speed drifts by up to 2x within hours, so every run is bracketed by bare YADE's rate
(``bench.bare_rate``) just before and after it: a bracketed calibration run is fitted with its times scaled to the calibration's bare rate (``at_bare_M``),
and the check also scales the prediction by that rate over the run's (``host_factor``,
``host_scaled_error``)."""
import argparse
import json
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

from base.host import cpu_model, stolen_cpu_s
from bench.bare_rate import bare_rates, prepared_state

HERE = pathlib.Path(__file__).parent
RESULTS = HERE / "cost_model_results.json"
RATES_PATH = HERE.parent / "sim" / "cost_rates.json"
RUNS = {   # name: (preset, fluid, end_time_s or None for the preset's)
    "test_dry": ("test", "dry", None),
    "test_mixture": ("test", "mixture", None),
    "reference_mixture": ("reference", "mixture", None),
    "quick_dry": ("quick", "dry", None),
    "study_dry": ("study", "dry", None),
    "study_mixture": ("study", "mixture", None),
    "design_dry_1.5s": ("design", "dry", 1.5),
    "design_mixture_1.5s": ("design", "mixture", 1.5),
    "design_mixture_7.5s": ("design", "mixture", 7.5),
    "paper_fast_mixture": ("paper_fast", "mixture", None),
    "paper_mixture": ("paper", "mixture", None),
}
# whole runs, one per scene size, dry and coupled where the solver's share is fitted (the first,
# the study's and the paper's), the paper's at two steps (the collider's share; the 1.5 s runs'
# flow, the whole run's deposit)
CALIBRATION = ("test_dry", "test_mixture", "reference_mixture", "study_dry", "study_mixture", "design_dry_1.5s",
               "design_mixture_1.5s", "paper_fast_mixture")
SEGMENTS = 20             # report intervals a record keeps for the fit
BRACKET_REPEATS = 3       # bare-rate windows just before and just after each run
# checked on the others: quick whole, and at the paper's scale the whole 7.5 s `design` and `paper` runs
RUNS_BY_THREADS = {1: list(RUNS), 2: list(RUNS)}


def run_one(name, out_dir):
    """Build and run RUNS[name] whole in this process; print its record as JSON."""
    from yade import O
    from sim import debris_impact
    from sim.build import build
    from sim.run import run
    preset, fluid, end = RUNS[name]
    p = {**debris_impact.DEFAULTS, **debris_impact.PRESETS[preset], "preset": preset, "fluid": fluid,
         "out_dir": out_dir, "tag": "_cost"}
    if end is not None:
        p["end_time_s"] = end
    built = build(debris_impact.scene_from_params(p))
    coupled = built.coupling is not None
    from sim.cost import fluid_steps_per_exchange
    rec = dict(name=name, preset=preset, fluid=fluid, end_time_s=built.scene.run.end_time_s, dt_s=built.dt_s,
               grains=len(built.debris.ids), nodes=len(built.placed.body_ids),
               bonds=len(built.placed.bond_body_ids), cells=built.coupling.mesh.n_cells if coupled else 0,
               interval_steps=built.coupling_interval_steps if coupled else 0,
               fluid_steps_per_exchange=fluid_steps_per_exchange(built.coupling_interval_steps * built.dt_s,
                                                                 built.fluid_spec.max_delta_t_s) if coupled else 0)
    wall = run(built, progress=False)
    rec.update(steps=int(O.iter), wall_s=float(wall), exchanges=built.coupling.exchanges if coupled else 0)
    rec.update(_aggregates(built.scene.outputs.h5_path, rec["grains"], rec["bonds"]))
    print("COST_RECORD " + json.dumps(rec), flush=True)


FLUID_PARTS = ("gather_s", "exchange_s", "fluid_wait_s", "fluid_solver_s")


def _series(h5_path):
    """series/cost and the cumulative coupling times of series/fluid (zeros for a dry run),
    at every report."""
    import h5py
    with h5py.File(h5_path, "r") as f:
        c = {k: f["series/cost"][k][:, 0].astype(float)
             for k in ("time_s", "steps", "wall_s", "bodies", "interactions", "real_interactions")}
        for k in FLUID_PARTS:
            c[k] = (f["series/fluid"][f"wall_{k}"][:, 0].astype(float) if "series/fluid" in f
                    else np.zeros_like(c["steps"]))
    return c


PROFILE_POINTS = 101      # times a contacts profile keeps, evenly spaced over the run


def contacts_profile(c, grains, bonds):
    """The contacts per grain (real interactions beyond the bonds) along the simulated time."""
    return resampled({"grains": grains, "time_s": c["time_s"],
                      "per_grain": np.maximum(0.0, c["real_interactions"] - bonds) / grains})


def resampled(profile):
    """A profile at PROFILE_POINTS even times over its span."""
    t = np.linspace(profile["time_s"][0], profile["time_s"][-1], PROFILE_POINTS)
    return {"grains": profile["grains"], "time_s": [float(x) for x in t],
            "per_grain": [float(x) for x in np.interp(t, profile["time_s"], profile["per_grain"])]}


def _aggregates(h5_path, grains, bonds):
    """What the fit reads from a run's HDF5 file: step-weighted mean bodies and interactions, the
    DEM's own wall time, the exchanges' and the solver's, whole and by report interval."""
    c = _series(h5_path)
    d_steps = np.diff(c["steps"])
    mean = {k: float(np.sum(0.5 * (c[k][1:] + c[k][:-1]) * d_steps) / np.sum(d_steps))
            for k in ("bodies", "interactions", "real_interactions")}
    dem = c["wall_s"] - c["gather_s"] - c["exchange_s"] - c["fluid_wait_s"]
    cuts = np.unique(np.linspace(0, len(c["steps"]) - 1, SEGMENTS + 1).astype(int))
    segments = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        sl = slice(a, b + 1)
        steps = float(c["steps"][b] - c["steps"][a])
        if steps > 0:
            segments.append(dict(steps=steps, dem_wall_s=float(dem[b] - dem[a]),
                                 solver_s=float(c["fluid_solver_s"][b] - c["fluid_solver_s"][a]),
                                 **{k: float(np.mean(c[k][sl])) for k in ("bodies", "interactions", "real_interactions")}))
    coupling = float(c["gather_s"][-1] + c["exchange_s"][-1])
    return dict(mean_bodies=mean["bodies"], mean_interactions=mean["interactions"],
                mean_real_interactions=mean["real_interactions"],
                reported_wall_s=float(c["wall_s"][-1] - c["wall_s"][0]), reported_steps=int(c["steps"][-1] - c["steps"][0]),
                coupling_s=coupling, fluid_wait_s=float(c["fluid_wait_s"][-1]), solver_s=float(c["fluid_solver_s"][-1]),
                dem_wall_s=float(dem[-1] - dem[0]), segments=segments,
                contacts_profile=contacts_profile(c, grains, bonds))


def _table(points):
    """[[x, y], ...] ascending in x, the points of one size (x within 10 %) averaged."""
    out = []
    for x, y in sorted(points):
        if out and x < 1.1 * out[-1][0]:
            n = out[-1][2]
            out[-1] = [(out[-1][0] * n + x) / (n + 1), (out[-1][1] * n + y) / (n + 1), n + 1]
        else:
            out.append([x, y, 1])
    return [[float(x), float(y)] for x, y, _ in out]


def _nnls_rows(intervals, columns, known=()):
    """Least-squares rows of the report intervals ((interval, its run's record) pairs), relative
    to each one's DEM time per step (so that every size counts alike), the ``known`` terms
    ((coefficient, column) pairs) taken off."""
    rows, target = [], []
    for g, rec in intervals:
        per_step = g["dem_wall_s"] / g["steps"]
        rows.append([col(g, rec) / per_step for col in columns])
        target.append(1.0 - sum(k * col(g, rec) for k, col in known) / per_step)
    return np.array(rows), np.array(target)


def _one(g, rec):
    return 1.0


def _pairs(g, rec):
    return max(0.0, g["interactions"] - g["real_interactions"])


def _real(g, rec):
    return g["real_interactions"]


def _moved(g, rec):
    """Bodies x the step: what the collider's sorts per step go with (the distance a body moves
    in a step against its sweep)."""
    return g["bodies"] * rec["dt_s"]


def _solver(g, rec):
    return g["solver_s"] / g["steps"]


DEM_TERMS = (("base_s", _one), ("pair_s", _pairs), ("real_s", _real))     # per scene size


def fit(records):
    """The rates from the CALIBRATION runs' records."""
    from scipy.optimize import nnls
    cal = [r for r in records if r["name"] in CALIBRATION]
    terms = [c for _, c in DEM_TERMS]
    groups = _size_groups(cal)
    # the solver's share of the cores at each size run dry and coupled, in log G between them
    fitted = [(math.log(group[0]["grains"]), float(nnls(*_nnls_rows([(g, r) for r in group for g in r["segments"]],
                                                                    terms + [_moved, _solver]))[0][-1]))
              for group in groups if len({bool(r["exchanges"]) for r in group}) == 2]
    if not fitted:
        raise ValueError(f"no scene size among {', '.join(CALIBRATION)} was run both dry and coupled: "
                         f"the solver's share cannot be fitted")
    shares = [float(np.interp(math.log(group[0]["grains"]), *zip(*fitted))) for group in groups]
    share_of = {r["name"]: k for group, k in zip(groups, shares) for r in group}

    def solver_part(g, rec):
        return share_of[rec["name"]] * _solver(g, rec)
    # the collider's share from the sizes run at two steps or more (alone it follows the constant)
    stepped = [(g, r) for group in groups if len({r["dt_s"] for r in group}) > 1 for r in group for g in r["segments"]]
    moved = float(nnls(*_nnls_rows(stepped, terms + [_moved], [(1.0, solver_part)]))[0][-1]) if stepped else 0.0
    sizes = []
    for group, share in zip(groups, shares):
        rows = _nnls_rows([(g, r) for r in group for g in r["segments"]], terms,
                          [(1.0, solver_part), (moved, _moved)])
        coef, _ = nnls(*rows)
        sizes.append(dict(grains=group[0]["grains"], **{k: float(v) for (k, _), v in zip(DEM_TERMS, coef)},
                          solver_share=share))
    coupled = [r for r in cal if r["exchanges"]]
    per_grain = _table((r["grains"], (r["mean_interactions"] - r["bonds"]) / r["grains"]) for r in cal)
    profiles = [resampled(max((r["contacts_profile"] for r in group), key=lambda p: p["time_s"][-1]))
                for group in groups]
    return dict(dem_step=sizes, moved_s_per_s=moved, interactions_per_grain=per_grain,
                contacts_per_grain=profiles,
                exchange_s=_table((r["grains"], r["coupling_s"] / r["exchanges"]) for r in coupled),
                fluid_step_s=_table((r["cells"], r["solver_s"] / r["exchanges"] / (r.get("fluid_steps_per_exchange") or 1))
                                    for r in coupled))


def _size_groups(records):
    """The records by scene size, ascending: grains within 10 % are one size."""
    groups = []
    for r in sorted(records, key=lambda r: r["grains"]):
        if groups and r["grains"] < 1.1 * groups[-1][0]["grains"]:
            groups[-1].append(r)
        else:
            groups.append([r])
    return groups


def _scene_of(rec):
    """What sim.cost predicts a record's run from: its scene alone."""
    return dict(steps=rec["steps"], grains=rec["grains"], bonds=rec["bonds"], nodes=rec["nodes"],
                end_time_s=rec["end_time_s"], exchanges=rec["exchanges"], cells=rec["cells"],
                fluid_steps=rec.get("fluid_steps_per_exchange") or 1)


def predict(rates, rec):
    """A record's stepping wall time predicted from its scene alone."""
    from sim import cost
    return cost.predicted_wall_s(rates, **_scene_of(rec))


def interval_ratios(rates, rec):
    """Measured over predicted DEM time a step in each of a record's report intervals, each
    predicted from that interval's own bodies, interactions, real ones and solver time: on a
    steady host they stay alike through flow and deposit; intervals apart at the same state
    are the host's doing (an episode the bracket around the run does not see)."""
    from sim import cost
    return [g["dem_wall_s"] / g["steps"] /
            cost.dem_step_s(rates, rec["grains"], g["interactions"], g["real_interactions"], g["bodies"],
                            rec["dt_s"], g["solver_s"] / g["steps"])
            for g in rec.get("segments", []) if g["steps"] > 0]


def check(records, rates, bare_M=None):
    """Every run predicted from its scene, whole and by part, against what it measured; with
    ``bare_M`` (the calibration host's bare rate) and the run's own bracket, also the whole
    prediction scaled by how much slower or faster the host ran bare YADE beside the run."""
    from sim import cost
    out = {}
    for rec in records:
        beside = bare_M_beside(rec)
        host_factor = bare_M / beside if bare_M and beside else None
        inter, real, _, per_step = cost.predicted_step(rates, **_scene_of(rec))
        dem = rec["reported_steps"] * per_step
        pred = predict(rates, rec)
        out[rec["name"]] = dict(measured_wall_s=rec["wall_s"], predicted_wall_s=pred, error=pred / rec["wall_s"] - 1,
                                dem_error=dem / rec["dem_wall_s"] - 1,
                                interactions_error=inter / rec["mean_interactions"] - 1,
                                real_interactions_error=(real / rec["mean_real_interactions"] - 1
                                                         if "mean_real_interactions" in rec else None),
                                exchange_error=(cost.exchange_s(rates, rec["grains"]) * rec["exchanges"] / rec["coupling_s"] - 1
                                                if rec["exchanges"] else None),
                                host_factor=host_factor,
                                host_scaled_error=pred * host_factor / rec["wall_s"] - 1 if host_factor else None,
                                calibration=rec["name"] in CALIBRATION)
        ratios = interval_ratios(rates, rec)
        if ratios:
            out[rec["name"]]["interval_ratios"] = dict(median=float(np.median(ratios)), min=min(ratios), max=max(ratios),
                                                       by_interval=ratios)
    return out


def _measure(name, threads, out_dir, bare_state):
    """One run of RUNS[name] in a fresh process, with bare YADE's rate on this host measured
    just before and just after it (``bench.bare_rate``, BRACKET_REPEATS each)."""
    bare_before = bare_rates(bare_state, BRACKET_REPEATS)
    t0, stolen0 = time.time(), stolen_cpu_s()
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    proc = subprocess.run([sys.executable, "-c", f"from bench.cost_model import run_one; run_one({name!r}, {out_dir!r})"],
                          cwd=HERE.parent, env=env, capture_output=True, text=True)
    line = [ln for ln in proc.stdout.splitlines() if ln.startswith("COST_RECORD ")]
    if proc.returncode or not line:
        sys.exit(f"{name}: failed\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
    rec = json.loads(line[0][len("COST_RECORD "):])
    rec["process_wall_s"] = time.time() - t0
    rec["stolen_cpu_s"] = stolen_cpu_s() - stolen0     # other guests' share of this host during the run
    rec["bare_M_before"] = [r / 1e6 for r in bare_before]
    rec["bare_M_after"] = [r / 1e6 for r in bare_rates(bare_state, BRACKET_REPEATS)]
    return rec


def bare_M_beside(rec):
    """The median of bare YADE's rates measured just before and after a record's run [M
    particle-steps/s], or None for a record made before the runs were bracketed."""
    rates = rec.get("bare_M_before", []) + rec.get("bare_M_after", [])
    return float(np.median(rates)) if rates else None


TIMES_S = ("wall_s", "reported_wall_s", "dem_wall_s", "coupling_s", "fluid_wait_s", "solver_s")


def at_bare_M(rec, bare_M):
    """A record as run on a host running bare YADE at ``bare_M``: its times scaled by its
    bracket's rate over ``bare_M`` (a record without the bracket as it is: it is taken to
    have met the calibration's rate)."""
    beside = bare_M_beside(rec)
    if not beside or not bare_M:
        return rec
    f = beside / bare_M
    out = dict(rec, **{k: f * rec[k] for k in TIMES_S if k in rec})
    if "segments" in rec:
        out["segments"] = [dict(g, dem_wall_s=f * g["dem_wall_s"], solver_s=f * g["solver_s"]) for g in rec["segments"]]
    return out


def calibration_bare_M(records, fallback):
    """The host's bare rate the rates were fitted at: the median over the calibration runs'
    brackets when every one has them, else ``fallback`` (the rate recorded when they ran)."""
    beside = [bare_M_beside(r) for r in records if r["name"] in CALIBRATION]
    return float(np.median(beside)) if beside and None not in beside else fallback


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--threads", nargs="*", type=int, default=[1, 2], choices=sorted(RUNS_BY_THREADS))
    ap.add_argument("--only", nargs="*", default=None, help="run these (again); default: those not yet run")
    ap.add_argument("--fit", action="store_true", help="only fit and check the runs already recorded")
    ap.add_argument("--out-dir", default=os.path.join(tempfile.gettempdir(), "debrisflow_cost_runs"))
    a = ap.parse_args()
    done = json.loads(RESULTS.read_text()) if RESULTS.exists() else {"threads": {}}
    os.makedirs(a.out_dir, exist_ok=True)
    old = json.loads(RATES_PATH.read_text()) if RATES_PATH.exists() else {"threads": {}}
    if "bare_M_particle_steps_s" in old:       # the rate the calibration runs met, kept
        bare_fallback = old["bare_M_particle_steps_s"]
    else:
        overhead = json.loads((HERE / "dem_overhead_results.json").read_text())
        bare_fallback = float(np.median(overhead["threads_1"]["bare_particle_steps_per_s"])) / 1e6
    rates_file = {"machine": f"{cpu_model()}, {os.cpu_count()} cpus",
                  "date": old.get("date", time.strftime("%Y-%m-%d")) if a.fit else time.strftime("%Y-%m-%d"),
                  "bare_M_particle_steps_s": bare_fallback, "threads": {}}
    bare_state = None
    for threads in a.threads:
        mine = done["threads"].setdefault(str(threads), {"runs": {}})
        names = RUNS_BY_THREADS[threads]
        todo = [] if a.fit else [n for n in (a.only if a.only else [n for n in names if n not in mine["runs"]])
                                 if n in names]
        for name in todo:
            bare_state = bare_state or prepared_state()
            mine["runs"][name] = _measure(name, threads, a.out_dir, bare_state)
            RESULTS.write_text(json.dumps(done, indent=2))
            rec = mine["runs"][name]
            print(f"{threads} thread(s) {name}: {rec['steps']} steps in {rec['wall_s']:.0f} s", flush=True)
        if not all("segments" in mine["runs"].get(n, {}) for n in CALIBRATION):
            print(f"{threads} thread(s): the calibration runs {', '.join(CALIBRATION)} are not all recorded "
                  f"by report interval: run them (--only)")
            continue
        records = list(mine["runs"].values())
        date = time.strftime("%Y-%m-%d") if todo else mine.get("date", time.strftime("%Y-%m-%d"))
        if threads == 1:
            rates_file["bare_M_particle_steps_s"] = calibration_bare_M(records, bare_fallback)
        bare_M = rates_file["bare_M_particle_steps_s"]
        rates = fit([at_bare_M(r, bare_M) for r in records])
        checked = check(records, rates, bare_M)
        # what describe() quotes beside its estimate of a case with a whole run checked here
        rates["whole_runs"] = {f"{mine['runs'][n]['preset']} {mine['runs'][n]['fluid']}":
                               {"run": n, "measured_wall_s": c["measured_wall_s"],
                                "predicted_wall_s": c["predicted_wall_s"], "date": date}
                               for n, c in checked.items() if not c["calibration"]}
        mine.update(rates=rates, check=checked, date=date)
        rates_file["threads"][str(threads)] = mine["rates"]
        RESULTS.write_text(json.dumps(done, indent=2))
        for name, c in mine["check"].items():
            parts = f"DEM {100 * c['dem_error']:+.1f} %, interactions {100 * c['interactions_error']:+.1f} %"
            if c["real_interactions_error"] is not None:
                parts += f", real ones {100 * c['real_interactions_error']:+.1f} %"
            if c["exchange_error"] is not None:
                parts += f", exchanges {100 * c['exchange_error']:+.1f} %"
            if c["host_scaled_error"] is not None:
                parts += f"; x {c['host_factor']:.2f} for the host's bare rate beside: {100 * c['host_scaled_error']:+.1f} %"
            if "interval_ratios" in c:
                r = c["interval_ratios"]
                parts += f"; by report interval x {r['median']:.2f} ({r['min']:.2f}-{r['max']:.2f})"
            print(f"{threads} thread(s) {name:22s} measured {c['measured_wall_s']:8.0f} s predicted "
                  f"{c['predicted_wall_s']:8.0f} s ({100 * c['error']:+.1f} %; {parts})"
                  f"{' (calibration)' if c['calibration'] else ''}")
    rates_file["threads"] = {**old["threads"], **rates_file["threads"]}
    if "rows_beside" in old:       # bench/row_costs.py's, kept until it is rerun
        rates_file["rows_beside"] = old["rows_beside"]
    RATES_PATH.write_text(json.dumps(rates_file, indent=2) + "\n")


if __name__ == "__main__":
    main()
