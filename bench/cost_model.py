"""The cost model of ``sim.cost``: its rates fitted on whole runs of small presets, then checked
on whole runs of larger ones, each alone on the machine with one OpenMP thread.

    /usr/bin/python3 -m bench.cost_model [--only NAME ...] [--fit]
        -> bench/cost_model_results.json (every run and the check), sim/cost_rates.json (the rates)

Each run is a fresh process (``run_one``) that builds the 35 deg, phi 0.4983, Barrier I scene
and runs it whole; its HDF5 ``series/cost`` (wall time, steps, bodies, interactions at every
report) and ``series/fluid`` (the coupling's gather, exchange and solver times) are what the
fit reads. Rates: the DEM's wall time per step, less the coupling's, against bodies and
interactions by least squares over the report windows of the CALIBRATION runs; the exchange's
per grain and the solver's per cell from their totals; interactions per grain (beyond the bonds)
as their mean. The check predicts every run from its scene alone (steps, bodies, grains, bonds,
exchanges, cells) and compares with its measured stepping wall time. Runs already in the
results file are not rerun unless named with --only."""
import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).parent
RESULTS = HERE / "cost_model_results.json"
RUNS = {   # name: (preset, fluid, end_time_s or None for the preset's)
    "test_dry": ("test", "dry", None),
    "test_mixture": ("test", "mixture", None),
    "reference_mixture": ("reference", "mixture", None),
    "quick_dry": ("quick", "dry", None),
    "study_mixture": ("study", "mixture", None),
    "design_mixture_1.5s": ("design", "mixture", 1.5),
}
CALIBRATION = ("test_dry", "test_mixture", "reference_mixture")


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
    rec = dict(name=name, preset=preset, fluid=fluid, end_time_s=built.scene.run.end_time_s, dt_s=built.dt_s,
               grains=len(built.debris.ids), nodes=len(built.placed.body_ids),
               bonds=len(built.placed.bond_body_ids), cells=built.coupling.mesh.n_cells if coupled else 0,
               interval_steps=built.coupling_interval_steps if coupled else 0)
    wall = run(built, progress=False)
    rec.update(steps=int(O.iter), wall_s=float(wall), exchanges=built.coupling.exchanges if coupled else 0,
               h5=built.scene.outputs.h5_path)
    print("COST_RECORD " + json.dumps(rec), flush=True)


def _series(h5_path):
    import h5py
    with h5py.File(h5_path, "r") as f:
        out = {k: f["series/cost"][k][:, 0] for k in ("steps", "wall_s", "bodies", "interactions")}
        if "series/fluid" in f:
            fl = f["series/fluid"]
            out["coupling_s"] = fl["wall_gather_s"][:, 0] + fl["wall_exchange_s"][:, 0]
            out["solver_s"] = fl["wall_fluid_solver_s"][:, 0]
    return out


def fit(records):
    """The rates from the CALIBRATION runs' series."""
    rows, ys, weights, per_grain = [], [], [], []
    exchange, solver = [], []
    for rec in (r for r in records if r["name"] in CALIBRATION):
        s = _series(rec["h5"])
        d_steps = np.diff(s["steps"])
        ok = d_steps > 0
        d_wall = np.diff(s["wall_s"]) - (np.diff(s["coupling_s"]) if "coupling_s" in s else 0.0)
        bodies = 0.5 * (s["bodies"][1:] + s["bodies"][:-1])
        inter = 0.5 * (s["interactions"][1:] + s["interactions"][:-1])
        rows += list(np.column_stack([bodies, inter])[ok])
        ys += list((d_wall / np.maximum(d_steps, 1))[ok])
        weights += list(d_steps[ok])
        per_grain.append(float(np.mean((s["interactions"] - rec["bonds"]) / rec["grains"])))
        if rec["exchanges"]:
            exchange.append(s["coupling_s"][-1] / rec["exchanges"] / rec["grains"])
            solver.append(s["solver_s"][-1] / rec["exchanges"] / rec["cells"])
    a, y, w = np.array(rows), np.array(ys), np.sqrt(np.array(weights, float))
    (c_body, c_inter), *_ = np.linalg.lstsq(a * w[:, None], y * w, rcond=None)
    return dict(body_step_s=float(c_body), interaction_step_s=float(c_inter),
                interactions_per_grain=float(np.mean(per_grain)),
                exchange_grain_s=float(np.mean(exchange)), exchange_cell_s=0.0,
                solver_cell_s=float(np.mean(solver)))


def check(records, rates):
    from sim.cost import predicted_wall_s
    out = {}
    for rec in records:
        pred = predicted_wall_s(rates, steps=rec["steps"], bodies=rec["grains"] + rec["nodes"], grains=rec["grains"],
                                bonds=rec["bonds"], exchanges=rec["exchanges"], cells=rec["cells"])
        out[rec["name"]] = dict(measured_wall_s=rec["wall_s"], predicted_wall_s=pred,
                                error=pred / rec["wall_s"] - 1, calibration=rec["name"] in CALIBRATION)
    return out


def _cpu_model():
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown cpu"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--only", nargs="*", default=None, help="run these (again); default: those not yet run")
    ap.add_argument("--fit", action="store_true", help="only fit and check the runs already recorded")
    ap.add_argument("--out-dir", default=os.path.join(tempfile.gettempdir(), "debrisflow_cost_runs"))
    a = ap.parse_args()
    done = json.loads(RESULTS.read_text()) if RESULTS.exists() else {"runs": {}}
    os.makedirs(a.out_dir, exist_ok=True)
    todo = [] if a.fit else (a.only if a.only else [n for n in RUNS if n not in done["runs"]])
    for name in todo:
        t0 = time.time()
        env = dict(os.environ, OMP_NUM_THREADS="1")
        proc = subprocess.run([sys.executable, "-c", f"from bench.cost_model import run_one; run_one({name!r}, {a.out_dir!r})"],
                              cwd=HERE.parent, env=env, capture_output=True, text=True)
        line = [ln for ln in proc.stdout.splitlines() if ln.startswith("COST_RECORD ")]
        if proc.returncode or not line:
            sys.exit(f"{name}: failed\n{proc.stdout[-2000:]}\n{proc.stderr[-2000:]}")
        rec = json.loads(line[0][len("COST_RECORD "):])
        rec["process_wall_s"] = time.time() - t0
        done["runs"][name] = rec
        RESULTS.write_text(json.dumps(done, indent=2))
        print(f"{name}: {rec['steps']} steps in {rec['wall_s']:.0f} s", flush=True)
    records = list(done["runs"].values())
    if not all(n in done["runs"] for n in CALIBRATION):
        return
    rates = fit(records)
    overhead = json.loads((HERE / "dem_overhead_results.json").read_text())
    bare = float(np.median(overhead["threads_1"]["bare_particle_steps_per_s"])) / 1e6
    machine = f"{_cpu_model()}, {os.cpu_count()} cpus"
    (HERE.parent / "sim" / "cost_rates.json").write_text(json.dumps(
        {"machine": machine, "date": time.strftime("%Y-%m-%d"), "bare_M_particle_steps_s": bare,
         "threads": {"1": rates}}, indent=2) + "\n")
    done.update(rates_threads_1=rates, check=check(records, rates), date=time.strftime("%Y-%m-%d"))
    RESULTS.write_text(json.dumps(done, indent=2))
    for name, c in done["check"].items():
        print(f"{name:22s} measured {c['measured_wall_s']:8.0f} s predicted {c['predicted_wall_s']:8.0f} s "
              f"({100 * c['error']:+.1f} %){' (calibration)' if c['calibration'] else ''}")


if __name__ == "__main__":
    main()
