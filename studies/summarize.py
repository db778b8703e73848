"""Figures and a summary of one parametric study, from its runs' HDF5 files alone.

    /usr/bin/python3 -m studies.summarize STUDY_DIR RESULTS_DIR [--table T] [--runs DIR ...] [--per-run]

STUDY_DIR is ``studies/<name>``; RESULTS_DIR (relative to STUDY_DIR, or absolute) is where the
runs were written (``cd STUDY_DIR/RESULTS_DIR && yade-batch ../params.table ...``) and where
the figures and ``summary.md`` go. ``--table`` picks another table of the study (e.g.
``smoke.table``, relative to STUDY_DIR); ``--runs`` adds folders to look for the HDF5 files
in (the table's kept folder, ``studies.keep``, is looked in last); ``--per-run`` also draws
every run's own figures (``studies.plot_run``) into ``RESULTS_DIR/runs/``. Each row of the table names one file (``studies.runs.run_name``);
a row without its file is listed as missing, never silently dropped.

Definitions used in the tables and claims
* peak impact force: the largest value of ``series/impact/impact_force_N``;
* stationary impact force: its mean over the last 20 % of the simulated time
  (``studies.runs.STATIONARY_TAIL_FRACTION``);
* F_T: ``series/debris`` attribute ``F_T_N``, m_T g sin theta with m_T the total mass of
  the mixture (paper, Fig. 8): the grains plus, for a mixture, the water that fills the
  block's pores as the run starts (``studies.runs.f_t_N``); "F_T grains only" is the grains'
  part, the normalisation used before (a mixture and its dry twin then shared it);
* max flow velocity: the largest mean debris velocity along x (the curve of Fig. 6);
* retained fraction: the last value of ``series/debris/retained_fraction``: the grains
  upstream of the barrier's installed line over the initial grain mass;
* held by the net: those grains plus the ones past the line that the deformed net holds in its
  bulge at the last snapshot (``studies.runs.held_by_net``), over the initial grain mass; n/a
  for a file without snapshots (rows kept before the last snapshot was kept);
* max elongation: the largest ``series/net/max_elongation_x_m``;
* failure mode: ``studies.failure_modes.classify`` with its default parameters;
* a row not run whose scene differs from a run without a broken bond only by a higher bond
  strength, at which that run's stresses stay below 0.9 of it, stands on that run with the
  utilisation scaled (``implied_by_intact``): the strength enters only the break test.
"""
import argparse
import os
import sys

import numpy as np

from . import runs as R
from .failure_modes import DEFAULTS as MODE_DEFAULTS
from .formatting import fmt
from .kinds import STUDY_KINDS
from .pending import complete

# columns of the run table (metric key, header)
COLUMNS = [("peak_impact_N", "peak impact [N]"), ("stationary_impact_N", "stationary impact [N]"),
           ("F_T_N", "F_T [N]"), ("F_T_grains_N", "F_T grains only [N]"), ("retained_fraction", "retained fraction"), ("held_fraction", "held by the net"),
           ("max_mean_velocity_x_m_s", "max mean v_x [m/s]"), ("max_elongation_m", "max elongation [m]"),
           ("max_tensile_N", "max total tensile [N]"), ("max_utilisation", "max bond utilisation"),
           ("broken_bonds", "broken bonds"),
           ("mode", "failure mode"), ("wall_time_s", "wall time [s]")]


def varying_columns(rows):
    keys = [k for k in rows[0][2] if k not in ("description", "tag", "out_dir")] if rows else []
    return [k for k in keys if len({repr(r[2][k]) for r in rows}) > 1] or ["preset"]


def load_done(study_dir, table, search):
    """(rows, done, missing) of a study's table: ``done`` the rows whose complete HDF5 file is
    in one of the ``search`` folders (dicts: line, desc, p, stem, path, run, m), ``missing``
    (line, description, stem) of the others (absent, running or cut short)."""
    _, info = R.study_info(study_dir)
    rows = R.study_rows(study_dir, table)
    module = R.scene_module(study_dir)
    done, missing = [], []
    for line, desc, p, stem in rows:
        # the first complete copy: a results folder's file of a row started again (or cut
        # short) does not hide the kept one
        path = R.find_h5(stem, search, accept=complete)
        if path is None:
            missing.append((line, desc, stem))
            continue
        run = R.load_run(path)
        m = R.metrics(run) if info["kind"] != "cables" else R.cable_metrics(run)
        done.append(dict(line=line, desc=desc, p=p, stem=stem, path=path, run=run, m=m,
                         changes=R.scene_changes(run["scene"], p, module) if run.get("scene") else {}))
    implied = [r for r in (implied_by_intact(row, done) for row in rows if row[0] in {m[0] for m in missing}) if r]
    lines = {r["line"] for r in implied}
    return rows, sorted(done + implied, key=lambda r: r["line"]), [m for m in missing if m[0] not in lines]


# what may differ between a row and the intact run that stands for it
STRENGTH_KEYS = ("bond_strength_Pa", "tag", "description")
# the largest utilisation a row may have through an intact run's stresses: a margin for what a
# rerun could change (on 2 OpenMP threads YADE's force sums are not bit-identical); a row that
# would come close to breaking is run
IMPLIED_MAX_UTILISATION = 0.9


def implied_by_intact(row, done):
    """The run a row not run stands on: a done run of the same scene at a lower bond strength in
    which no bond broke, and whose stresses stay below IMPLIED_MAX_UTILISATION of the row's
    strength. The strength enters the dynamics only through the break test
    (sim/engines/breakage.py): below it such a row is that run's scene, as a rerun of it would be;
    only the utilisation scales. None if there is no such run."""
    line, desc, p, stem = row

    def utilisation(r):
        return r["m"]["max_utilisation"] * r["p"]["bond_strength_Pa"] / p["bond_strength_Pa"]
    same = [r for r in done if not r.get("implied_by") and r["m"].get("broken_bonds", 1) == 0
            and r["p"]["bond_strength_Pa"] < p["bond_strength_Pa"] and utilisation(r) <= IMPLIED_MAX_UTILISATION
            and all(r["p"].get(k) == v for k, v in p.items() if k not in STRENGTH_KEYS)]
    if not same:
        return None
    src = max(same, key=lambda r: r["p"]["bond_strength_Pa"])
    m = dict(src["m"], wall_time_s=np.nan, max_utilisation=utilisation(src))
    return dict(line=line, desc=desc, p=p, stem=stem, path=src["path"], run=src["run"], m=m,
                implied_by=(src["line"], src["desc"]))


def summarize(study_dir, results_dir, table=None, extra_dirs=(), per_run=False):
    study_dir = os.path.abspath(study_dir)
    name, info = R.study_info(study_dir)
    if info["kind"] == "accuracy_cost":
        from .ladder import summarize_ladder
        return summarize_ladder(study_dir, results_dir, table)
    out_dir = results_dir if os.path.isabs(results_dir) else os.path.join(study_dir, results_dir)
    os.makedirs(out_dir, exist_ok=True)
    table = os.path.join(study_dir, table) if table and not os.path.isabs(table) else (table or R.default_table(study_dir))
    search = [out_dir] + [os.path.abspath(d) for d in extra_dirs] + [R.kept_folder(study_dir, table)]
    rows, done, missing = load_done(study_dir, table, search)
    written = []
    claims = []
    if done:
        kind = STUDY_KINDS.get(info["kind"])
        kind.figures(done, out_dir, written)
        claims = kind.claims(done, len(rows))
    if per_run and info["kind"] != "cables":
        from .plot_run import plot_run
        for r in done:
            written += plot_run(r["path"], os.path.join(out_dir, "runs", r["stem"]), skipped=[])
    md = render(name, study_dir, table, search, rows, done, missing, claims, written, out_dir, info)
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write(md)
    return dict(summary=os.path.join(out_dir, "summary.md"), figures=written, missing=missing, done=done)


def ran_text(done, rows):
    implied = sum(1 for r in done if "implied_by" in r)
    text = f"{len(done) - implied} of {len(rows)}"
    if implied:
        text += (f"; {implied} more stand on an intact run at a lower bond strength (the strength enters "
                 f"only the break test; its stresses stay below {IMPLIED_MAX_UTILISATION:g} of theirs)")
    return text


def _shown(value):
    return value if value == R.ABSENT else repr(value)


def scene_changes_md(done):
    """Each scene field in which runs differ from what the table builds now: the value then,
    in which runs, and now (a field the run's version did not have is ``(absent)``)."""
    by_field = {}
    for r in done:
        if "implied_by" in r:
            continue
        for k, (then, now) in r.get("changes", {}).items():
            by_field.setdefault(k, {"now": now, "then": {}})["then"].setdefault(_shown(then), []).append(r["line"])
    if not by_field:
        return []
    ran = sum(1 for r in done if "implied_by" not in r)
    out = ["", "### What changed in the scene since the runs", "",
           "The scene each run recorded against the one the table builds now (code and defaults of this "
           "checkout): the numbers above are the runs'.", "",
           "| field | in the runs (their lines) | now |", "|---|---|---|"]
    for k, f in by_field.items():
        then = "; ".join(f"{v} ({'all' if len(lines) == ran else ', '.join(map(str, lines))})"
                         for v, lines in f["then"].items())
        out.append(f"| `{k}` | {then} | {_shown(f['now'])} |")
    return out


def render(name, study_dir, table, search, rows, done, missing, claims, written, out_dir, info):
    rel = lambda p: os.path.relpath(p, R.REPO) if p.startswith(R.REPO) else p  # noqa: E731
    out = [f"# Study `{name}`", "",
           f"Table `{rel(table)}` ({len(rows)} rows); HDF5 files looked up in "
           + ", ".join(f"`{rel(d)}`" for d in search) + f". Ran: {ran_text(done, rows)}.", "",
           "Generated by `/usr/bin/python3 -m studies.summarize` from the HDF5 files alone; "
           "definitions of the numbers are in `studies/summarize.py`'s docstring; the failure "
           "mode rule is `studies/failure_modes.py`'s (defaults: "
           + ", ".join(f"{k} = {v}" for k, v in MODE_DEFAULTS.items()) + ").", ""]
    if missing:
        out += ["## Missing runs", "", "| line | description | expected file | why (the run's log) |", "|---|---|---|---|"]
        out += [f"| {line} | {desc} | `{stem}.h5` | {R.failure_reason(os.path.join(out_dir, desc + '.log'))} |"
                for line, desc, stem in missing]
        out += [""]
    out += ["## Runs", ""]
    var = varying_columns(rows)
    if info["kind"] == "cables":
        out += ["| line | description | file | at rest | wall time [s] |", "|---|---|---|---|---|"]
        for r in done:
            out.append(f"| {r['line']} | {r['desc']} | `{r['stem']}.h5` | {r['run']['static_reached']} | {fmt(r['m']['wall_time_s'])} |")
    else:
        head = ["line", "description"] + var + [h for _, h in COLUMNS] + ["file"]
        out += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
        for r in done:
            cells = [str(r["line"]), r["desc"]] + [fmt(r["p"][k]) for k in var]
            cells += [fmt(r["m"].get(k, np.nan)) for k, _ in COLUMNS]
            cells += [f"`{r['stem']}.h5`" if "implied_by" not in r else
                      f"not run: line {r['implied_by'][0]}'s run (`{os.path.basename(r['path'])}`), intact at a lower strength"]
            out.append("| " + " | ".join(cells) + " |")
        out += ["", "### Failure modes", ""]
        out += [f"- {r['desc']}: **{r['m']['mode']}** — {r['m']['mode_why']}" for r in done]
        extra = [k for r in done for k in r["m"] if k.startswith(("max_total_force_", "max_mean_force_per_bond_", "peak_cable_", "t_peak_cable_"))]
        extra = list(dict.fromkeys(extra))
        if info["kind"] == "barrier_types" and extra:
            hdr = [("time of " + k[2:-2].replace("_", " ") + " [s]") if k.startswith("t_") else (k[:-2].replace("_", " ") + " [N]")
                   for k in extra]
            out += ["", "### Barrier loads (peaks over time)", "",
                    "| description | " + " | ".join(hdr) + " | largest bond force [N] | its component |",
                    "|" + "---|" * (len(extra) + 3)]
            for r in done:
                out.append(f"| {r['desc']} | " + " | ".join(fmt(r["m"].get(k, np.nan)) for k in extra)
                           + f" | {fmt(r['m']['max_bond_force_N'])} | {r['m']['max_bond_component']} |")
    out += scene_changes_md(done)
    out += ["", "## Trends the paper reports (SPEC), with this project's numbers", ""]
    out += [c.md() for c in claims] or ["- no run of this study has results yet: nothing to evaluate"]
    if missing:
        out += ["", f"{len(missing)} of {len(rows)} runs are missing: verdicts use the runs present only."]
    presets = sorted({r[2]["preset"] for r in rows})
    notes = {"quick": "the quick preset halves the lengths with grain sizes kept and keeps the net's wires, so "
                      "the net is relatively 4x stiffer per unit impact area than at paper scale "
                      "(sim/debris_impact.py): forces, deformations and breakage are not the paper's numbers",
             "study": "the study preset is the quick geometry run for 3 s with the grain-grain and grain-wall "
                      "Young's moduli x 0.1 (its error against the finest settings is in "
                      "studies/accuracy_cost); like quick, the net is relatively 4x stiffer per unit impact "
                      "area than at paper scale",
             "test": "the test preset is a CI-size scene (0.3 m block, 2.4 m channel, 1 s): its numbers check "
                     "the pipeline, not the paper's trends"}
    told = "; ".join(notes[p] for p in presets if p in notes) if info["kind"] != "cables" else ""
    out += ["", f"Preset(s): {', '.join(presets)}. " + (told[:1].upper() + told[1:] + "." if told else "")]
    out += ["", "## Figures", ""] + [f"- `{os.path.relpath(p, out_dir)}`" for p in written]
    return "\n".join(out) + "\n"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study_dir")
    ap.add_argument("results_dir")
    ap.add_argument("--table")
    ap.add_argument("--runs", nargs="*", default=[])
    ap.add_argument("--per-run", action="store_true")
    a = ap.parse_args(argv)
    res = summarize(a.study_dir, a.results_dir, a.table, a.runs, a.per_run)
    print(res["summary"])
    for p in res["figures"]:
        print(p)
    for line, desc, stem in res["missing"]:
        print(f"missing: line {line} {desc}: {stem}.h5", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
