"""The parametric studies' bookkeeping, without YADE: which table a study runs, the parameters
each row resolves to, the HDF5 file each row writes, and the per-run numbers the summaries
report, read from that file alone.

A study is a folder ``studies/<name>/`` with a ``params.table`` (yade-batch format) run by
``yade-batch`` on ``yade_scripts/debris_impact.py`` (or the cable test for Group III). Row
parameters follow ``sim.params.read_params``: DEFAULTS, then the row's ``preset`` values for the
columns the row does not set, then the row's own columns.
"""
import ast
import json
import os
import re

import h5py
import numpy as np

from base.constants import sphere_volume_m3

# a study row's OpenMP threads unless the runner is told (``--threads``); files written before
# runs recorded ``omp_threads`` ran on it
ROW_OMP_THREADS = 1

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# study folder name -> kind (which summary) and which scene script the table drives
STUDIES = {
    "group1_slope": dict(kind="slope", script="yade_scripts/debris_impact.py"),
    "group2_solid_fraction": dict(kind="solid_fraction", script="yade_scripts/debris_impact.py"),
    "failure_strength": dict(kind="failure_strength", script="yade_scripts/debris_impact.py"),
    "failure_stiffness": dict(kind="failure_stiffness", script="yade_scripts/debris_impact.py"),
    "barrier_types": dict(kind="barrier_types", script="yade_scripts/debris_impact.py"),
    "accuracy_cost": dict(kind="accuracy_cost", script="yade_scripts/debris_impact.py"),
    "drag_law": dict(kind="drag_law", script="yade_scripts/debris_impact.py"),
    "paper_twins": dict(kind="twins", script="yade_scripts/debris_impact.py"),
    # Group III runs the project's own table (see group3_cables/README.md)
    "group3_cables": dict(kind="cables", script="yade_scripts/cable_load_test.py",
                          table="yade_scripts/cable_load_test.table"),
}

# the fraction of the simulated time, at the end of a run, over which the "stationary"
# impact force is averaged
STATIONARY_TAIL_FRACTION = 0.2
# the window of the running mean whose peak is the "smoothed peak" impact force: a few
# grain-contact durations on a node, so one grain's hit does not set it alone
SMOOTHING_WINDOW_S = 0.05


def study_info(study_dir):
    name = os.path.basename(os.path.abspath(study_dir))
    if name not in STUDIES:
        raise KeyError(f"{study_dir!r}: not a known study folder; known: {sorted(STUDIES)}")
    return name, STUDIES[name]


def default_table(study_dir):
    """The table a study runs: ``<study_dir>/params.table``, or the one STUDIES names."""
    name, info = study_info(study_dir)
    if "table" in info:
        return os.path.join(REPO, info["table"])
    return os.path.join(study_dir, "params.table")


def folder_for(study, kind, table_name):
    """``<kind>`` for params.table, ``<kind>_<stem>`` for another table: the folder of its
    results, reference (``studies.publish``) or kept rows (``studies.keep``)."""
    stem = os.path.splitext(table_name)[0]
    return os.path.join(study, kind if stem == "params" else f"{kind}_{stem}")


def kept_folder(study_dir, table=None):
    """Where the rows of ``table`` (None: the study's default) are kept (``studies.keep``)."""
    default = table is None or os.path.abspath(table) == default_table(study_dir)
    return folder_for(study_dir, "kept", "params.table" if default else os.path.basename(table))


def read_table_raw(path):
    """yade.utils.TableParamReader's parse, without importing YADE: {line number: {column:
    text}} with 1-based file line numbers, ``#`` comments and blank lines skipped, ``=`` the
    previous row's value. (tests/test_studies.py checks it against YADE's reader.)"""
    with open(path) as f:
        lines = [""] + [re.sub(r"\s*#.*", "", line.rstrip("\n")) for line in f]
    usable = [i for i, line in enumerate(lines) if line.strip()]
    if not usable:
        raise ValueError(f"{path}: empty table")
    heads = lines[usable[0]].split()
    heads = [h[:-1] if h.endswith("!") else h for h in heads]
    rows, prev = {}, None
    for i in usable[1:]:
        cells = lines[i].split()
        if len(cells) != len(heads):
            raise ValueError(f"{path}:{i}: {len(cells)} values for {len(heads)} columns")
        row = dict(zip(heads, cells))
        for k, v in row.items():
            if v == "=":
                if prev is None:
                    raise ValueError(f"{path}:{i}: '=' with no previous row")
                row[k] = prev[k]
        rows[i] = row
        prev = row
    return rows


def evaluate(text):
    """A table cell as YADE evaluates it (a Python expression)."""
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        import math
        return eval(text, {"__builtins__": {}, "math": math})  # noqa: S307 (our own tables)


def read_table(path):
    """{line: {column: value}}, values evaluated; the ``description`` column kept as text."""
    out = {}
    for line, row in read_table_raw(path).items():
        out[line] = {k: (v if k == "description" else evaluate(v)) for k, v in row.items()}
    return out


def scene_module(study_dir):
    _, info = study_info(study_dir)
    if info["kind"] == "cables":
        from sim import cable_test
        return cable_test
    from sim import debris_impact
    return debris_impact


def resolve(row, defaults, presets):
    """The parameters a row runs with (sim.params.read_params' rule)."""
    explicit = {k: v for k, v in row.items() if k != "description"}
    unknown = sorted(set(explicit) - set(defaults))
    if unknown:
        raise KeyError(f"unknown columns {unknown}")
    p = dict(defaults)
    p.update(explicit)
    for k, v in presets[p["preset"]].items():
        if k not in explicit:
            p[k] = v
    return p


def run_name(p, kind="impact"):
    """The scene name (HDF5 stem) a row's parameters give: sim.debris_impact.scene_from_params'
    and sim.cable_test.scene_from_params' naming (tests check the two agree)."""
    if kind == "cables":
        return f"cable_load_test_cable{p['loaded_cable']}"
    return (f"debris_impact_{p['preset']}_{p['fluid']}_theta{p['slope_deg']:g}_phi{p['solid_fraction']:g}"
            f"_{p['barrier_type']}{p['tag']}")


def study_rows(study_dir, table=None):
    """[(line, description, params, run name)] of a study's table."""
    mod = scene_module(study_dir)
    _, info = study_info(study_dir)
    kind = "cables" if info["kind"] == "cables" else "impact"
    table = table or default_table(study_dir)
    rows = []
    for line, row in sorted(read_table(table).items()):
        p = resolve(row, mod.DEFAULTS, mod.PRESETS)
        rows.append((line, row.get("description", f"line{line}"), p, run_name(p, kind)))
    return rows


def _flat(d, prefix=""):
    out = {}
    for k, v in d.items():
        key = f"{prefix}/{k}" if prefix else k
        out.update(_flat(v, key) if isinstance(v, dict) else {key: v})
    return out


ABSENT = "(absent)"     # a field the run's version of the scene did not have


def scene_changes(run_scene, params, module):
    """{field: (the run's value, the value now)} where the scene the run recorded (``load_run``'s
    ``scene``) differs from what ``module.scene_from_params(params)`` builds with this checkout,
    the output path aside: what was changed in the code or its defaults since the run."""
    then = _flat(run_scene)
    now = _flat(json.loads(module.scene_from_params(params).to_json()))
    return {k: (then.get(k, ABSENT), now.get(k, ABSENT)) for k in sorted(set(then) | set(now))
            if k != "outputs/h5_path" and then.get(k, ABSENT) != now.get(k, ABSENT)}


def failure_reason(log_path):
    """The last error line of a run's log (``yade-batch --log @.log``), or why there is none."""
    if not os.path.isfile(log_path):
        return "not run (no log)"
    errors = [line.strip() for line in open(log_path, errors="replace")
              if re.match(r"^\s*[\w.]*(Error|Exception|Terminated)\b", line)]
    return errors[-1].replace("|", "/") if errors else "no error in its log (still running, or killed)"


def find_h5(name, search_dirs, accept=os.path.isfile):
    """The first ``<name>.h5`` in search_dirs that ``accept`` takes (default: any file), or None."""
    for d in search_dirs:
        path = os.path.join(d, f"{name}.h5")
        if os.path.isfile(path) and accept(path):
            return path
    return None


# ---------------------------------------------------------------------------------------
# per-run numbers

def _series(f, group):
    out = {}
    if f"series/{group}" not in f:
        return out, {}
    g = f[f"series/{group}"]
    for k, ds in g.items():
        if isinstance(ds, h5py.Dataset):
            a = np.asarray(ds[()], dtype=float)
            out[k] = a[:, 0] if a.ndim == 2 and a.shape[1] == 1 else a
    n = min((len(a) for a in out.values()), default=0)
    return {k: a[:n] for k, a in out.items()}, dict(g.attrs)


def load_run(path):
    """Everything the summaries use from one HDF5 file, as plain arrays and numbers."""
    run = {"path": path}
    with h5py.File(path, "r") as f:
        run["scene"] = json.loads(f.attrs.get("scene", "{}"))
        run["wall_time_s"] = float(f.attrs.get("wall_time_s", np.nan))
        run["cpu_time_s"] = float(f.attrs.get("cpu_time_s", np.nan))
        run["static_reached"] = bool(f.attrs.get("static_reached", False))
        run["omp_threads"] = int(f.attrs.get("omp_threads", ROW_OMP_THREADS))
        for g in ("debris", "impact", "bonds", "net", "anchors"):
            run[g], run[g + "_attrs"] = _series(f, g)
        run["break_log"] = None
        if "tables/break_log" in f:
            ds = f["tables/break_log"]
            fields = [s for s in str(ds.attrs.get("fields", "")).split(",") if s]
            rows = np.asarray(ds[()], dtype=float).reshape(-1, len(fields)) if fields else np.zeros((0, 0))
            run["break_log"] = {k: rows[:, i] for i, k in enumerate(fields)}
        run["final"] = {k: ds[()] for k, ds in f["final"].items()} if "final" in f else {}
        snaps = sorted(f["snapshots"]) if "snapshots" in f else []
        run["last_grains"] = ({k: f[f"snapshots/{snaps[-1]}/{k}"][()] for k in ("grain_positions_m", "grain_radii_m")}
                              if snaps and "grain_positions_m" in f[f"snapshots/{snaps[-1]}"] else None)
        if "cables" in f:
            run["cables"] = {k: {n: g[n][()] for n in g} for k, g in f["cables"].items()}
    return run


def net_geometry(run):
    """Extent of the net in the frame the break log uses: y from the bed up, z across."""
    net = dict(run["scene"].get("barrier", {}).get("net_params", []))
    p0 = run["final"].get("node_initial_positions_m")
    if p0 is not None and len(p0):
        p0 = np.asarray(p0, dtype=float)
        return dict(y0_m=float(p0[:, 1].min()), height_m=float(np.ptp(p0[:, 1])),
                    z0_m=float(p0[:, 2].min()), width_m=float(np.ptp(p0[:, 2])))
    return dict(y0_m=0.0, height_m=float(net.get("height_m", np.nan)), z0_m=0.0,
                width_m=float(net.get("width_m", np.nan)))


def held_by_net(grain_positions_m, grain_radii_m, node_positions_m, node_initial_positions_m, line_x_m):
    """Which grains past the barrier's installed line (x > ``line_x_m``) the deformed net holds:
    some node within reach across the flow (in the y-z plane, within twice the net's median
    spacing between neighbouring nodes as installed) lies downstream of the grain's upstream
    side (x_node >= x - r). A grain that went over the top or through a torn net has no node
    there; one in the net's bulge has the net behind it."""
    p = np.asarray(grain_positions_m, float).reshape(-1, 3)
    r = np.asarray(grain_radii_m, float).reshape(-1)
    nodes = np.asarray(node_positions_m, float).reshape(-1, 3)
    yz0 = np.asarray(node_initial_positions_m, float).reshape(-1, 3)[:, 1:]
    gaps = np.linalg.norm(yz0[:, None, :] - yz0[None, :, :], axis=2)
    np.fill_diagonal(gaps, np.inf)
    reach = 2.0 * float(np.median(gaps.min(axis=1)))
    held = np.zeros(len(p), bool)
    for i in np.flatnonzero(p[:, 0] > line_x_m):
        near = np.linalg.norm(nodes[:, 1:] - p[i, 1:], axis=1) <= reach
        held[i] = bool(np.any(nodes[near, 0] >= p[i, 0] - r[i]))
    return held


def held_fraction(run, m):
    """Grains upstream of the installed line plus those the deformed net holds past it
    (``held_by_net``, at the last snapshot), over the initial grain mass."""
    g, fin = run.get("last_grains"), run["final"]
    line = run["scene"].get("channel", {}).get("barrier_x_m")
    if g is None or line is None or "node_positions_m" not in fin or not np.isfinite(m["initial_mass_kg"]):
        return np.nan
    p, r = g["grain_positions_m"], g["grain_radii_m"]
    mass = float(run["scene"]["debris"]["material"]["density_kg_m3"]) * sphere_volume_m3(r)
    held = held_by_net(p, r, fin["node_positions_m"], fin["node_initial_positions_m"], line)
    return float((mass[p[:, 0] <= line].sum() + mass[held].sum()) / m["initial_mass_kg"])


def cable_metrics(run):
    """The numbers of one Group III load test: each cable's largest out-of-plane displacement
    ``max_displacement_cable_<No.>_m`` (|x - x_installed|), and the wall time."""
    m = {"wall_time_s": run["wall_time_s"]}
    with h5py.File(run["path"], "r") as f:
        for name in f.get("cables", {}):
            m[f"max_displacement_{name}_m"] = float(np.max(np.abs(f["cables"][name]["displacement_x_m"][:])))
    return m


def largest_bond_heights(bonds, geom):
    """(height above the net's lowest nodes [m] of the bond that carried the net's largest
    force when that force peaked, the net's largest bond force at the reports where it sat in
    the net's upper half [N], 0 if it never did) from ``series/bonds``; nan without positions."""
    f, pos = bonds.get("max_bond_force_N"), bonds.get("max_bond_position_m")
    if f is None or pos is None or not len(f):
        return np.nan, np.nan
    f = np.asarray(f, float).reshape(-1)
    height = np.asarray(pos, float).reshape(-1, 3)[:, 1] - geom["y0_m"]
    upper = height > 0.5 * geom["height_m"]
    return float(height[int(np.argmax(f))]), float(f[upper].max()) if upper.any() else 0.0


def _max(s, k):
    return float(np.max(s[k])) if k in s and len(s[k]) else np.nan


def _argmax_t(s, k):
    return float(s["time_s"][int(np.argmax(s[k]))]) if k in s and len(s[k]) else np.nan


def smoothed_peak(t, f, window_s=SMOOTHING_WINDOW_S):
    """The largest running mean of ``f`` over ``window_s`` (reports evenly spaced in ``t``)."""
    if len(f) < 2:
        return float(np.max(f)) if len(f) else np.nan
    n = max(1, int(round(window_s / float(np.median(np.diff(t))))))
    if n >= len(f):
        return float(np.mean(f))
    c = np.cumsum(np.concatenate([[0.0], np.asarray(f, float)]))
    return float(np.max((c[n:] - c[:-n]) / n))


def f_t_N(run):
    """(F_T, its grains' part) [N] of a run: F_T = m_T g sin(theta) with m_T the grains plus
    the water in the block (paper, Fig. 8; ``sim.reporters.DebrisReporter``). A file written
    before the water was recorded (no ``water_mass_kg``) holds the grains' F_T only: right
    for a dry run, unknown (nan) for a mixture."""
    a = run["debris_attrs"]
    if "water_mass_kg" in a:
        return float(a["F_T_N"]), float(a["F_T_grains_N"])
    grains = float(a.get("F_T_N", np.nan))
    return (grains if run["scene"].get("fluid") is None else np.nan), grains


# what a file without ``series/bonds``' stresses_read attribute holds (sim.reporters.STRESSES_READ)
STRESSES_AT_CHECKS = "each bond at the breakage check's last read of it"


def metrics(run, **classify_kwargs):
    """The numbers of one impact run (definitions in the summaries' notes)."""
    from .failure_modes import classify
    d, im, b, net = run["debris"], run["impact"], run["bonds"], run["net"]
    m = {}
    m["F_T_N"], m["F_T_grains_N"] = f_t_N(run)
    m["initial_mass_kg"] = float(run["debris_attrs"].get("initial_mass_kg", np.nan))
    m["peak_impact_N"] = _max(im, "impact_force_N")
    m["peak_impact_smoothed_N"] = smoothed_peak(im.get("time_s", np.zeros(0)), im.get("impact_force_N", np.zeros(0)))
    m["t_peak_impact_s"] = _argmax_t(im, "impact_force_N")
    if "impact_force_N" in im and len(im["time_s"]):
        t = im["time_s"]
        tail = t >= t[-1] - STATIONARY_TAIL_FRACTION * (t[-1] - t[0])
        m["stationary_impact_N"] = float(np.mean(im["impact_force_N"][tail]))
        m["end_time_s"] = float(t[-1])
    else:
        m["stationary_impact_N"] = m["end_time_s"] = np.nan
    m["retained_fraction"] = float(d["retained_fraction"][-1]) if "retained_fraction" in d and len(d["retained_fraction"]) else np.nan
    m["held_fraction"] = held_fraction(run, m)
    m["max_mean_velocity_x_m_s"] = _max(d, "mean_velocity_x_m_s")
    m["max_mean_velocity_y_m_s"] = _max(d, "mean_velocity_y_m_s")
    m["max_speed_m_s"] = _max(d, "max_speed_m_s")
    m["max_elongation_m"] = _max(net, "max_elongation_x_m")
    m["max_tensile_N"] = _max(b, "total_tensile_force_N")
    m["max_total_force_N"] = _max(b, "total_force_N")
    m["max_bond_force_N"] = _max(b, "max_bond_force_N")
    m["t_peak_max_bond_force_s"] = _argmax_t(b, "max_bond_force_N")
    m["max_utilisation"] = _max(b, "max_utilisation")
    m["max_sigma_Pa"] = _max(b, "max_sigma_Pa")
    m["stresses_read"] = str(run["bonds_attrs"].get("stresses_read", STRESSES_AT_CHECKS))
    comps = [c for c in str(run["bonds_attrs"].get("components", "")).split(",") if c]
    m["max_bond_component"] = ""
    if "max_bond_force_N" in b and "max_bond_component" in b and len(b["max_bond_force_N"]):
        c = int(round(b["max_bond_component"][int(np.argmax(b["max_bond_force_N"]))]))
        m["max_bond_component"] = comps[c] if 0 <= c < len(comps) else str(c)
    geom = net_geometry(run)
    m["max_bond_height_m"], m["upper_half_max_bond_force_N"] = largest_bond_heights(b, geom)
    log = run["break_log"] or {}
    n_log = len(log.get("time_s", []))
    m["broken_bonds"] = int(b["broken_bonds"][-1]) if "broken_bonds" in b and len(b["broken_bonds"]) else n_log
    m["first_break_s"] = float(np.min(log["time_s"])) if n_log else np.nan
    m["mode"], m["mode_why"] = classify(log, geom, m["max_elongation_m"], **classify_kwargs)
    m["wall_time_s"] = run["wall_time_s"]
    for c in comps:
        m[f"max_total_force_{c}_N"] = _max(b, f"total_force_{c}_N")
        m[f"max_mean_force_per_bond_{c}_N"] = _max(b, f"mean_force_per_bond_{c}_N")
    for k in sorted((k for k in b if re.fullmatch(r"cable_\d+_force_N", k)), key=lambda k: int(k.split("_")[1])):
        m[f"peak_{k}"] = _max(b, k)
        m[f"t_peak_{k}"] = _argmax_t(b, k)
    return m
