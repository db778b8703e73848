"""What whole study rows cost as they were run (two at once, one OpenMP thread each, the host
shared), against the same scene run alone by bench/cost_model.py and against sim.cost's estimate.

    /usr/bin/python3 -m bench.row_costs   -> bench/row_costs_results.json (and a table on stdout),
                                             sim/cost_rates.json's "rows_beside"

Reads every kept row (studies/*/kept*/*.h5: their `series/cost`, no run is made). A row is set
beside a cost-model run of the same preset, fluid, steps and bodies (the same scene up to its
slope or strength); its stepping wall time over that run's tells what running beside another
row and the host's load cost it. The counts (steps, bodies, collider pairs and contacts) do
not depend on the machine; the times do. The spread of row over alone, per thread count over
the rows set beside a run alone on as many threads, goes to sim/cost_rates.json, where
describe() quotes it beside its estimate for a run alone. Rows written before the files
recorded their OpenMP threads are taken as run on the runner's default (studies.runs.ROW_OMP_THREADS)."""
import glob
import json
import os
import pathlib
import statistics
import time

import h5py

from bench.cost_model import predict
from sim.debris_impact import PRESETS
from studies.runs import ROW_OMP_THREADS

HERE = pathlib.Path(__file__).parent
REPO = HERE.parent
RESULTS = HERE / "row_costs_results.json"
OTHER_BODIES = 4          # the channel's walls beside the grains and nodes (at most)


def row_record(path):
    """A kept row's counts and times, or None when it has no cost series."""
    with h5py.File(path, "r") as f:
        if "series/cost" not in f:
            return None
        c = f["series/cost"]
        col = {k: c[k][:, 0] for k in ("steps", "wall_s", "cpu_s", "bodies")}
        contacts = c["real_interactions"][:, 0] if "real_interactions" in c else None
        stem = pathlib.Path(path).stem
        if not stem.startswith("debris_impact_"):
            return None
        name = stem[len("debris_impact_"):]
        preset = max((p for p in PRESETS if name.startswith(p + "_")), key=len, default=None)
        if preset is None:
            return None
        return dict(file=str(pathlib.Path(path).relative_to(REPO)), preset=preset,
                    fluid=name[len(preset) + 1:].split("_")[0],
                    steps=int(col["steps"][-1]), bodies=int(col["bodies"][0]),
                    wall_s=float(col["wall_s"][-1] - col["wall_s"][0]),
                    cpu_s=float(col["cpu_s"][-1] - col["cpu_s"][0]),
                    peak_contacts=int(contacts.max()) if contacts is not None else None,
                    omp_threads=int(f.attrs["omp_threads"]) if "omp_threads" in f.attrs else None)


def alone_runs():
    """bench/cost_model.py's whole runs alone: {(preset, fluid, steps, threads): [records]}."""
    done = json.loads((HERE / "cost_model_results.json").read_text())
    out = {}
    for threads, block in done["threads"].items():
        for rec in block["runs"].values():
            out.setdefault((rec["preset"], rec["fluid"], rec["steps"], int(threads)), []).append(rec)
    return out


def matching_run(row, runs):
    """The cost-model run of the row's scene (same preset, fluid and steps, bodies within the
    walls' count) and its threads: on the row's threads, else the other count (a row's file
    without ``omp_threads``: the runner's default, ROW_OMP_THREADS)."""
    threads = row["omp_threads"] or ROW_OMP_THREADS
    for t in (threads, 3 - threads):
        for rec in runs.get((row["preset"], row["fluid"], row["steps"], t), []):
            if abs(rec["grains"] + rec["nodes"] - row["bodies"]) <= OTHER_BODIES:
                return rec, t
    return None, None


def _spread(values):
    v = sorted(values)
    return {"n": len(v), "median": statistics.median(v), "min": v[0], "max": v[-1]}


def main():
    from sim import cost
    rates = cost.load_rates()
    runs = alone_runs()
    rows = [r for r in (row_record(p) for p in sorted(glob.glob(str(REPO / "studies/*/kept*/*.h5")))) if r]
    groups = {}
    for row in rows:
        rec, threads = matching_run(row, runs)
        if rec is None:
            continue
        row.update(alone_wall_s=rec["wall_s"], alone_threads=threads, threads_assumed=row["omp_threads"] is None,
                   over_alone=row["wall_s"] / rec["wall_s"], cpu_over_wall=row["cpu_s"] / row["wall_s"])
        th = str(row["omp_threads"] or ROW_OMP_THREADS)
        if rates and th in rates["threads"]:
            r = rates["threads"][th]
            row["predicted_wall_s"] = predict(r, rec)
            row["over_predicted"] = row["wall_s"] / row["predicted_wall_s"]
        groups.setdefault(f"{row['preset']} {row['fluid']} ({rec['grains']} grains, {row['steps']} steps)", []).append(row)
    summary = {}
    for name, members in groups.items():
        summary[name] = {
            "alone_wall_s": members[0]["alone_wall_s"], "alone_threads": members[0]["alone_threads"],
            "row_wall_s": _spread([m["wall_s"] for m in members]),
            "over_alone": _spread([m["over_alone"] for m in members]),
            "cpu_over_wall": _spread([m["cpu_over_wall"] for m in members]),
            **({"over_predicted": _spread([m["over_predicted"] for m in members])}
               if all("over_predicted" in m for m in members) else {}),
        }
    RESULTS.write_text(json.dumps({"groups": summary, "rows": rows}, indent=2) + "\n")
    # what describe() adds to its estimate for a run alone: per thread count, rows against a
    # run alone on as many threads
    beside = {}
    for m in (m for members in groups.values() for m in members):
        if m["alone_threads"] == (m["omp_threads"] or ROW_OMP_THREADS):
            beside.setdefault(str(m["alone_threads"]), []).append(m["over_alone"])
    if beside and rates:
        rates["rows_beside"] = {th: {**_spread(v), "date": time.strftime("%Y-%m-%d")} for th, v in beside.items()}
        tmp = cost.RATES_PATH.with_suffix(".json.tmp")     # a run starting now may read the file
        tmp.write_text(json.dumps(rates, indent=2) + "\n")
        os.replace(tmp, cost.RATES_PATH)
    print("| scene | rows | alone (cost model run) | row wall time, median (range) | over alone | over sim.cost's estimate | CPU / wall |")
    print("|---|---|---|---|---|---|---|")
    for name, s in summary.items():
        f = lambda d, p=2: f"{d['median']:.{p}f} ({d['min']:.{p}f}-{d['max']:.{p}f})"  # noqa: E731
        pred = f(s["over_predicted"]) if "over_predicted" in s else "no rates"
        print(f"| {name} | {s['row_wall_s']['n']} | {s['alone_wall_s']:.0f} s on {s['alone_threads']} thread(s) | "
              f"{f(s['row_wall_s'], 0)} s | {f(s['over_alone'])} | {pred} | {f(s['cpu_over_wall'])} |")


if __name__ == "__main__":
    main()
