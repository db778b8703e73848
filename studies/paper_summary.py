"""The paper's numbers and trends beside this project's, at the paper's geometry and at the
study preset (issue 15), from the runs' HDF5 files alone.

    /usr/bin/python3 -m studies.paper_summary [--out DIR] [--readme]

Writes ``DIR/summary.md`` (default ``studies/paper/``) and its figures; ``--readme`` also
rewrites the README's studies table (between its ``<!-- studies table -->`` marks) from the same
files. A study's paper-scale rows are its ``paper.table`` (files in ``results_paper/``, then
``kept_paper/``), its study-preset rows its ``params.table`` (``results/``, then ``kept/``).

Each claim's verdict is ``studies.claims``' rule, applied to each scale's runs alone. Where a
claim compares peak forces of single runs, each compared step (the two values' difference over
their mean) is set against the run-to-run spread of the peak force ((max - min) / mean) of
twins (the same case with the step changed by 1-2 %, or packed from another seed) at that
scale's size: at the paper's geometry the paper-scale twins (``studies/paper_twins``'
``params.table`` with ``group1_slope``'s 35 deg row, once all have run, and whichever rows of
its ``seeds.table`` have), else the reduced-scale ones; at the study preset the four
`paper_fast`-numerics twins of the 1/3-scale accuracy-cost scene
(``studies/accuracy_cost/kept_fast``, tags ``ff``, ``ffa``, ``ffb``, ``ffc``), the reduced scale
whose scatter was measured. A step smaller than that spread is not told apart from the scatter
by one run per case.
"""
import argparse
import glob
import io
import os
import re
import sys

import numpy as np

from . import runs as R
from .claims import NA, PAPER, THRESHOLD_PHI, solid_fraction_value
from .formatting import fmt
from .kinds import STUDY_KINDS
from .kinds._plot import plt, savefig
from .summarize import load_done
from .twins import group_values, spread, MEASURES

STUDIES_DIR = os.path.join(R.REPO, "studies")
OUT_DIR = os.path.join(STUDIES_DIR, "paper")
SCALES = (("paper", "paper.table", "at the paper's geometry (`paper_fast`)"),
          ("study", "params.table", "at the study preset (half scale, `study`)"))
COMPARED = ("group1_slope", "group2_solid_fraction", "barrier_types", "failure_strength", "failure_stiffness",
            "group3_cables")
TWINS_DIR = os.path.join(STUDIES_DIR, "accuracy_cost", "kept_fast")
TWIN_TAGS = ("ff", "ffa", "ffb", "ffc")
PAPER_TWINS = ("paper_twins", "group1_slope", "paper.table", "g1p_theta35")   # twins, their original
DRAG_STUDY, DRAG_BASELINE = "drag_law", ("group1_slope", "paper.table", "g1p_theta35")
DRAG_LAWS_COMPARED = ("koch_hill", "di_felice", "koch_hill_eq9_model_a")
# A table at the paper's geometry at other numerics that stands in while a study's paper.table
# has no finished row: (table, what it is).
PAPER_STAND_INS = {"failure_strength": ("design.table", "the `design` preset, 4.5 s")}
# Rows at the paper's geometry that another study's paper.table runs with the same parameters
# (run once): (study, table, row description).
PAPER_SHARED_ROWS = {"group2_solid_fraction": (("group1_slope", "paper.table", "g1p_theta35"),)}
# The similarity check (issue 15): one study at full scale, at half scale, and at half scale
# with the net similarity (bond stiffness and strength per area x the length scale).
SIMILARITY_STUDY = "failure_strength"
SIMILARITY_SETS = (("full scale (`design.table`)", "design.table"),
                   ("half scale (`params.table`)", "params.table"),
                   ("half scale, net similarity (`similarity.table`)", "similarity.table"))
README = os.path.join(R.REPO, "README.md")
README_MARKS = ("<!-- studies table: /usr/bin/python3 -m studies.paper_summary --readme -->",
                "<!-- end of the studies table -->")

# The reading of a difference, where the runs give one (the analysis behind it is in the
# closing notes of issue 15); keyed by the claim's text.
WHY = {
    "The loaded cable sustains the largest deformation in each loading case":
        "not run on the paper's mesh (d1 0.02 m, d2 0.04 m: about 90,000 nodes here, hours a cable); "
        "the study preset's coarser mesh (0.1 m x 0.2 m) carries the same cables and loads",
    "Breakage disappears above a bond strength of about 19 MPa at 400 MN/m stiffness":
        "at the paper's geometry an intact net's largest bond stress (the verdict's figure) "
        "stays well below the paper's 19 MPa, so breakage stops several MPa lower; a net that deflects less "
        "under the same load carries more tension (a membrane's tension goes as load x span^2 "
        "over its sag), so this points the same way as the retained mass: the paper's net "
        "behaves stiffer than this project's full-scale reading of its bond stiffness. At half "
        "scale without the net similarity the bonds carry about a quarter of the full-scale "
        "stress and none breaks",
    "At 20 MPa every stiffness deforms without breaking (Mode IV) (Fig. 15)":
        "at half scale the net is relatively four times stiffer (the same wires on half the span under "
        "half the load per area): only the softest deflects past a quarter of its height, the others "
        "hold with a moderate deformation (mode 'none'); at the paper's geometry every stiffness bulges "
        "past it",
    "Retained mass (Barriers I-III at phi 23.73 %, H2 1.06 m, 35 deg)":
        "at the paper's geometry the net deflects 1.7 to 2.5 times as far as the paper's Fig. 18 "
        "shows and its free top edge sags to two thirds or three quarters of its height; no bond "
        "breaks, yet a quarter to a third of the grains pass the barrier and leave at the channel's "
        "end; those that stay lie mostly in the net's bulge past the installed line, so SPEC's "
        "measure is far below the held one. The half-scale study preset, whose net "
        "is relatively four times stiffer (the same wires on half the span and half the load per "
        "area), deflects about as far as Fig. 18 at full-scale equivalent and holds close to the "
        "paper's figures: the paper's barrier behaves as a stiffer net than this project's reading "
        "of its bond stiffness gives at full scale (SPEC, Units), or carried a smaller load; its "
        "figures do not tell which",
}


def rows_of(study, table_name):
    """(rows, done, missing) of one study's table at one scale ([], [], []: no such table)."""
    study_dir = os.path.join(STUDIES_DIR, study)
    table = R.default_table(study_dir) if table_name == "params.table" else os.path.join(study_dir, table_name)
    if not os.path.isfile(table):
        return [], [], []
    search = [R.folder_for(study_dir, "results", table_name), R.folder_for(study_dir, "kept", table_name)]
    return load_done(study_dir, table, search)


def table_rows(study, table_name):
    """rows_of, with the rows another study runs for this one at the paper's geometry
    (PAPER_SHARED_ROWS) joined to its paper.table."""
    rows, done, missing = rows_of(study, table_name)
    if table_name == "paper.table":
        for other, table, desc in PAPER_SHARED_ROWS.get(study, ()):
            other_rows, other_done, other_missing = rows_of(other, table)
            rows = rows + [r for r in other_rows if r[1] == desc]         # (line, desc, p, stem)
            done = done + [r for r in other_done if r["desc"] == desc]
            missing = missing + [m for m in other_missing if m[1] == desc]
    return rows, done, missing


def paper_scale_rows(study):
    """(rows, done, note) at the paper's geometry: the study's paper.table, or while none of its
    rows has finished its stand-in (PAPER_STAND_INS), named in ``note``."""
    rows, done, _ = table_rows(study, "paper.table")
    if not done and study in PAPER_STAND_INS:
        table, what = PAPER_STAND_INS[study]
        alt_rows, alt_done, _ = rows_of(study, table)
        if alt_done:
            return alt_rows, alt_done, f"`{table}`: {what}"
    return rows, done, ""


def scale_rows(study, scale, table):
    if scale == "paper":
        return paper_scale_rows(study)
    rows, done, _ = rows_of(study, table)
    return rows, done, ""


def _reduced_scale_spreads():
    """(spreads, which) over the 1/3-scale paper_fast twins; ({}, None) without them."""
    if not os.path.isdir(TWINS_DIR):
        return {}, None
    try:
        vals = group_values(TWINS_DIR, TWIN_TAGS)
    except SystemExit:
        return {}, None
    return {k: float(x) for (k, _), x in zip(MEASURES, spread(vals))}, f"reference_scale:{len(vals)}"


def twin_spreads():
    """{scale: (spreads, which)} for the SCALES: {measure key: (max - min) / mean} over twins.
    The paper's geometry: the paper-scale step twins and their original when all ran, with the
    other packings that ran; else the reduced-scale ones. The study preset: the reduced-scale ones."""
    reduced = _reduced_scale_spreads()
    rows, done, _ = rows_of(PAPER_TWINS[0], "params.table")
    _, seeds, _ = rows_of(PAPER_TWINS[0], "seeds.table")
    _, base, _ = rows_of(*PAPER_TWINS[1:3])
    base = [r for r in base if r["desc"] == PAPER_TWINS[3]]
    paper = reduced
    if rows and len(done) == len(rows) and base:
        vals = np.array([[float(r["m"][k]) for k, _ in MEASURES] for r in base + done + seeds])
        paper = ({k: float(x) for (k, _), x in zip(MEASURES, spread(vals))},
                 f"paper_scale:{len(base + done)}:{len(seeds)}")
    return {"paper": paper, "study": reduced}


def relative_step(a, b):
    return abs(a - b) / (0.5 * abs(a + b)) if np.isfinite(a) and np.isfinite(b) and a + b else np.nan


def peak_steps(text, done):
    """The (label, relative step) pairs a peak-force claim's verdict rests on, or None."""
    pk = lambda r: r["m"]["peak_impact_N"]  # noqa: E731
    if text.startswith("Peak impact force grows with slope"):
        rs = sorted(done, key=lambda r: r["p"]["slope_deg"])
        return [(f"{a['p']['slope_deg']:g}->{b['p']['slope_deg']:g} deg", relative_step(pk(a), pk(b))) for a, b in zip(rs, rs[1:])]
    if text.startswith("Double twists and cables reduce the peak"):
        order = {"I": 0, "II": 1, "III": 2}
        rs = sorted(done, key=lambda r: order.get(r["p"]["barrier_type"], 9))
        return [(f"{a['p']['barrier_type']}->{b['p']['barrier_type']}", relative_step(pk(a), pk(b))) for a, b in zip(rs, rs[1:])]
    if text.startswith("A mixture's peak force exceeds"):
        pairs = {}
        for r in done:
            pairs.setdefault(round(r["p"]["solid_fraction"], 6), {})[r["p"]["fluid"]] = r
        return [(f"{100 * phi:.2f} %", relative_step(pk(d["mixture"]), pk(d["dry"])))
                for phi, d in sorted(pairs.items()) if {"mixture", "dry"} <= set(d)]
    return None


LEVEL_OFF = re.compile(r"^(Normalised peak force|Retained mass) \((mixture|dry)\) grows with solid fraction up to")


def level_change(text, done):
    """(label, relative change, spread key) of a level-off claim's value from the last run at
    or below the threshold (the pivot) to the highest solid fraction, or None. A normalised
    peak force scatters as the peak force does (its F_T is fixed by the scene)."""
    m = LEVEL_OFF.match(text)
    if not m:
        return None
    rs = sorted((r for r in done if r["p"]["fluid"] == m.group(2)), key=lambda r: r["p"]["solid_fraction"])
    below = [r for r in rs if r["p"]["solid_fraction"] <= THRESHOLD_PHI + 1e-9]
    if not below or rs[-1] is below[-1]:
        return None
    value, spread_key = (("retained_fraction", "retained_fraction") if m.group(1) == "Retained mass"
                         else ("peak_norm", "peak_impact_N"))
    a, b = below[-1], rs[-1]
    va, vb = solid_fraction_value(a, value), solid_fraction_value(b, value)
    change = (vb - va) / (0.5 * (va + vb))
    return f"{100 * a['p']['solid_fraction']:.2f} -> {100 * b['p']['solid_fraction']:.2f} %", change, spread_key


def scatter_note(text, done, spreads):
    level = level_change(text, done)
    if level is not None:
        label, change, key = level
        if key not in spreads:
            return ""
        where = ("within the scatter: one run per case does not tell a level-off from a change of this size"
                 if abs(change) < spreads[key] else "beyond the scatter")
        return (f"above the threshold {label}: {100 * change:+.1f} % against the twins' spread of the "
                f"{'retained fraction' if key == 'retained_fraction' else 'peak force'} {100 * spreads[key]:.1f} %: "
                f"{where}")
    steps = peak_steps(text, done)
    if not steps or "peak_impact_N" not in spreads:
        return ""
    s = spreads["peak_impact_N"]
    inside = [lab for lab, x in steps if np.isfinite(x) and x < s]
    return (f"steps {', '.join(f'{lab} {100 * x:.0f} %' for lab, x in steps)} against the twins' spread "
            f"{100 * s:.0f} %: " + (f"{len(inside)} of {len(steps)} within the scatter" if inside else "all beyond the scatter"))


def verdict_word(verdict):
    return verdict.split(" (")[0]


def claim_rows():
    """[(study, claim text, {scale: (Claim or None, done, n rows, table note)})], claims matched
    by text."""
    out = []
    for study in COMPARED:
        kind = STUDY_KINDS.get(R.STUDIES[study]["kind"])
        per_scale = {}
        for scale, table, _ in SCALES:
            rows, done, note = scale_rows(study, scale, table)
            claims = kind.claims(done, len(rows)) if rows else []
            per_scale[scale] = (rows, done, {c.text: c for c in claims}, note)
        texts = list(dict.fromkeys(t for _, _, cs, _ in per_scale.values() for t in cs))
        for t in texts:
            out.append((study, t, {s: (cs.get(t), done, len(rows), note)
                                   for s, (rows, done, cs, note) in per_scale.items()}))
    return out


def cell(claim, done, n, spreads, note=""):
    if not n:
        return "not run at this scale"
    if not done:
        return f"not run yet (0 of {n} rows)"
    if claim is None:
        return f"not told by these runs ({len(done)} of {n} rows)"
    scatter = scatter_note(claim.text, done, spreads)
    return ((f"({note}) " if note else "") + f"**{claim.verdict}** — {claim.numbers}"
            + (f"; {scatter}" if scatter else ""))


def difference(paper_claim, study_claim, notes=()):
    """Whether the two scales' verdicts agree; ``notes``: the scatter notes of the two cells."""
    if paper_claim is None or study_claim is None:
        return "n/a"
    a, b = verdict_word(paper_claim.verdict), verdict_word(study_claim.verdict)
    if NA in (a, b) or "not applicable" in (a, b):
        return "n/a"
    if a == b:
        return "same verdict"
    within = any(n and "within the scatter" in n for n in notes)
    return (f"differs: {a} at the paper's geometry, {b} at the study preset"
            + ("; a step within the scatter decides it, so one run per case does not tell" if within else ""))


def retained_rows():
    """{barrier: {scale: (SPEC retained [%], held [%], largest elongation at full scale [m])}} of
    the barrier_types rows present (a reduced preset's elongation over its length scale)."""
    out = {}
    for scale, table, _ in SCALES:
        _, done, _ = rows_of("barrier_types", table)
        for r in done:
            m = r["m"]
            out.setdefault(r["p"]["barrier_type"], {})[scale] = (
                100 * m["retained_fraction"], 100 * m["held_fraction"], m["max_elongation_m"] / length_scale(r["p"]),
                100 * passed_fraction(r["run"], m), lowest_top_over_installed(r["run"]))
    return out


def passed_fraction(run, m):
    """The grain mass that left the channel (over its end or top) over the initial grain mass."""
    passed = run["debris"].get("passed_mass_kg", np.zeros(0))
    return float(passed[-1]) / m["initial_mass_kg"] if len(passed) and m["initial_mass_kg"] else np.nan


def lowest_top_over_installed(run):
    """The net's top edge at its lowest at the end, over its installed height: how far the free
    edge sagged."""
    fin = run["final"]
    if "node_row" not in fin:
        return np.nan
    top = np.asarray(fin["node_row"]) == np.max(fin["node_row"])
    y0 = np.asarray(fin["node_initial_positions_m"], float)[top, 1]
    return float(np.min(np.asarray(fin["node_positions_m"], float)[top, 1]) / np.max(y0))


def length_scale(p):
    """A row's length scale against the paper's geometry (its preset's ``length_scale``)."""
    return float(p.get("length_scale", 1.0))


def counts_table():
    from barrier_builders.barrier_types import report_counts
    text = io.StringIO()
    table = report_counts(file=text)
    lines = ["| barrier | component | this project | paper (Table 3) |", "|---|---|---|---|"]
    for name, (ours, paper) in table.items():
        for key in ("single_wire", "double_twist", "cables"):
            lines.append(f"| {name} | {key.replace('_', ' ')} | {ours[key]:,} | {paper[key]:,} |")
    cable_lines = [ln for ln in text.getvalue().splitlines() if "cable No." in ln or "realised net" in ln]
    return lines, cable_lines, table


def drag_advice(ran):
    """Which law a designer should use, from the laws' coefficients in the debris' regime;
    ``ran``: the laws whose 35 deg run is present."""
    dense = drag_cd("di_felice", 0.4983, 1e4) / drag_cd("koch_hill", 0.4983, 1e4)
    dilute = drag_cd("koch_hill", 0.0, 1e5) / drag_cd("di_felice", 0.0, 1e5)
    return ("Which law: Di Felice's. Its single-sphere coefficient (Dallavalle's, a sphere's Cd into "
            "Newton's regime) and its crowding exponent, fitted to experiments up to Re_p 1e4, reach "
            "the debris' regime; Koch-Hill's inertial term was fitted to simulations at moderate "
            "Re_p (SPEC, Regime) and, carried to 1e4-1e5, gives a lone grain "
            f"{dilute:.1f} times the drag of a sphere there (the water ahead of the front, the "
            "dilute spray over it). Inside the debris body (eps_p 0.5) the two agree to "
            f"{100 * abs(dense - 1):.0f} %, so a case whose force comes from the dense body changes "
            "little between them; the paper's literal Eq. 9 halves the drag there, for no physical "
            "reason (SPEC: it is the model-A coefficient used in a model-B solver), and is kept only "
            "to show that effect. "
            + ("The runs above show what each gives on the 35 deg case." if set(DRAG_LAWS_COMPARED) <= set(ran) else
               "Whether the 35 deg case bears this out the drag_law study's runs will show (not all have run)."))


DRAG_MEASURES = (("peak_impact_N", "peak force"), ("stationary_impact_N", "stationary force"),
                 ("retained_fraction", "retained (SPEC)"), ("held_fraction", "held by the net"))


def drag_effects(runs, spreads):
    """One line per law run beside Koch-Hill: each force's relative change against the Koch-Hill
    run, set against the twins' spread ((max - min) / mean) of the same measure, and each
    mass fraction's change in percentage points."""
    by_law = dict(runs)
    if "koch_hill" not in by_law:
        return []
    base = by_law["koch_hill"]["m"]
    out = []
    for law, r in runs:
        if law == "koch_hill":
            continue
        parts = []
        for key, label in DRAG_MEASURES:
            a, b = float(base[key]), float(r["m"][key])
            if not key.endswith("_N"):          # a fraction: its change in percentage points
                parts.append(f"{label} {100 * (b - a):+.1f} points")
                continue
            change = (b - a) / a if a else np.nan
            note = ""
            if key in spreads and np.isfinite(change):
                note = (" (beyond" if abs(change) > spreads[key] else " (within") + \
                        f" the twins' spread {100 * spreads[key]:.0f} %)"
            parts.append(f"{label} {100 * change:+.1f} %{note}")
        out.append(f"- {law} against koch_hill: " + ", ".join(parts))
    return out


def similarity_section():
    """The similarity check's lines: per strength, each set's broken bonds and largest
    utilisation, then each set's verdict on the strength claim."""
    kind = STUDY_KINDS.get(R.STUDIES[SIMILARITY_STUDY]["kind"])
    sets = []
    for label, table in SIMILARITY_SETS:
        rows, done, _ = rows_of(SIMILARITY_STUDY, table)
        sets.append((label, rows, {r["p"]["bond_strength_Pa"]: r for r in done}, kind.claims(done, len(rows)) if done else []))
    strengths = sorted({s for _, _, by, _ in sets for s in by})
    out = ["| bond strength [MPa] | " + " | ".join(f"{label}: broken bonds, largest utilisation" for label, *_ in sets) + " |",
           "|---|" + "---|" * len(sets)]
    for s in strengths:
        cells = [f"{by[s]['m']['broken_bonds']}, {fmt(by[s]['m'].get('max_utilisation', np.nan), 2)}" if s in by else "not run"
                 for _, _, by, _ in sets]
        out.append(f"| {s / 1e6:g} | " + " | ".join(cells) + " |")
    out.append("")
    for label, rows, by, claims in sets:
        verdict = claims[0].verdict if claims else f"not run yet (0 of {len(rows)} rows)"
        out.append(f"- {label}: {verdict}")
    full = sets[0][2]
    for label, _, by, _ in sets[1:]:
        ratios = utilisation_ratios(full, by)
        if ratios:
            out.append(f"- largest utilisation, {label} over full scale, where neither broke: "
                       + ", ".join(f"{s / 1e6:g} MPa {x:.2f}" for s, x in ratios))
    return out


def utilisation_ratios(full, reduced):
    """[(strength, reduced / full largest utilisation)] at the strengths both ran without a
    broken bond (a broken net's utilisation is 1 by definition)."""
    out = []
    for s in sorted(set(full) & set(reduced)):
        a, b = full[s]["m"], reduced[s]["m"]
        if a["broken_bonds"] == 0 and b["broken_bonds"] == 0 and a.get("max_utilisation", 0) > 0:
            out.append((s, b.get("max_utilisation", np.nan) / a["max_utilisation"]))
    return out


def drag_runs():
    """[(law, run dict)] of the drag-law comparison: the drag_law study's rows and the Koch-Hill
    baseline (group1_slope's 35 deg paper-scale row, the same parameters)."""
    out = []
    study, table, desc = DRAG_BASELINE
    _, done, _ = rows_of(study, table)
    out += [("koch_hill", r) for r in done if r["desc"] == desc]
    _, done, _ = rows_of(DRAG_STUDY, "params.table")
    out += [(r["p"]["drag_law"], r) for r in done]
    return out


def drag_cd(law, eps_p, re_p, d_m=0.06):
    """A grain's drag over 1/2 rho_f |dU|^2 pi d^2 / 4 under a law (water; |dU| the superficial
    slip that gives ``re_p``): Cd for a lone grain, the crowd's effect on it beside."""
    from coupling.drag import drag_law
    mu, rho = 1e-3, 1000.0
    slip = re_p * mu / ((1 - eps_p) * rho * d_m)
    k = float(drag_law(law)(eps_p, re_p, mu, d_m))
    return k * np.pi * d_m ** 3 / 6 * slip / (0.5 * rho * slip ** 2 * np.pi * d_m ** 2 / 4)


# ---------------------------------------------------------------------------------------
# figures

def fig_retained(out_dir, written):
    data = retained_rows()
    if not data:
        return
    types = [t for t in ("I", "II", "III") if t in data]
    bars = [("paper", lambda t: PAPER["retained_percent"][t], "0.3")]
    for scale, _, label in SCALES:
        bars.append((f"{scale} scale: upstream of the line (SPEC)", lambda t, s=scale: data[t].get(s, (np.nan,))[0], None))
        bars.append((f"{scale} scale: held by the net", lambda t, s=scale: data[t].get(s, (np.nan, np.nan))[1], None))
    fig, ax = plt.subplots(figsize=(8, 4.2))
    w = 0.8 / len(bars)
    for k, (lab, f, c) in enumerate(bars):
        ax.bar(np.arange(len(types)) + (k - (len(bars) - 1) / 2) * w, [f(t) for t in types], w, label=lab, color=c)
    ax.set_xticks(range(len(types)), [f"Barrier {t}" for t in types])
    ax.set_ylabel("retained grain mass [%]"), ax.set_ylim(0, 100), ax.grid(alpha=0.3, axis="y"), ax.legend(fontsize=7)
    ax.set_title("Retained mass, phi 23.73 %, H2 1.06 m, 35 deg (cf. Fig. 8b)", fontsize=10)
    savefig(fig, out_dir, "retained_mass", written)


def fig_trends(out_dir, written):
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for (scale, table, label), style in zip(SCALES, ("o-", "s--")):
        _, done, _ = rows_of("group1_slope", table)
        rs = sorted(done, key=lambda r: r["p"]["slope_deg"])
        if rs:
            axes[0].plot([r["p"]["slope_deg"] for r in rs], [r["m"]["peak_impact_N"] / r["m"]["F_T_N"] for r in rs],
                         style, label=f"peak, {scale}")
            axes[0].plot([r["p"]["slope_deg"] for r in rs], [r["m"]["stationary_impact_N"] / r["m"]["F_T_N"] for r in rs],
                         style, mfc="none", label=f"stationary, {scale}")
        _, done, _ = table_rows("group2_solid_fraction", table)
        for fluid in ("mixture", "dry"):
            rs = sorted((r for r in done if r["p"]["fluid"] == fluid), key=lambda r: r["p"]["solid_fraction"])
            if rs:
                axes[1].plot([100 * r["p"]["solid_fraction"] for r in rs], [r["m"]["peak_impact_N"] / r["m"]["F_T_N"] for r in rs],
                             style, mfc="none" if fluid == "dry" else None, label=f"{fluid}, {scale}")
        _, done, note = scale_rows("failure_strength", scale, table)
        rs = sorted(done, key=lambda r: r["p"]["bond_strength_Pa"])
        if rs:
            axes[2].plot([r["p"]["bond_strength_Pa"] / 1e6 for r in rs], [r["m"]["broken_bonds"] for r in rs], style,
                         label=f"{scale} ({rs[0]['p']['preset']})")
    axes[0].set_xlabel("slope [deg]"), axes[0].set_ylabel("impact force / F_T [-]")
    axes[0].set_title("Group I: force against slope (cf. Fig. 5)", fontsize=10)
    axes[1].axvline(100 * PAPER["threshold_solid_fraction"], color="0.5", ls=":", label="paper's threshold")
    axes[1].set_xlabel("solid fraction [%]"), axes[1].set_ylabel("peak impact force / F_T [-]")
    axes[1].set_title("Group II: normalised peak (cf. Fig. 8a)", fontsize=10)
    axes[2].axvline(PAPER["strength_transition_MPa"], color="0.5", ls=":", label="paper: ~19 MPa")
    axes[2].set_xlabel("bond strength [MPa] (400 MN/m)"), axes[2].set_ylabel("broken bonds [-]")
    axes[2].set_title("Failure strength (cf. Fig. 14)", fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    savefig(fig, out_dir, "trends_both_scales", written)


def fig_drag(out_dir, written, runs):
    if not runs:
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for law, r in runs:
        run = r["run"]
        axes[0].plot(run["impact"]["time_s"], run["impact"]["impact_force_N"], lw=0.9, label=law)
        axes[1].plot(run["debris"]["time_s"], run["debris"]["mean_velocity_x_m_s"], lw=1.1, label=law)
    axes[0].set_ylabel("impact force [N]"), axes[1].set_ylabel("mean debris velocity along x [m/s]")
    for ax in axes:
        ax.set_xlabel("time [s]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    axes[0].set_title("35 deg, phi 49.83 %, Barrier I, paper scale: per drag law", fontsize=10)
    savefig(fig, out_dir, "drag_laws", written)


# ---------------------------------------------------------------------------------------
# the summary

def spread_sentence(scale, spreads, which):
    """What the twins' spread is, of which twins, for the column of ``scale``."""
    kind, n, *seeds = which.split(":")
    n_seeds = int(seeds[0]) if seeds else 0
    others = (f", and {n_seeds} packed from another seed (`seeds.table`)" if n_seeds else
              ", which share its packing; none packed from another seed has run (`seeds.table`)")
    source = (f"{int(n) + n_seeds} runs of the 35 deg case at the paper's scale: `group1_slope`'s row, its "
              f"{int(n) - 1} step twins (`studies/paper_twins`){others}"
              if kind == "paper_scale" else
              f"{n} `paper_fast`-numerics twins of the 1/3-scale accuracy-cost scene (`studies/accuracy_cost/kept_fast`"
              + ("; the paper-scale twins, `studies/paper_twins`, have not all run)" if scale == "paper" else ")"))
    column = "at the paper's geometry" if scale == "paper" else "at the study preset"
    return (f"Run-to-run spread of single runs {column} ((max - min) / mean of {source}): peak force "
            f"{100 * spreads['peak_impact_N']:.0f} %, 50 ms peak {100 * spreads['peak_impact_smoothed_N']:.0f} %, "
            f"stationary force {100 * spreads['stationary_impact_N']:.0f} %, retained fraction "
            f"{100 * spreads['retained_fraction']:.1f} %, largest elongation {100 * spreads['max_elongation_m']:.0f} %.")


def render(twins, written, out_dir):
    """``twins``: twin_spreads()."""
    rel = lambda p: os.path.relpath(p, out_dir)  # noqa: E731
    out = ["# The paper beside this project, at the paper's geometry and at the study preset", "",
           "Generated by `/usr/bin/python3 -m studies.paper_summary` from the runs' HDF5 files alone "
           "(the rules and where the files are looked for: its docstring). The paper's geometry runs at "
           "the `paper_fast` numerics (grain and wall moduli x 0.01, node spin inertia x 8; within the "
           "scatter of the quick numerics: `studies/accuracy_cost/reference_fast`); the study preset is "
           "the half-scale `study` preset, where the net is relatively four times stiffer.", ""]
    sentences = [spread_sentence(scale, *twins[scale]) for scale, _, _ in SCALES if twins[scale][0]]
    if sentences:
        out += [" ".join(sentences) + " Every case below ran once (one seed): a peak-force step smaller than "
                "its scale's spread is not told apart from the scatter.", ""]
    out += ["## The paper's trends and numbers", "",
            "| study | the paper | ours at the paper's geometry | ours at the study preset | difference | why |",
            "|---|---|---|---|---|---|"]
    sp, ss = twins["paper"][0], twins["study"][0]
    for study, text, per in claim_rows():
        (cp, dp, np_, note_p), (cs, ds, ns, note_s) = per["paper"], per["study"]
        paper = text
        if text.startswith("Retained mass rises"):
            paper += " (" + ", ".join(f"{t}: {v} %" for t, v in PAPER["retained_percent"].items()) + ")"
        notes = [scatter_note(text, d, s) if c is not None else "" for c, d, s in ((cp, dp, sp), (cs, ds, ss))]
        out.append(f"| `{study}` | {paper} | {cell(cp, dp, np_, sp, note_p)} | {cell(cs, ds, ns, ss, note_s)} | "
                   f"{difference(cp, cs, notes)} | {WHY.get(text, '')} |")
    out += ["", "## Retained mass, Barriers I-III (phi 23.73 %, H2 1.06 m, 35 deg; Fig. 8b)", "",
            "SPEC's measure counts the grains upstream of the barrier's installed line; \"held\" adds those "
            "past it that the deformed net holds in its bulge (`studies.runs.held_by_net`). Which of the two "
            "the paper's figures count it does not say (its Fig. 18 net bulges about 0.32 m past the line): "
            "both are shown, the difference taken against the held one.", "",
            "| barrier | paper [%] | paper geometry: SPEC / held [%] | study preset: SPEC / held [%] | held - paper, paper geometry [points] "
            f"| largest elongation at full scale [m], paper geometry / study preset over its length scale (Fig. 18: about {PAPER['fig18_kink_behind_line_m']} m) "
            "| passed the barrier, paper geometry / study preset [%] | the top edge's lowest point over its installed height, paper geometry / study preset |",
            "|---|---|---|---|---|---|---|---|"]
    data = retained_rows()
    for t, paper in PAPER["retained_percent"].items():
        d = data.get(t, {})
        cells = [" / ".join(fmt(x, 3) for x in d[s][:2]) if s in d else "not run yet" for s, _, _ in SCALES]
        diff = f"{d['paper'][1] - paper:+.1f}" if "paper" in d and np.isfinite(d["paper"][1]) else "n/a"
        by = lambda k, digits: " / ".join(fmt(d[s][k], digits) if s in d else "n/a" for s, _, _ in SCALES)  # noqa: E731
        out.append(f"| {t} | {paper} | {cells[0]} | {cells[1]} | {diff} | {by(2, 3)} | {by(3, 3)} | {by(4, 2)} |")
    out += ["", "Why: " + WHY["Retained mass (Barriers I-III at phi 23.73 %, H2 1.06 m, 35 deg)"] + "."]
    lines, cable_lines, _ = counts_table()
    out += ["", "## Table 3's bond counts (H2 = 1.06 m)", "",
            "From the builder (`barrier_builders.barrier_types.report_counts`), which every run's net comes from.",
            ""] + lines + [""] + [f"- {re.sub(r'^III +', 'Barrier III ', ln.strip())}" for ln in cable_lines]
    out += ["", "## The drag law's regime (35 deg, phi 49.83 %, Barrier I, paper scale)", "",
            "A 6 cm grain's drag over 1/2 rho_f |dU|^2 pi d^2 / 4 under each law (`coupling.drag`, |dU| the "
            "superficial slip): alone (eps_p 0) it is the drag coefficient Cd. At the debris' particle "
            "Reynolds numbers of 1e4-1e5 Koch-Hill's inertial term keeps a lone grain's Cd near 1.09, where "
            "a sphere's is 0.4-0.5 (Di Felice's tends to 0.63^2 = 0.40); the paper's literal Eq. 9 is "
            "Koch-Hill times eps_f, the same alone and half of it at eps_p 0.5.", "",
            "| law | eps_p 0, Re_p 1e3 | 1e4 | 1e5 | eps_p 0.2373, Re_p 1e4 | eps_p 0.4983, Re_p 1e4 |",
            "|---|---|---|---|---|---|"]
    for law in DRAG_LAWS_COMPARED:
        cells = [drag_cd(law, 0.0, re) for re in (1e3, 1e4, 1e5)] + [drag_cd(law, e, 1e4) for e in (0.2373, 0.4983)]
        out.append(f"| {law} | " + " | ".join(fmt(c, 3) for c in cells) + " |")
    runs = drag_runs()
    out += ["", "| law | peak [N] | 50 ms peak [N] | stationary [N] | retained (SPEC) | held by the net | max mean v_x [m/s] | file |",
            "|---|---|---|---|---|---|---|---|"]
    for law, r in runs:
        m = r["m"]
        out.append(f"| {law} | {fmt(m['peak_impact_N'])} | {fmt(m['peak_impact_smoothed_N'])} | {fmt(m['stationary_impact_N'])} | "
                   f"{fmt(m['retained_fraction'], 3)} | {fmt(m['held_fraction'], 3)} | {fmt(m['max_mean_velocity_x_m_s'])} | `{r['stem']}.h5` |")
    have = {law for law, _ in runs}
    missing = [law for law in DRAG_LAWS_COMPARED if law not in have]
    if missing:
        out += ["", f"Not run yet: {', '.join(missing)} (`studies/run_study.sh drag_law`; Koch-Hill is "
                "`group1_slope/paper.table`'s 35 deg row)."]
    effects = drag_effects(runs, sp)     # the drag-law runs are at the paper's geometry
    if effects:
        out += [""] + effects
    out += ["", drag_advice(have)]
    out += ["", "## Similarity at half scale (failure strength, 35 deg, phi 49.83 %, Barrier I, 400 MN/m)", "",
            "At length scale 1/2 with the grain sizes kept, the debris' load per net area halves while the "
            "same wires span half the distance: the net is relatively four times stiffer and its bonds "
            "carry a quarter of the full-scale stress. `net_similarity True` scales each bond's stiffness "
            "and strength per area by the length scale (sim/debris_impact.py's docstring), so that the "
            "net's deflection over span and its utilisation are those of full scale. The three sets run "
            "the same case (the full-scale rows at the `design` preset, 4.5 s; the half-scale ones at the "
            "`study` preset, 3 s):", ""] + similarity_section()
    spent, threads = cost_of_runs()
    out += ["", "## What the runs behind this cost", "",
            "| preset | runs | wall time summed [h] | YADE CPU summed [h] |", "|---|---|---|---|"]
    out += [f"| `{preset}` | {n} | {w / 3600:.2f} | {c / 3600:.2f} |" for preset, (n, w, c) in spent.items()]
    per_threads = ", ".join(f"{n} on {t} OpenMP thread{'s' * (t > 1)}" for t, n in sorted(threads.items()))
    out += ["", f"Runs by their files' `omp_threads` (files that predate it ran on the runner's default, {R.ROW_OMP_THREADS}): "
            f"{per_threads}. Each mixture ran with its solver beside it, the 1-thread rows two at once on 2 cores; "
            "the solver's CPU is not in the YADE column.", "", "## Figures", ""]
    out += [f"- `{rel(p)}`" for p in written]
    return "\n".join(out) + "\n"


def cost_of_runs():
    """({preset: (runs, wall s, YADE CPU s)}, {OpenMP threads: runs}) over every table of the
    compared studies (smoke tables aside), each file counted once."""
    out, threads, seen = {}, {}, set()
    for study in COMPARED + (DRAG_STUDY, PAPER_TWINS[0]):
        for table in sorted(glob.glob(os.path.join(STUDIES_DIR, study, "*.table"))):
            name = os.path.basename(table)
            if name == "smoke.table":
                continue
            for r in rows_of(study, name)[1]:
                if r["stem"] in seen or "implied_by" in r:
                    continue
                seen.add(r["stem"])
                n, w, c = out.get(r["p"]["preset"], (0, 0.0, 0.0))
                wall, cpu = r["run"]["wall_time_s"], r["run"]["cpu_time_s"]
                out[r["p"]["preset"]] = (n + 1, w + (wall if np.isfinite(wall) else 0.0), c + (cpu if np.isfinite(cpu) else 0.0))
                threads[r["run"]["omp_threads"]] = threads.get(r["run"]["omp_threads"], 0) + 1
    return out, threads


# ---------------------------------------------------------------------------------------
# the README's studies table

def readme_rows():
    """One row per study table that has results: runs done, summed wall time, the verdicts."""
    lines = ["| study | table | preset | runs | summed wall time | what its summary finds |", "|---|---|---|---|---|---|"]
    for study in sorted(R.STUDIES):
        study_dir = os.path.join(STUDIES_DIR, study)
        kind = R.STUDIES[study]["kind"]
        default = R.default_table(study_dir)
        others = sorted(t for t in glob.glob(os.path.join(study_dir, "*.table")) if t != default)
        for table in [default] + others:
            name = "params.table" if table == default else os.path.basename(table)
            if name == "smoke.table" or kind == "accuracy_cost":
                continue
            rows, done, _ = table_rows(study, name)
            if not done:
                continue
            ran = [r for r in done if "implied_by" not in r]
            wall = sum(r["run"]["wall_time_s"] for r in ran) / 60
            claims = STUDY_KINDS.get(kind).claims(done, len(rows))
            finds = "; ".join(f"{c.text}: {c.verdict}" for c in claims if verdict_word(c.verdict) != "not applicable")
            presets = ", ".join(f"`{x}`" for x in sorted({p["preset"] for _, _, p, _ in rows}))
            shown = os.path.relpath(table, R.REPO if "table" in R.STUDIES[study] and table == default else study_dir)
            lines.append(f"| `{study}` | `{shown}` | {presets} | {len(ran)} of {len(rows)}{f' (+{len(done) - len(ran)} intact at a lower strength)' if len(ran) < len(done) else ''} | {wall:.0f} min | {finds or 'see its summary'} |")
    return lines


def update_readme(path=README):
    text = open(path).read()
    start, end = README_MARKS
    if start not in text or end not in text:
        raise ValueError(f"{path}: no studies-table marks ({start!r} ... {end!r})")
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    with open(path, "w") as f:
        f.write(head + start + "\n" + "\n".join(readme_rows()) + "\n" + end + tail)


def summarize_paper(out_dir=OUT_DIR):
    os.makedirs(out_dir, exist_ok=True)
    written = []
    fig_retained(out_dir, written)
    fig_trends(out_dir, written)
    fig_drag(out_dir, written, drag_runs())
    path = os.path.join(out_dir, "summary.md")
    with open(path, "w") as f:
        f.write(render(twin_spreads(), written, out_dir))
    return path, written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=OUT_DIR)
    ap.add_argument("--readme", action="store_true")
    a = ap.parse_args(argv)
    path, written = summarize_paper(a.out)
    print(path)
    for p in written:
        print(p)
    if a.readme:
        update_readme()
        print(README)
    return 0


if __name__ == "__main__":
    sys.exit(main())
