"""The accuracy-cost study (``studies/accuracy_cost``): each rung's error against the finest
run and its cost, a table (``summary.md``) and a figure of error against CPU time.

    /usr/bin/python3 -m studies.ladder studies/accuracy_cost RESULTS_DIR [--table smoke.table]

Rows are named ``<knob>_<value>`` (the table's ``description``); ``finest`` is the reference
of every row except the ``weak_breakage_*`` rows, whose reference is ``weak_breakage_1`` (a
weak net checked every step), and the ``weak_sweep_*`` rows, whose reference is
``weak_sweep_1`` (YADE's own breaks looked for every step; each row also gives how many
breaks were YADE's and how many steps later than the reference each was logged). ``base_noise`` differs from ``base`` by 1 % in the time step
only: its difference from ``base`` is the run-to-run scatter of this chaotic granular flow,
below which no rung's error is resolved. ``seed_<fidelity>_<k>`` rows (``seeds.table``) pack
the debris from seed k: their spread is the packing-to-packing variability.

Errors: peak impact force (the largest report, and the largest 50 ms running mean,
``studies.runs.smoothed_peak``), stationary force, retained mass and maximum elongation
relative (|x - x_ref| / |x_ref|); time of the peak in seconds; broken bonds as a count. The
figure's error is the larger of the peak-force and retained-mass errors (the two a barrier
design reads off), raw peak on the left, smoothed on the right, against CPU time (solver
included), log-log; the Pareto front joins the rungs that no other rung beats in both. The
smoothed peak was added after the first rungs showed the raw peak of this small scene
(252 grains) scattering by tens of percent between settings that should agree.
"""
import argparse
import os

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import runs as R  # noqa: E402
from .pending import complete  # noqa: E402
from .formatting import fmt  # noqa: E402
from sim.engines.breakage import CRITERIA, LOG_FIELDS  # noqa: E402

RELATIVE = ("peak_impact_N", "peak_impact_smoothed_N", "stationary_impact_N", "retained_mass_kg",
            "max_elongation_m")
ABSOLUTE = ("t_peak_impact_s", "broken_bonds")
LABELS = {"peak_impact_N": "peak force", "peak_impact_smoothed_N": "peak of 50 ms mean", "stationary_impact_N": "stationary force",
          "retained_mass_kg": "retained mass", "max_elongation_m": "max elongation",
          "t_peak_impact_s": "time of peak [s]", "broken_bonds": "broken bonds"}
UNITS = {"peak_impact_N": "N", "peak_impact_smoothed_N": "N", "stationary_impact_N": "N",
         "retained_mass_kg": "kg", "max_elongation_m": "m"}
KNOBS = ("finest", "base", "dt_safety", "stiffness", "cell", "coupling", "porosity", "breakage",
         "preset", "weak_breakage", "weak_sweep", "scatter", "seed", "smoothed")
WEAK_REFERENCES = {"weak_breakage": "weak_breakage_1", "weak_sweep": "weak_sweep_1"}


def knob_of(desc):
    for k in sorted(KNOBS, key=len, reverse=True):
        if desc == k or desc.startswith(k + "_"):
            return k
    raise ValueError(f"row {desc!r}: not a rung of a known knob {KNOBS}")


def reference_of(desc):
    return WEAK_REFERENCES.get(knob_of(desc), "finest")


def errors(m, ref):
    out = {}
    for k in RELATIVE:
        out[k] = abs(m[k] - ref[k]) / abs(ref[k]) if ref[k] else abs(m[k] - ref[k])
    for k in ABSOLUTE:
        out[k] = abs(m[k] - ref[k])
    out["design"] = max(out["peak_impact_N"], out["retained_mass_kg"])
    out["design_smoothed"] = max(out["peak_impact_smoothed_N"], out["retained_mass_kg"])
    return out


def pareto(points):
    """Indices of (cost, error) points that no other point beats in both (ties kept)."""
    keep = []
    for i, (c, e) in enumerate(points):
        if not any((c2 <= c and e2 <= e) and (c2 < c or e2 < e) for j, (c2, e2) in enumerate(points) if j != i):
            keep.append(i)
    return sorted(keep, key=lambda i: points[i][0])


def load(study_dir, results_dir, table=None):
    rows = R.study_rows(study_dir, table)
    out, missing = {}, []
    for line, desc, p, stem in rows:
        path = R.find_h5(stem, [results_dir, R.kept_folder(study_dir, table)], accept=complete)
        if path is None:       # absent, running or cut short
            missing.append(desc)
            continue
        run = R.load_run(path)
        m = R.metrics(run)
        m["retained_mass_kg"] = m["retained_fraction"] * m["initial_mass_kg"]
        with h5py.File(path, "r") as f:
            m["cpu_time_s"] = float(f.attrs.get("cpu_time_s", np.nan))
            m["steps"] = int(f.attrs.get("steps", 0))
            m["dt_s"] = float(f.attrs.get("dt_s", np.nan))
            m["break_log"] = f["tables/break_log"][()] if "tables/break_log" in f else np.zeros((0, len(LOG_FIELDS)))
        out[desc] = dict(p=p, m=m, stem=stem)
    return rows, out, missing


def summarize_ladder(study_dir, results_dir, table=None):
    study_dir = os.path.abspath(study_dir)
    results_dir = results_dir if os.path.isabs(results_dir) else os.path.join(study_dir, results_dir)
    if table and not os.path.isabs(table):
        table = os.path.join(study_dir, table)
    rows, runs, missing = load(study_dir, results_dir, table)
    for desc, r in runs.items():
        ref = runs.get(reference_of(desc))
        r["err"] = errors(r["m"], ref["m"]) if ref else None
    written = [plot(runs, results_dir)] if any(r["err"] for r in runs.values()) else []
    md = render(rows, runs, missing, written, results_dir)
    path = os.path.join(results_dir, "summary.md")
    with open(path, "w") as f:
        f.write(md)
    return dict(summary=path, figures=written, missing=missing, done=list(runs), runs=runs)


MEASURES = (("design", "raw peak force"), ("design_smoothed", "peak of the 50 ms running mean"))
MARKERS = {"base": "s", "dt_safety": "o", "stiffness": "v", "cell": "D", "coupling": "^",
           "porosity": "P", "breakage": "X", "preset": "*"}


def ladder_points(runs, measure):
    """(CPU s, error, rung) of every rung measured against ``finest``."""
    return [(r["m"]["cpu_time_s"], r["err"][measure], d) for d, r in runs.items()
            if r["err"] and d not in ("finest", "base_noise") and knob_of(d) not in (*WEAK_REFERENCES, "scatter")]


def relative_spread(values):
    """(mean, (max - min) / |mean|, sample std / |mean|); the spreads absolute if the mean is 0."""
    v = np.asarray(values, float)
    mean = float(np.mean(v))
    scale = abs(mean) or 1.0
    return mean, float(np.ptp(v)) / scale, float(np.std(v, ddof=1)) / scale if len(v) > 1 else 0.0


def seed_spreads(runs):
    """{fidelity: ({metric: (mean, (max - min) / mean, std / mean)}, members)} over the
    ``seed_<fidelity>_<seed>`` rows: the same settings on different packings."""
    groups = {}
    for d, r in runs.items():
        if knob_of(d) == "seed":
            groups.setdefault(d.split("_")[1], []).append(r["m"])
    out = {}
    for fidelity, ms in sorted(groups.items()):
        if len(ms) < 2:
            continue
        out[fidelity] = ({k: relative_spread([m[k] for m in ms]) for k in RELATIVE}, len(ms))
    return out


def quick_spread(runs):
    """(max - min) / mean of each metric over preset_quick and its scatter_quick_* twins (the
    same settings with the step changed by 1-2 %): the flow's sensitivity at that fidelity."""
    group = [r["m"] for d, r in runs.items() if d == "preset_quick" or knob_of(d) == "scatter"]
    if len(group) < 2:
        return None, 0
    out = {k: relative_spread([m[k] for m in group])[1] for k in RELATIVE}
    out["design"] = max(out["peak_impact_N"], out["retained_mass_kg"])
    out["design_smoothed"] = max(out["peak_impact_smoothed_N"], out["retained_mass_kg"])
    return out, len(group)


def scatter(runs):
    """The flow's own sensitivity: ``base_noise`` against ``base`` (None if either is missing)."""
    if "base_noise" in runs and "base" in runs:
        return errors(runs["base_noise"]["m"], runs["base"]["m"])
    return None


def plot(runs, out_dir):
    fig, axes = plt.subplots(1, 2, figsize=(13, 5.2), sharey=True)
    floor, noise = 1e-4, scatter(runs)
    for ax, (measure, what) in zip(axes, MEASURES):
        pts, seen = ladder_points(runs, measure), set()
        for c, e, desc in pts:
            k = knob_of(desc)
            ax.loglog(c, max(e, floor), MARKERS.get(k, "o"), ms=12 if k == "preset" else 7,
                      color="crimson" if k == "preset" else None, label=None if k in seen else k)
            ax.annotate(desc, (c, max(e, floor)), fontsize=6, xytext=(3, 3), textcoords="offset points")
            seen.add(k)
        if pts:
            front = pareto([(c, e) for c, e, _ in pts])
            ax.loglog([pts[i][0] for i in front], [max(pts[i][1], floor) for i in front], "k--", lw=1,
                      label="Pareto front")
        if "finest" in runs:
            ax.axvline(runs["finest"]["m"]["cpu_time_s"], color="grey", lw=1, ls=":", label="finest run's cost")
        if noise:
            ax.axhline(max(noise[measure], floor), color="grey", lw=1, ls="-.", label="scatter (base_noise vs base)")
        spread, n = quick_spread(runs)
        if spread:
            ax.axhline(max(spread[measure], floor), color="orange", lw=1, ls="--",
                       label=f"spread of {n} quick-fidelity twins")
        ax.axhline(0.05, color="green", lw=1, label="5 %")
        ax.set_xlabel("CPU time of the run [s] (YADE + fluid solver)")
        ax.set_title(f"max(|err| {what}, |err| retained mass) vs finest", fontsize=9)
        ax.legend(fontsize=6, loc="lower left")
    axes[0].set_ylabel("relative error against the finest run")
    fig.suptitle("Accuracy against cost: 35 deg mixture at the reference scale (1/3)", fontsize=10)
    path = os.path.join(out_dir, "error_vs_cost.png")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path


ROW_KEYS = ("peak_impact_N", "peak_impact_smoothed_N", "t_peak_impact_s", "stationary_impact_N",
            "retained_mass_kg", "max_elongation_m", "broken_bonds")


def render(rows, runs, missing, written, out_dir):
    out = ["# Accuracy against cost (`studies/accuracy_cost`)", "",
           "Generated by `/usr/bin/python3 -m studies.ladder` from the HDF5 files alone "
           "(definitions in `studies/ladder.py`). Reference: `finest` (the `weak_breakage_*` "
           "rows: `weak_breakage_1`; the `weak_sweep_*` rows: `weak_sweep_1`). CPU time counts YADE and the fluid solver; wall time "
           "ran beside another job on the second core.", ""]
    if missing:
        out += ["Rungs without a complete result (the last error line of their log):", ""]
        out += [f"- {d}: {R.failure_reason(os.path.join(out_dir, d + '.log'))[:300]}" for d in missing] + [""]
    head = ["rung", "seed", "dt [s]", "steps", "CPU [s]", "wall [s]", "speed-up (CPU) vs finest"]
    head += [LABELS[k] for k in ROW_KEYS] + ["err " + LABELS[k] for k in ROW_KEYS]
    out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    finest_cpu = runs["finest"]["m"]["cpu_time_s"] if "finest" in runs else np.nan
    for _, desc, _, _ in rows:
        if desc not in runs:
            continue
        m, e = runs[desc]["m"], runs[desc]["err"]
        cells = [desc, str(runs[desc]["p"]["seed"]), fmt(m["dt_s"], 3), str(m["steps"]), fmt(m["cpu_time_s"], 4), fmt(m["wall_time_s"], 4),
                 fmt(finest_cpu / m["cpu_time_s"], 3)]
        cells += [fmt(m[k]) for k in ROW_KEYS]
        if e:
            cells += [f"{100 * e[k]:.2f} %" if k in RELATIVE else fmt(e[k], 3) for k in ROW_KEYS]
        else:
            cells += ["n/a"] * len(ROW_KEYS)
        out.append("| " + " | ".join(cells) + " |")
    noise = scatter(runs)
    if noise:
        out += ["", "Scatter (`base_noise` against `base`: the same settings but a 1 % longer step): "
                + ", ".join(f"{LABELS[k]} {100 * noise[k]:.2f} %" for k in RELATIVE)
                + f", time of peak {noise['t_peak_impact_s']:.3g} s. A granular impact is chaotic: "
                "differences of that size are the flow's own sensitivity, not an error of a setting."]
    spread, n = quick_spread(runs)
    if spread:
        out += ["", f"Spread ((max - min) / mean) of `preset_quick` and its {n - 1} `scatter_quick_*` twins "
                "(time step changed by 1-2 %): " + ", ".join(f"{LABELS[k]} {100 * spread[k]:.2f} %" for k in RELATIVE) + "."]
    for measure, what in MEASURES:
        pts = ladder_points(runs, measure)
        if not pts:
            continue
        front = pareto([(c, e) for c, e, _ in pts])
        out += ["", f"**{what}** and retained mass. Pareto front (CPU time, larger error): "
                + ", ".join(f"{pts[i][2]} ({fmt(pts[i][0], 3)} s, {100 * pts[i][1]:.2f} %)" for i in front) + "."]
        within = [(c, d) for c, e, d in pts if e <= 0.05]
        if within and "finest" in runs:
            c, d = min(within)
            out += [f"Cheapest rung within 5 % of the finest run: **{d}**, {fmt(c, 3)} s CPU, "
                    f"{fmt(finest_cpu / c, 3)}x faster than the finest."]
        else:
            out += ["No rung is within 5 % of the finest run."]
        floor = max(([noise[measure]] if noise else []) + ([spread[measure]] if spread else []), default=0.0)
        if floor > 0.05:
            out += [f"The flow's own scatter is {100 * floor:.1f} % on this measure: a 5 % agreement "
                    "cannot be resolved on this scene with single runs, and a rung within 5 % is so by chance."]
    for fidelity, (stats, n) in seed_spreads(runs).items():
        out += ["", f"Packing-to-packing spread at the `{fidelity}` numerics ({n} seeds; mean, (max - min) / mean "
                "and standard deviation / mean): "
                + ", ".join(f"{LABELS[k]} {fmt(mean)} {UNITS[k]}, {100 * a:.1f} %, {100 * b:.1f} %"
                            for k, (mean, a, b) in stats.items())
                + "."]
    weak = {d: r for d, r in runs.items() if knob_of(d) == "weak_breakage" and r["err"]}
    if weak:
        out += ["", "Breakage-check interval on the weak net (2 MPa), against a check every step: "
                + "; ".join(f"{d}: {r['m']['broken_bonds']} broken (err {r['err']['broken_bonds']:g}), "
                            f"retained {100 * r['err']['retained_mass_kg']:.2f} % off, CPU {fmt(r['m']['cpu_time_s'], 3)} s"
                            for d, r in weak.items()) + "."]
    sweeps = {d: r for d, r in runs.items() if knob_of(d) == "weak_sweep" and r["err"]}
    if sweeps and "weak_sweep_1" in runs:
        ref_log = runs["weak_sweep_1"]["m"]["break_log"]
        out += ["", "Sweep for YADE's own breaks on the weak net (2 MPa), against a sweep every step: "
                + "; ".join(f"{d}: " + sweep_delays(r["m"]["break_log"], ref_log) for d, r in sweeps.items()) + "."]
    out += ["", "## Figures", ""] + [f"- `{os.path.relpath(p, out_dir)}`" for p in written]
    return "\n".join(out) + "\n"


def sweep_delays(log, ref_log):
    """How a row's break log (``tables/break_log``) differs from the reference's: breaks, how
    many were YADE's own (native), and the steps between each bond's logged break and the
    reference's, for the bonds that broke in both."""
    iter_col, bond_col, crit_col = (LOG_FIELDS.index(k) for k in ("iter", "bond", "criterion"))
    native = {CRITERIA.index("tension_native"), CRITERIA.index("shear_native")}
    n_native = sum(int(c) in native for c in log[:, crit_col])
    ref = {int(b): int(i) for b, i in zip(ref_log[:, bond_col], ref_log[:, iter_col])}
    delays = [int(i) - ref[int(b)] for b, i in zip(log[:, bond_col], log[:, iter_col]) if int(b) in ref]
    only = len({int(b) for b in log[:, bond_col]} ^ set(ref))
    spread = f"{min(delays)} to {max(delays)} steps" if delays else "none in common"
    return f"{len(log)} breaks, {n_native} YADE's own, logged {spread} from the reference's, {only} bonds broken in one run only"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study_dir")
    ap.add_argument("results_dir")
    ap.add_argument("--table")
    a = ap.parse_args(argv)
    res = summarize_ladder(a.study_dir, a.results_dir, a.table)
    print(res["summary"])
    for p in res["figures"]:
        print(p)


if __name__ == "__main__":
    main()
