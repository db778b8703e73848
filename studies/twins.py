"""Two settings compared against the scatter of their own twins: each group is a run and its
twins (the same scene with the time step changed by 1-2 %, so that only this chaotic flow's
run-to-run scatter separates them); a setting moves a result only if the groups' means differ
by more than the groups' spreads ((max - min) / mean); a difference within the spreads whose
groups' ranges do not overlap is said so (every run of one group above, or below, every run of
the other: a move that more twins would tell).

    /usr/bin/python3 -m studies.twins RESULTS_DIR[:DIR...] NAME=TAG,TAG,... NAME=TAG,TAG,... [--out FILE] [--where]

TAG is a run's tag (the one HDF5 file ``*_<TAG>.h5`` in the directories); the first group is
the reference of the relative differences. ``--where`` adds, run by run, where in the net the
largest bond force peaked (``studies.runs.largest_bond_heights``).
"""
import argparse
import functools
import glob
import os

import numpy as np

from . import runs as R
from .formatting import fmt

MEASURES = (("peak_impact_N", "peak force [N]"), ("peak_impact_smoothed_N", "peak of 50 ms mean [N]"),
            ("stationary_impact_N", "stationary force [N]"), ("retained_fraction", "retained fraction"),
            ("max_elongation_m", "max elongation [m]"), ("max_sigma_Pa", "largest bond stress, Eq. 22 [Pa]"),
            ("wall_time_s", "wall time [s]"))


@functools.lru_cache(maxsize=None)
def run_metrics(results_dir, tag):
    """``studies.runs.metrics`` of the one run with this tag in the directories."""
    found = [f for d in results_dir.split(os.pathsep) for f in glob.glob(os.path.join(d, f"*_{tag}.h5"))]
    if len(found) != 1:
        raise SystemExit(f"{results_dir}: {len(found)} files for tag {tag!r}, need one")
    return R.metrics(R.load_run(found[0]))


def group_values(results_dir, tags):
    """(runs, measures) array of MEASURES for the runs with these tags."""
    return np.array([[float(m[k]) for k, _ in MEASURES] for m in (run_metrics(results_dir, t) for t in tags)])


def group_reads(results_dir, tags):
    """How the runs with these tags read their largest bond stress (``studies.runs.metrics``'
    stresses_read), each way once."""
    return sorted({run_metrics(results_dir, t)["stresses_read"] for t in tags})


def where(results_dir, groups):
    """Markdown, a row a run: the net's largest bond force, when and how high above the net's
    lowest nodes it peaked, and the largest the net held while its largest sat in its upper half."""
    lines = ["| group | run | largest bond force [N] | at t [s] | its height [m] | largest in the upper half [N] |",
             "|---|---|---|---|---|---|"]
    for name, tags in groups.items():
        for tag in tags:
            m = run_metrics(results_dir, tag)
            lines.append(f"| {name} | {tag} | {fmt(m['max_bond_force_N'])} | {m['t_peak_max_bond_force_s']:.3f} | "
                         f"{m['max_bond_height_m']:.3f} | {fmt(m['upper_half_max_bond_force_N'])} |")
    return "\n".join(lines) + "\n"


def spread(values):
    return (values.max(axis=0) - values.min(axis=0)) / np.abs(values.mean(axis=0))


def table(results_dir, groups):
    """Markdown: each measure's mean and spread per group, and each group's mean against the
    first group's, with whether that difference exceeds both spreads."""
    vals = {name: group_values(results_dir, tags) for name, tags in groups.items()}
    names = list(groups)
    ref = vals[names[0]]
    head = ["measure"] + [f"{n}: mean (spread)" for n in names] + [f"{n} / {names[0]} - 1" for n in names[1:]]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for j, (_, label) in enumerate(MEASURES):
        cells = [label] + [f"{fmt(vals[n][:, j].mean())} ({100 * spread(vals[n])[j]:.1f} %)" for n in names]
        for n in names[1:]:
            diff = vals[n][:, j].mean() / ref[:, j].mean() - 1
            beyond = abs(diff) > max(spread(vals[n])[j], spread(ref)[j])
            apart = vals[n][:, j].min() > ref[:, j].max() or vals[n][:, j].max() < ref[:, j].min()
            verdict = "beyond the spreads" if beyond else "within the spreads" + ("; no run of one in the other's range" if apart else "")
            cells.append(f"{100 * diff:+.1f} % ({verdict})")
        lines.append("| " + " | ".join(cells) + " |")
    counts = ", ".join(f"{n}: {len(t)} runs ({', '.join(t)})" for n, t in groups.items())
    text = "\n".join(lines) + f"\n\nGroups: {counts}.\n"
    reads = {n: group_reads(results_dir, tags) for n, tags in groups.items()}
    if len({r for rs in reads.values() for r in rs}) > 1:
        text += ("\nThe largest bond stress was not read alike in every run, so its row compares "
                 "nothing: " + "; ".join(f"{n}: {', '.join(rs)}" for n, rs in reads.items()) + ".\n")
    return text


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("results_dir")
    ap.add_argument("groups", nargs="+", help="NAME=TAG,TAG,...")
    ap.add_argument("--out")
    ap.add_argument("--where", action="store_true", help="also where each run's largest bond force peaked")
    a = ap.parse_args(argv)
    groups = {}
    for g in a.groups:
        name, _, tags = g.partition("=")
        groups[name] = [t for t in tags.split(",") if t]
    text = table(a.results_dir, groups)
    if a.where:
        text += "\n" + where(a.results_dir, groups)
    if a.out:
        with open(a.out, "w") as f:
            f.write(text)
    print(text)


if __name__ == "__main__":
    main()
