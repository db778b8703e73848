"""Figures of one run, read from its HDF5 file alone (no YADE), in the style of the paper.

    /usr/bin/python3 -m studies.plot_run RUN.h5 [OUT_DIR]

OUT_DIR defaults to ``<RUN>_plots`` next to the file. One PNG a figure, named
``<run stem>_<figure>.png``:

* ``impact_force``      impact force on the barrier vs time, with the F_T = m_T g sin(theta)
                        reference line (Fig. 5; m_T grains plus the block's water, and the
                        grains' part alone dotted for a mixture);
* ``mean_velocity``     mean debris velocity along x and along y vs time (Fig. 6);
* ``tensile_force``     total tensile force in the net (Eq. 24) vs time (Fig. 13);
* ``net_deformation``   largest elongation along x vs time, and the centre-span profile:
                        the nodes of the centre column, initial and final x against y (Fig. 18);
* ``retained_mass``     retained mass fraction (grains upstream of the barrier's installed
                        line) vs time, and the retained / in-flight / passed masses;
* ``component_forces``  per-component total force and mean force per bond, per-cable force;
* ``max_bond_force``    the largest bond force vs time (marker per component) and the broken
                        bond count, with the break-log times.

A group the run did not write (no barrier: no ``impact``/``bonds``/``net``; a static cable
test: no ``debris``) only removes the figures or panels that need it; each omission is
reported. Axis labels carry the ``units`` attribute of the plotted dataset.
"""
import json
import os
import sys

import h5py
import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


class Series:
    """The datasets of one ``series/<group>``, trimmed to a common row count (a run killed
    between two appends of one report leaves the group's datasets one row apart)."""

    def __init__(self, group):
        self.attrs = dict(group.attrs)
        self.data, self.units = {}, {}
        for name, ds in group.items():
            if not isinstance(ds, h5py.Dataset):
                continue
            a = np.asarray(ds[()], dtype=float)
            if a.ndim == 2 and a.shape[1] == 1:
                a = a[:, 0]
            self.data[name] = a
            self.units[name] = str(ds.attrs.get("units", ""))
        n = min((len(a) for a in self.data.values()), default=0)
        self.data = {k: a[:n] for k, a in self.data.items()}
        self.rows = n

    def __contains__(self, name):
        return name in self.data

    def __getitem__(self, name):
        return self.data[name]

    def label(self, name, text=None):
        return axis_label(text or name, self.units.get(name, ""))


def axis_label(text, units):
    units = "-" if units in ("1", "") else units
    return f"{text} [{units}]"


def strip_units_suffix(name):
    for suffix in ("_m_s", "_kg", "_N", "_m", "_s", "_J"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


def load(h5_path):
    """Everything the figures need, as plain arrays: series groups, final net, break log."""
    run = {"series": {}, "final": {}, "break_log": None, "attrs": {}}
    with h5py.File(h5_path, "r") as f:
        run["attrs"] = dict(f.attrs)
        if "series" in f:
            for gname, g in f["series"].items():
                s = Series(g)
                if s.rows > 0 and "time_s" in s:
                    run["series"][gname] = s
        if "final" in f:
            for name, ds in f["final"].items():
                run["final"][name] = ds[()]
        if "tables/break_log" in f:
            ds = f["tables/break_log"]
            fields = str(ds.attrs.get("fields", "")).split(",")
            rows = np.asarray(ds[()], dtype=float).reshape(-1, len(fields)) if fields != [""] else None
            if rows is not None:
                run["break_log"] = {name: rows[:, k] for k, name in enumerate(fields)}
                run["break_log"]["_criteria"] = str(ds.attrs.get("criteria", "")).split(",")
    try:
        run["name"] = json.loads(run["attrs"].get("scene", "{}")).get("name")
    except (TypeError, ValueError):
        run["name"] = None
    run["name"] = run["name"] or os.path.splitext(os.path.basename(h5_path))[0]
    return run


def _time_axis(ax, s):
    ax.set_xlabel(s.label("time_s", "time"))
    ax.grid(alpha=0.3)


def fig_impact_force(run, fig):
    s = run["series"].get("impact")
    if s is None or "impact_force_N" not in s:
        return "no series/impact/impact_force_N (run without barrier?)"
    ax = fig.subplots()
    ax.plot(s["time_s"], s["impact_force_N"], lw=1.2, label="impact force (normal to the net)")
    debris = run["series"].get("debris")
    f_t = debris.attrs.get("F_T_N") if debris is not None else None
    if f_t is not None:
        ax.axhline(float(f_t), color="k", ls="--", lw=1, label=f"F_T = m_T g sin(theta) = {float(f_t):.4g} N")
        water = float(debris.attrs.get("water_mass_kg", 0.0))
        if water > 0:
            f_g = float(debris.attrs["F_T_grains_N"])
            ax.axhline(f_g, color="k", ls=":", lw=1, label=f"the grains' part alone = {f_g:.4g} N "
                                                           f"(m_T includes {water:.4g} kg of water)")
    _time_axis(ax, s)
    ax.set_ylabel(s.label("impact_force_N", "impact force"))
    ax.legend(fontsize=8)
    ax.set_title("Impact force on the barrier (cf. Fig. 5)", fontsize=10)


def fig_mean_velocity(run, fig):
    s = run["series"].get("debris")
    names = [n for n in ("mean_velocity_x_m_s", "mean_velocity_y_m_s") if s is not None and n in s]
    if not names:
        return "no series/debris mean velocities (run without debris?)"
    axes = fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0]
    for ax, name, text in zip(axes, names, ["mean velocity along x", "mean velocity along y"]
                              if len(names) == 2 else [strip_units_suffix(names[0]).replace("_", " ")]):
        ax.plot(s["time_s"], s[name], lw=1.2)
        ax.set_ylabel(s.label(name, text))
        ax.grid(alpha=0.3)
    _time_axis(axes[-1], s)
    axes[0].set_title("Mean debris velocity (cf. Fig. 6)", fontsize=10)


def fig_tensile_force(run, fig):
    s = run["series"].get("bonds")
    if s is None or "total_tensile_force_N" not in s:
        return "no series/bonds/total_tensile_force_N (run without barrier?)"
    ax = fig.subplots()
    ax.plot(s["time_s"], s["total_tensile_force_N"], lw=1.2, label="total tensile force")
    _time_axis(ax, s)
    ax.set_ylabel(s.label("total_tensile_force_N", "total tensile force"))
    ax.set_title("Total tensile force in the net (cf. Fig. 13)", fontsize=10)


def centre_column(final):
    """Indices of the nodes of the centre column, ordered by initial height (y), or None."""
    need = ("node_initial_positions_m", "node_positions_m", "node_col")
    if any(k not in final for k in need) or len(final["node_col"]) == 0:
        return None
    p0 = np.asarray(final["node_initial_positions_m"], dtype=float)
    col = np.asarray(final["node_col"])
    mid = 0.5 * (p0[:, 2].min() + p0[:, 2].max())
    cols = np.unique(col)
    mean_z = np.array([p0[col == c, 2].mean() for c in cols])
    centre = cols[np.argmin(np.abs(mean_z - mid))]
    idx = np.flatnonzero(col == centre)
    return idx[np.argsort(p0[idx, 1])], centre


def fig_net_deformation(run, fig):
    s = run["series"].get("net")
    have_series = s is not None and "max_elongation_x_m" in s
    profile = centre_column(run["final"])
    if not have_series and profile is None:
        return "no series/net and no final/node_* (run without barrier?)"
    axes = fig.subplots(1, int(have_series) + int(profile is not None), squeeze=False)[0]
    k = 0
    if have_series:
        ax = axes[k]
        k += 1
        ax.plot(s["time_s"], s["max_elongation_x_m"], lw=1.2)
        _time_axis(ax, s)
        ax.set_ylabel(s.label("max_elongation_x_m", "largest elongation along x"))
        ax.set_title("Largest net elongation along x", fontsize=10)
    if profile is not None:
        idx, centre = profile
        ax = axes[k]
        p0 = np.asarray(run["final"]["node_initial_positions_m"], dtype=float)[idx]
        p1 = np.asarray(run["final"]["node_positions_m"], dtype=float)[idx]
        ax.plot(p0[:, 0], p0[:, 1], "o--", ms=3, color="0.5", label="initial")
        ax.plot(p1[:, 0], p1[:, 1], "o-", ms=3, color="C3", label="final")
        ax.set_xlabel(axis_label("x", "m"))
        ax.set_ylabel(axis_label("y", "m"))
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(f"Centre-span profile (column {int(centre)}, cf. Fig. 18)", fontsize=10)
    else:
        axes[0].text(0.02, 0.02, "no final/node_* positions: no profile", transform=axes[0].transAxes,
                     fontsize=7)


def fig_retained_mass(run, fig):
    s = run["series"].get("debris")
    if s is None or "retained_fraction" not in s:
        return "no series/debris/retained_fraction (run without debris?)"
    masses = [n for n in ("retained_mass_kg", "in_flight_mass_kg", "passed_mass_kg") if n in s]
    axes = fig.subplots(1, 2 if masses else 1, squeeze=False)[0]
    ax = axes[0]
    ax.plot(s["time_s"], s["retained_fraction"], lw=1.2)
    _time_axis(ax, s)
    ax.set_ylabel(s.label("retained_fraction", "retained mass fraction"))
    ax.set_title("Retained fraction of the debris", fontsize=10)
    if masses:
        ax = axes[1]
        for name in masses:
            ax.plot(s["time_s"], s[name], lw=1.2, label=strip_units_suffix(name).replace("_", " "))
        m0 = s.attrs.get("initial_mass_kg")
        if m0 is not None:
            ax.axhline(float(m0), color="k", ls=":", lw=1, label="initial mass")
        _time_axis(ax, s)
        ax.set_ylabel(s.label(masses[0], "mass"))
        ax.legend(fontsize=8)
        ax.set_title("Debris mass accounting", fontsize=10)


def _components(s):
    names = str(s.attrs.get("components", "")).split(",")
    return [c for c in names if c]


def fig_component_forces(run, fig):
    s = run["series"].get("bonds")
    if s is None:
        return "no series/bonds (run without barrier?)"
    comps = _components(s) or sorted({n[len("total_force_"):-2] for n in s.data
                                      if n.startswith("total_force_") and n.endswith("_N")})
    totals = [(c, f"total_force_{c}_N") for c in comps if f"total_force_{c}_N" in s]
    means = [(c, f"mean_force_per_bond_{c}_N") for c in comps if f"mean_force_per_bond_{c}_N" in s]
    cables = sorted((n for n in s.data if n.startswith("cable_") and n.endswith("_force_N")),
                    key=lambda n: int(n.split("_")[1]))
    panels = [p for p in (("total force per component", totals), ("mean force per bond", means),
                          ("force per cable", [(n.split("_")[1], n) for n in cables])) if p[1]]
    if not panels:
        return "series/bonds has no per-component or per-cable forces"
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    for ax, (title, lines) in zip(axes, panels):
        for label, name in lines:
            ax.plot(s["time_s"], s[name], lw=1.2,
                    label=(f"cable No. {label}" if name.startswith("cable_") else label.replace("_", " ")))
        if title == "total force per component" and "total_force_N" in s:
            ax.plot(s["time_s"], s["total_force_N"], "k:", lw=1, label="all bonds")
        _time_axis(ax, s)
        ax.set_ylabel(s.label(lines[0][1], title))
        ax.legend(fontsize=7)
        ax.set_title(title.capitalize(), fontsize=10)


def fig_max_bond_force(run, fig):
    s = run["series"].get("bonds")
    if s is None or "max_bond_force_N" not in s:
        return "no series/bonds/max_bond_force_N (run without barrier?)"
    has_broken = "broken_bonds" in s
    axes = fig.subplots(1, 2 if has_broken else 1, squeeze=False)[0]
    ax = axes[0]
    t, fmax = s["time_s"], s["max_bond_force_N"]
    ax.plot(t, fmax, color="0.6", lw=0.8)
    comps = _components(s)
    if "max_bond_component" in s:
        which = np.rint(s["max_bond_component"]).astype(int)
        for c in np.unique(which):
            sel = which == c
            name = comps[c] if 0 <= c < len(comps) else ("no intact bond" if c < 0 else f"component {c}")
            ax.plot(t[sel], fmax[sel], ".", ms=4, label=name.replace("_", " "))
        ax.legend(fontsize=7, title="component of the largest", title_fontsize=7)
    _time_axis(ax, s)
    ax.set_ylabel(s.label("max_bond_force_N", "largest bond force"))
    ax.set_title("Largest bond force", fontsize=10)
    if has_broken:
        ax = axes[1]
        ax.step(t, s["broken_bonds"], where="post", lw=1.2, label="broken bonds (series)")
        log = run["break_log"]
        if log is not None and "time_s" in log and len(log["time_s"]):
            tb = np.sort(log["time_s"])
            ax.plot(tb, np.arange(1, len(tb) + 1), "x", ms=4, color="C3", label="break log")
        _time_axis(ax, s)
        ax.set_ylabel(s.label("broken_bonds", "broken bonds"))
        ax.yaxis.set_major_locator(matplotlib.ticker.MaxNLocator(integer=True))
        ax.legend(fontsize=7)
        ax.set_title("Broken bonds", fontsize=10)


FIGURES = [
    ("impact_force", fig_impact_force, (6.0, 4.0)),
    ("mean_velocity", fig_mean_velocity, (6.0, 5.5)),
    ("tensile_force", fig_tensile_force, (6.0, 4.0)),
    ("net_deformation", fig_net_deformation, (10.0, 4.2)),
    ("retained_mass", fig_retained_mass, (10.0, 4.0)),
    ("component_forces", fig_component_forces, (13.0, 4.0)),
    ("max_bond_force", fig_max_bond_force, (10.0, 4.0)),
]


def plot_run(h5_path, out_dir=None, skipped=None):
    """Write the run's figures into ``out_dir`` and return their paths. A figure whose data
    the file does not hold is left out; ``(figure, reason)`` goes to the list ``skipped``
    if one is given, and is printed otherwise."""
    run = load(h5_path)
    stem = os.path.splitext(os.path.basename(h5_path))[0]
    if out_dir is None:
        out_dir = os.path.join(os.path.dirname(os.path.abspath(h5_path)), f"{stem}_plots")
    os.makedirs(out_dir, exist_ok=True)
    written = []
    for key, draw, size in FIGURES:
        fig = plt.figure(figsize=size)
        try:
            reason = draw(run, fig)
            if reason is None:
                fig.suptitle(run["name"], fontsize=8, y=0.995, color="0.4")
                fig.tight_layout()
                path = os.path.join(out_dir, f"{stem}_{key}.png")
                fig.savefig(path, dpi=120)
                written.append(path)
        finally:
            plt.close(fig)
        if reason is not None:
            if skipped is None:
                print(f"skipped {key}: {reason}", file=sys.stderr)
            else:
                skipped.append((key, reason))
    return written


def main(argv):
    if len(argv) not in (1, 2):
        sys.exit(__doc__)
    for path in plot_run(argv[0], argv[1] if len(argv) == 2 else None):
        print(path)


if __name__ == "__main__":
    main(sys.argv[1:])
