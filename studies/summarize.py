"""Figures and a summary of one parametric study, from its runs' HDF5 files alone.

    /usr/bin/python3 -m studies.summarize STUDY_DIR RESULTS_DIR [--table T] [--runs DIR ...] [--per-run]

STUDY_DIR is ``studies/<name>``; RESULTS_DIR (relative to STUDY_DIR, or absolute) is where the
runs were written (``cd STUDY_DIR/RESULTS_DIR && yade-batch ../params.table ...``) and where
the figures and ``summary.md`` go. ``--table`` picks another table of the study (e.g.
``smoke.table``, relative to STUDY_DIR); ``--runs`` adds folders to look for the HDF5 files
in; ``--per-run`` also draws every run's own figures (``studies.plot_run``) into
``RESULTS_DIR/runs/``. Each row of the table names one file (``studies.runs.run_name``);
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
* max elongation: the largest ``series/net/max_elongation_x_m``;
* failure mode: ``studies.failure_modes.classify`` with its default parameters.
"""
import argparse
import math
import os
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from . import runs as R  # noqa: E402
from .failure_modes import DEFAULTS as MODE_DEFAULTS  # noqa: E402
from .formatting import fmt  # noqa: E402
from .pending import complete  # noqa: E402

HOLDS, FAILS, NA = "holds", "does not hold", "cannot be evaluated"


class Claim:
    def __init__(self, text, numbers, verdict, rule):
        self.text, self.numbers, self.verdict, self.rule = text, numbers, verdict, rule

    def md(self):
        return f"- **{self.text}** — {self.numbers}. Rule: {self.rule}. **{self.verdict}**."


def strictly_increasing(values):
    v = np.asarray(values, dtype=float)
    return bool(len(v) >= 2 and np.all(np.diff(v) > 0))


def series_claim(text, xs, ys, xunit, yunit, expected_n, rule="strictly increasing over the runs present"):
    pairs = [(x, y) for x, y in zip(xs, ys) if np.isfinite(y)]
    numbers = f"{', '.join(fmt(x) for x, _ in pairs)} {xunit}: {', '.join(fmt(y) for _, y in pairs)} {yunit}"
    if len(pairs) < 2:
        return Claim(text, numbers or "no runs", f"{NA} (fewer than 2 runs)", rule)
    verdict = HOLDS if strictly_increasing([y for _, y in pairs]) else FAILS
    if len(pairs) < expected_n:
        verdict += f" (on {len(pairs)} of {expected_n} runs)"
    return Claim(text, numbers, verdict, rule)


def linear_fit(x, y):
    x, y = np.asarray(x, float), np.asarray(y, float)
    a, b = np.polyfit(x, y, 1)
    ss_res = float(np.sum((y - (a * x + b)) ** 2))
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - ss_res / ss_tot if ss_tot > 0 else float("nan")
    return a, b, r2


def colours(n):
    cmap = plt.get_cmap("viridis")
    return [cmap(k / max(n - 1, 1)) for k in range(n)]


def savefig(fig, out_dir, name, written):
    fig.tight_layout()
    path = os.path.join(out_dir, f"{name}.png")
    fig.savefig(path, dpi=120)
    plt.close(fig)
    written.append(path)


def _t(run, group):
    return run[group].get("time_s", np.zeros(0))


# ---------------------------------------------------------------------------------------
# Group I: slope

def study_slope(done, out_dir, written, expected_n):
    done = sorted(done, key=lambda r: r["p"]["slope_deg"])
    cs = colours(len(done))
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for r, c in zip(done, cs):
        run = r["run"]
        if "impact_force_N" in run["impact"]:
            ax.plot(_t(run, "impact"), run["impact"]["impact_force_N"], color=c, lw=1.1,
                    label=f"theta = {r['p']['slope_deg']:g} deg")
        if np.isfinite(r["m"]["F_T_N"]):
            ax.axhline(r["m"]["F_T_N"], color=c, ls="--", lw=0.8)
    ax.set_xlabel("time [s]"), ax.set_ylabel("impact force [N]"), ax.grid(alpha=0.3)
    ax.legend(fontsize=8, title="dashed: F_T = m_T g sin(theta)", title_fontsize=7)
    ax.set_title("Impact force vs time per slope (cf. Fig. 5)", fontsize=10)
    savefig(fig, out_dir, "fig05_impact_force_vs_time", written)

    fig, axes = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for r, c in zip(done, cs):
        d = r["run"]["debris"]
        for ax, k in zip(axes, ("mean_velocity_x_m_s", "mean_velocity_y_m_s")):
            if k in d:
                ax.plot(d["time_s"], d[k], color=c, lw=1.1, label=f"theta = {r['p']['slope_deg']:g} deg")
    axes[0].set_ylabel("mean velocity along x [m/s]"), axes[1].set_ylabel("mean velocity along y [m/s]")
    axes[1].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[0].set_title("Mean debris velocity per slope (cf. Fig. 6)", fontsize=10)
    savefig(fig, out_dir, "fig06_mean_velocity", written)

    v = np.array([r["m"]["max_mean_velocity_x_m_s"] for r in done])
    f = np.array([r["m"]["peak_impact_N"] for r in done])
    ok = np.isfinite(v) & np.isfinite(f)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(v[ok], f[ok], "o", color="C0")
    for r, vi, fi in zip(done, v, f):
        if np.isfinite(vi) and np.isfinite(fi):
            ax.annotate(f"{r['p']['slope_deg']:g} deg", (vi, fi), fontsize=7, xytext=(3, 3), textcoords="offset points")
    fit = None
    if ok.sum() >= 2 and np.ptp(v[ok]) > 0:
        fit = linear_fit(v[ok], f[ok])
        xx = np.linspace(v[ok].min(), v[ok].max(), 50)
        ax.plot(xx, fit[0] * xx + fit[1], "k--", lw=1,
                label=f"F = {fit[0]:.4g} v + {fit[1]:.4g}, R^2 = {fmt(fit[2], 3)}")
        ax.legend(fontsize=8)
    ax.set_xlabel("max mean flow velocity along x [m/s]"), ax.set_ylabel("peak impact force [N]")
    ax.grid(alpha=0.3)
    ax.set_title("Peak impact force vs max flow velocity (cf. Fig. 7)", fontsize=10)
    savefig(fig, out_dir, "fig07_peak_force_vs_velocity", written)

    th = [r["p"]["slope_deg"] for r in done]
    claims = [
        series_claim("Peak impact force grows with slope angle (20-35 deg)", th,
                     [r["m"]["peak_impact_N"] for r in done], "deg", "N", expected_n),
        series_claim("Stationary impact force grows with slope angle (20-35 deg)", th,
                     [r["m"]["stationary_impact_N"] for r in done], "deg", "N", expected_n),
    ]
    rule = "linear least-squares fit of peak force on max flow velocity; holds if R^2 >= 0.9 (needs >= 3 runs)"
    if fit is None or ok.sum() < 3:
        claims.append(Claim("Peak force grows about linearly with the maximum flow velocity",
                            f"{int(ok.sum())} runs", f"{NA} (fewer than 3 runs)", rule))
    else:
        nums = (f"v = {', '.join(fmt(x) for x in v[ok])} m/s, F = {', '.join(fmt(x) for x in f[ok])} N; "
                f"slope {fit[0]:.4g} N s/m, R^2 = {fit[2]:.3f}")
        verdict = HOLDS if fit[0] > 0 and fit[2] >= 0.9 else FAILS
        if ok.sum() < expected_n:
            verdict += f" (on {int(ok.sum())} of {expected_n} runs)"
        claims.append(Claim("Peak force grows about linearly with the maximum flow velocity", nums, verdict, rule))
    return claims


# ---------------------------------------------------------------------------------------
# Group II: solid fraction

THRESHOLD_PHI = 0.5508


def growth_then_level(phis, vals):
    """(verdict, rule) for "grows with phi up to ~55 %, then levels off"."""
    rule = ("below the threshold (phi <= 55.08 %) the values rise with phi (Spearman rank correlation "
            ">= 0.8), and above it (55.08 -> 60.41 %) the slope dv/dphi is less than half the mean "
            "slope below it (v(55.08 %) - v(lowest phi)) / (55.08 % - lowest phi)")
    phis, vals = np.asarray(phis, float), np.asarray(vals, float)
    ok = np.isfinite(vals)
    phis, vals = phis[ok], vals[ok]
    below = phis <= THRESHOLD_PHI + 1e-9
    if below.sum() < 3 or not np.any(np.isclose(phis, THRESHOLD_PHI)) or not np.any(phis > THRESHOLD_PHI + 1e-9):
        return f"{NA} (needs >= 3 runs up to 55.08 % including it, and one above)", rule
    from_rank = lambda a: np.argsort(np.argsort(a))  # noqa: E731
    rho = float(np.corrcoef(from_rank(phis[below]), from_rank(vals[below]))[0, 1])
    i_t = int(np.flatnonzero(np.isclose(phis, THRESHOLD_PHI))[0])
    lo = int(np.argmin(np.where(below, phis, np.inf)))
    slope_below = (vals[i_t] - vals[lo]) / (phis[i_t] - phis[lo])
    above = np.flatnonzero(phis > THRESHOLD_PHI + 1e-9)
    j = int(above[np.argmax(phis[above])])
    slope_above = (vals[j] - vals[i_t]) / (phis[j] - phis[i_t])
    grows = rho >= 0.8
    levels = slope_below > 0 and abs(slope_above) < 0.5 * slope_below
    verdict = HOLDS if grows and levels else FAILS
    return (f"{verdict} (Spearman below {rho:.2f}; slope below {slope_below:.3g}, above {slope_above:.3g} per unit phi)",
            rule)


def study_solid_fraction(done, out_dir, written, expected_n):
    by_fluid = {}
    for r in sorted(done, key=lambda r: r["p"]["solid_fraction"]):
        by_fluid.setdefault(r["p"]["fluid"], []).append(r)
    style = {"mixture": ("o-", "C0"), "dry": ("s--", "C1")}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for fluid, rs in by_fluid.items():
        mk, c = style.get(fluid, ("^-", "C2"))
        phi = [100 * r["p"]["solid_fraction"] for r in rs]
        axes[0].plot(phi, [r["m"]["peak_impact_N"] / r["m"]["F_T_N"] for r in rs], mk, color=c, label=f"{fluid}: peak / F_T")
        axes[0].plot(phi, [r["m"]["stationary_impact_N"] / r["m"]["F_T_N"] for r in rs], mk, color=c, alpha=0.5,
                     mfc="none", label=f"{fluid}: stationary / F_T")
        if fluid == "mixture":
            axes[0].plot(phi, [r["m"]["peak_impact_N"] / r["m"]["F_T_grains_N"] for r in rs], ":", color=c, lw=1,
                         label="mixture: peak / F_T of the grains alone (old normalisation)")
        axes[1].plot(phi, [100 * r["m"]["retained_fraction"] for r in rs], mk, color=c, label=fluid)
    axes[0].set_ylabel("impact force / F_T [-]"), axes[1].set_ylabel("retained mass [% of initial]")
    for ax in axes:
        ax.set_xlabel("solid fraction phi [%]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    axes[0].set_title("Normalised peak and stationary force (cf. Fig. 8a)", fontsize=10)
    axes[1].set_title("Retained particle mass (cf. Fig. 8b)", fontsize=10)
    savefig(fig, out_dir, "fig08_solid_fraction", written)

    claims = []
    for fluid, rs in by_fluid.items():
        phi = [r["p"]["solid_fraction"] for r in rs]
        for what, key in (("Normalised peak force", "peak_norm"), ("Retained mass", "retained_fraction")):
            vals = [r["m"]["peak_impact_N"] / r["m"]["F_T_N"] if key == "peak_norm" else r["m"][key] for r in rs]
            verdict, rule = growth_then_level(phi, vals)
            nums = ", ".join(f"{100 * p:.2f} %: {fmt(v, 3)}" for p, v in zip(phi, vals))
            if key == "peak_norm" and fluid == "mixture":
                old = [r["m"]["peak_impact_N"] / r["m"]["F_T_grains_N"] for r in rs]
                nums += (" (F_T = m_T g sin theta, m_T grains plus water; over the grains' F_T alone: "
                         + ", ".join(f"{100 * p:.2f} %: {fmt(v, 3)}" for p, v in zip(phi, old)) + ")")
            claims.append(Claim(f"{what} ({fluid}) grows with solid fraction up to ~55 %, then levels off",
                                nums, verdict, rule))
    pairs = {}
    for r in done:
        pairs.setdefault(round(r["p"]["solid_fraction"], 6), {})[r["p"]["fluid"]] = r
    twins = [(phi, d["mixture"], d["dry"]) for phi, d in sorted(pairs.items()) if "mixture" in d and "dry" in d]
    for text, key, sign in (("A mixture's peak force exceeds its dry twin's", "peak_impact_N", 1),
                            ("A mixture's retained mass is lower than its dry twin's", "retained_fraction", -1)):
        rule = "mixture vs dry at every solid fraction where both ran; holds if it is so at all of them"
        if not twins:
            claims.append(Claim(text, "no mixture/dry pair ran", f"{NA} (no pair)", rule))
            continue
        nums = "; ".join(f"{100 * phi:.2f} %: mixture {fmt(m['m'][key])} vs dry {fmt(d['m'][key])}" for phi, m, d in twins)
        ok = [sign * (m["m"][key] - d["m"][key]) > 0 for _, m, d in twins]
        verdict = HOLDS if all(ok) else f"{FAILS} ({sum(ok)} of {len(ok)} pairs)"
        claims.append(Claim(text, nums, verdict, rule))
    return claims


# ---------------------------------------------------------------------------------------
# failure studies

MODE_MARK = {"I": "v", "II": "o", "III": "D", "IV": "s", "none": "."}


def tensile_curves(ax, rs, label_of):
    for r, c in zip(rs, colours(len(rs))):
        b = r["run"]["bonds"]
        if "total_tensile_force_N" in b:
            ax.plot(b["time_s"], b["total_tensile_force_N"], color=c, lw=1, label=label_of(r))
    ax.set_xlabel("time [s]"), ax.set_ylabel("total tensile force [N]"), ax.grid(alpha=0.3)
    ax.legend(fontsize=6, ncol=2)


def mode_points(ax, xs, ys, modes):
    for mode in MODES_ORDER:
        sel = [i for i, m in enumerate(modes) if m == mode]
        if sel:
            ax.plot([xs[i] for i in sel], [ys[i] for i in sel], MODE_MARK[mode], ms=6, ls="none",
                    label=f"mode {mode}")


MODES_ORDER = ("I", "II", "III", "IV", "none")


def strength_transition_verdict(strengths_MPa, broken_bonds):
    """Verdict on "breakage disappears above about 19 MPa" (rule in study_failure_strength)."""
    broke = [x for x, n in zip(strengths_MPa, broken_bonds) if n > 0]
    if not broke:
        return f"{FAILS} (no run broke, down to {min(strengths_MPa):g} MPa)"
    s_b = max(broke)
    above = [x for x in strengths_MPa if x > s_b]
    s_0 = min(above) if above else math.inf
    if s_b >= 21.0 or s_0 < 17.0:
        verdict = FAILS
    elif s_b >= 17.0 and s_0 <= 21.0:
        verdict = HOLDS
    else:
        verdict = f"{NA} (runs too far apart)" if above else f"{NA} (no intact run above it)"
    return verdict + (f" (last breaking strength {s_b:g} MPa, intact from {s_0:g} MPa)" if above
                      else f" (every run up to {max(strengths_MPa):g} MPa broke)")


def study_failure_strength(done, out_dir, written, expected_n):
    rs = sorted(done, key=lambda r: r["p"]["bond_strength_Pa"])
    fig, ax = plt.subplots(figsize=(8, 4.5))
    tensile_curves(ax, rs, lambda r: f"{r['p']['bond_strength_Pa'] / 1e6:g} MPa")
    ax.set_title("Total tensile force per bond strength (cf. Figs. 13-14)", fontsize=10)
    savefig(fig, out_dir, "fig13_tensile_force_vs_time", written)

    s = [r["p"]["bond_strength_Pa"] / 1e6 for r in rs]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    axes[0].plot(s, [r["m"]["max_tensile_N"] for r in rs], "-", color="0.6", lw=1)
    mode_points(axes[0], s, [r["m"]["max_tensile_N"] for r in rs], [r["m"]["mode"] for r in rs])
    axes[0].set_ylabel("max total tensile force [N]")
    axes[1].plot(s, [r["m"]["broken_bonds"] for r in rs], "-", color="0.6", lw=1)
    mode_points(axes[1], s, [r["m"]["broken_bonds"] for r in rs], [r["m"]["mode"] for r in rs])
    axes[1].set_ylabel("broken bonds [-]")
    for ax in axes:
        ax.set_xlabel("bond strength [MPa]"), ax.grid(alpha=0.3), ax.legend(fontsize=7)
    axes[0].set_title("Max total tensile force vs strength, marker = failure mode", fontsize=9)
    axes[1].set_title("Broken bonds vs strength", fontsize=9)
    savefig(fig, out_dir, "fig14_max_tensile_vs_strength", written)

    rule = ("the largest strength at which some bond broke, s_b, and the next strength run, s_0 (intact, "
            "as every run above s_b): the transition lies in (s_b, s_0]; holds if that bracket lies within "
            "17-21 MPa (s_b >= 17 and s_0 <= 21 MPa: within 2 MPa of 19 MPa), does not hold if it lies "
            "outside (s_0 < 17 or s_b >= 21 MPa), else the runs are too far apart to decide")
    k = {r["p"]["bond_k_n_per_area_N_m3"] for r in rs}
    text = "Breakage disappears above a bond strength of about 19 MPa at 400 MN/m stiffness"
    nums = ", ".join(f"{x:g} MPa: {r['m']['broken_bonds']}" for x, r in zip(s, rs)) + " broken bonds"
    sig = [r["m"].get("max_sigma_Pa", np.nan) for r in rs]
    if np.any(np.isfinite(sig)):
        nums += (f"; the largest bond stress of Eq. 22 reached {np.nanmax(sig) / 1e6:.3g} MPa "
                 f"(largest utilisation {np.nanmax([r['m'].get('max_utilisation', np.nan) for r in rs]):.3g})")
    if len(rs) < 2:
        return [Claim(text, nums or "no runs", f"{NA} (fewer than 2 runs)", rule)]
    verdict = strength_transition_verdict(s, [r["m"]["broken_bonds"] for r in rs])
    if len(rs) < expected_n:
        verdict += f" (on {len(rs)} of {expected_n} runs)"
    if k != {4e8}:
        verdict += f" (stiffness {sorted(k)}, not 4e8 only)"
    return [Claim(text, nums, verdict, rule)]


def study_failure_stiffness(done, out_dir, written, expected_n):
    strengths = sorted({r["p"]["bond_strength_Pa"] for r in done})
    fig, axes = plt.subplots(1, max(len(strengths), 1), figsize=(5 * max(len(strengths), 1), 4.2), squeeze=False)
    for ax, st in zip(axes[0], strengths):
        rs = sorted((r for r in done if r["p"]["bond_strength_Pa"] == st), key=lambda r: r["p"]["bond_k_n_per_area_N_m3"])
        tensile_curves(ax, rs, lambda r: f"k = {r['p']['bond_k_n_per_area_N_m3']:.3g} N/m^3")
        ax.set_title(f"Total tensile force, strength {st / 1e6:g} MPa (cf. Fig. 15)", fontsize=9)
    savefig(fig, out_dir, "fig15_tensile_force_vs_time", written)

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for st, c in zip(strengths, colours(len(strengths))):
        rs = sorted((r for r in done if r["p"]["bond_strength_Pa"] == st), key=lambda r: r["p"]["bond_k_n_per_area_N_m3"])
        k = [r["p"]["bond_k_n_per_area_N_m3"] for r in rs]
        axes[0].plot(k, [r["m"]["max_tensile_N"] for r in rs], "o-", color=c, label=f"{st / 1e6:g} MPa")
        axes[1].plot(k, [r["m"]["broken_bonds"] for r in rs], "o-", color=c, label=f"{st / 1e6:g} MPa")
        for ki, r in zip(k, rs):
            axes[0].annotate(r["m"]["mode"], (ki, r["m"]["max_tensile_N"]), fontsize=7, xytext=(2, 3),
                             textcoords="offset points")
    axes[0].set_ylabel("max total tensile force [N]"), axes[1].set_ylabel("broken bonds [-]")
    for ax in axes:
        ax.set_xlabel("bond stiffness k_n [N/m^3]"), ax.grid(alpha=0.3), ax.legend(fontsize=7, title="strength")
    axes[0].set_title("Max total tensile force vs stiffness (label = failure mode; cf. Fig. 16)", fontsize=9)
    savefig(fig, out_dir, "fig16_max_tensile_vs_stiffness", written)
    return [Claim("(No trend of SPEC's list is about the bond stiffness)", "runs reported in the table above",
                  "not applicable", "none")]


# ---------------------------------------------------------------------------------------
# Section 4: barrier types

def components_of(run):
    return [c for c in str(run["bonds_attrs"].get("components", "")).split(",") if c]


def study_barrier_types(done, out_dir, written, expected_n):
    order = {"I": 0, "II": 1, "III": 2}
    rs = sorted(done, key=lambda r: order.get(r["p"]["barrier_type"], 9))
    cs = ["C0", "C1", "C2", "C3", "C4"][: len(rs)]
    lab = lambda r: f"Barrier {r['p']['barrier_type']}"  # noqa: E731

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, c in zip(rs, cs):
        n = r["run"]["net"]
        if "max_elongation_x_m" in n:
            axes[0].plot(n["time_s"], n["max_elongation_x_m"], color=c, label=lab(r))
        from .plot_run import centre_column
        prof = centre_column(r["run"]["final"])
        if prof is not None:
            idx, _ = prof
            p1 = np.asarray(r["run"]["final"]["node_positions_m"], float)[idx]
            p0 = np.asarray(r["run"]["final"]["node_initial_positions_m"], float)[idx]
            axes[1].plot(p1[:, 0], p1[:, 1], "o-", ms=2, color=c, label=f"{lab(r)} final")
            axes[1].plot(p0[:, 0], p0[:, 1], ":", color="0.5")
    axes[0].set_xlabel("time [s]"), axes[0].set_ylabel("max elongation along x [m]")
    axes[1].set_xlabel("x [m]"), axes[1].set_ylabel("y [m]")
    axes[0].set_title("Max barrier elongation (cf. Fig. 18)", fontsize=10)
    axes[1].set_title("Centre-span profile at the end (dotted: initial)", fontsize=10)
    for ax in axes:
        ax.grid(alpha=0.3), ax.legend(fontsize=8)
    savefig(fig, out_dir, "fig18_elongation", written)

    fig, ax = plt.subplots(figsize=(7, 4.2))
    for r, c in zip(rs, cs):
        b = r["run"]["bonds"]
        if "total_force_N" in b:
            ax.plot(b["time_s"], b["total_force_N"], color=c, label=lab(r))
    ax.set_xlabel("time [s]"), ax.set_ylabel("total force in the barrier [N]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    ax.set_title("Total force in the barrier (Euclidean norm over bonds; cf. Fig. 19)", fontsize=10)
    savefig(fig, out_dir, "fig19_total_force", written)

    for key, fname, title in (("total_force_{}_N", "fig20_component_forces", "Total force per component (cf. Fig. 20)"),
                              ("mean_force_per_bond_{}_N", "fig21_mean_force_per_bond", "Mean force per bond per component (cf. Fig. 21)")):
        fig, axes = plt.subplots(1, max(len(rs), 1), figsize=(4.5 * max(len(rs), 1), 4), squeeze=False, sharey=True)
        for ax, r in zip(axes[0], rs):
            b = r["run"]["bonds"]
            for comp in components_of(r["run"]):
                if key.format(comp) in b:
                    ax.plot(b["time_s"], b[key.format(comp)], label=comp.replace("_", " "))
            ax.set_title(f"{lab(r)}: {title}", fontsize=8)
            ax.set_xlabel("time [s]"), ax.grid(alpha=0.3), ax.legend(fontsize=7)
        axes[0][0].set_ylabel("force [N]")
        savefig(fig, out_dir, fname, written)

    fig, axes = plt.subplots(1, max(len(rs), 1), figsize=(4.5 * max(len(rs), 1), 4), squeeze=False, sharey=True)
    for ax, r in zip(axes[0], rs):
        b = r["run"]["bonds"]
        comps = components_of(r["run"])
        if "max_bond_force_N" in b:
            ax.plot(b["time_s"], b["max_bond_force_N"], color="0.6", lw=0.8)
            if "max_bond_component" in b:
                w = np.rint(b["max_bond_component"]).astype(int)
                for ci in np.unique(w):
                    sel = w == ci
                    nm = comps[ci] if 0 <= ci < len(comps) else "none"
                    ax.plot(b["time_s"][sel], b["max_bond_force_N"][sel], ".", ms=3, label=nm.replace("_", " "))
        ax.set_title(f"{lab(r)}: largest bond force and its component (cf. Fig. 22)", fontsize=8)
        ax.set_xlabel("time [s]"), ax.grid(alpha=0.3), ax.legend(fontsize=7)
    axes[0][0].set_ylabel("largest bond force [N]")
    savefig(fig, out_dir, "fig22_largest_bond_force", written)

    cab = [r for r in rs if any(k.startswith("cable_") for k in r["run"]["bonds"])]
    if cab:
        fig, ax = plt.subplots(figsize=(7, 4.2))
        for r in cab:
            b = r["run"]["bonds"]
            for k in sorted((k for k in b if k.startswith("cable_")), key=lambda k: int(k.split("_")[1])):
                ax.plot(b["time_s"], b[k], label=f"{lab(r)} cable No. {k.split('_')[1]} (from the bottom)")
        ax.set_xlabel("time [s]"), ax.set_ylabel("cable force [N]"), ax.grid(alpha=0.3), ax.legend(fontsize=7)
        ax.set_title("Cable forces (cf. Fig. 23)", fontsize=10)
        savefig(fig, out_dir, "fig23_cable_forces", written)

    types = [r["p"]["barrier_type"] for r in rs]
    rule_dec = "strictly decreasing from Barrier I to II to III over the runs present"

    def decreasing(text, key, unit):
        vals = [r["m"][key] for r in rs]
        nums = ", ".join(f"{t}: {fmt(v)} {unit}" for t, v in zip(types, vals))
        if len(rs) < 2:
            return Claim(text, nums or "no runs", f"{NA} (fewer than 2 runs)", rule_dec)
        v = -np.asarray(vals, float)
        verdict = HOLDS if strictly_increasing(v) else FAILS
        if len(rs) < expected_n:
            verdict += f" (on {len(rs)} of {expected_n} runs)"
        return Claim(text, nums, verdict, rule_dec)

    claims = [decreasing("Double twists and cables reduce deformation (max elongation)", "max_elongation_m", "m"),
              decreasing("Double twists and cables reduce the peak impact force", "peak_impact_N", "N")]
    three = [r for r in rs if r["p"]["barrier_type"] == "III"]
    rule = "Barrier III: the peak over time of the mean force per bond, per component; holds if the cable's is the largest"
    if not three:
        claims.append(Claim("Cables carry the largest average force per bond", "no Barrier III run", f"{NA}", rule))
        claims.append(Claim("The lower cable peaks first", "no Barrier III run", f"{NA}", "peak times of the cables"))
    else:
        m = three[0]["m"]
        per = {c: m.get(f"max_mean_force_per_bond_{c}_N", np.nan) for c in components_of(three[0]["run"])}
        per = {c: v for c, v in per.items() if np.isfinite(v)}
        nums = ", ".join(f"{c}: {fmt(v)} N" for c, v in per.items())
        verdict = (HOLDS if per and max(per, key=per.get) == "cable" else FAILS) if "cable" in per else f"{NA} (no cable series)"
        claims.append(Claim("Cables carry the largest average force per bond", nums, verdict, rule))
        tk = sorted((k for k in m if k.startswith("t_peak_cable_")), key=lambda k: int(k.split("_")[3]))
        times = [m[k] for k in tk]
        nums = ", ".join(f"cable No. {k.split('_')[3]}: {fmt(t)} s" for k, t in zip(tk, times))
        rule = "time of each cable's peak force, cables numbered from the bottom; holds if No. 1 peaks strictly before every other"
        if len(times) < 2:
            claims.append(Claim("The lower cable peaks first", nums or "no cable series", f"{NA}", rule))
        else:
            claims.append(Claim("The lower cable peaks first", nums,
                                HOLDS if all(times[0] < t for t in times[1:]) else FAILS, rule))
    paper = {"I": 91.82, "II": 92.24, "III": 96.84}
    nums = ", ".join(f"{t}: {fmt(100 * r['m']['retained_fraction'])} % (paper {paper.get(t, 'n/a')} %)" for t, r in zip(types, rs))
    claims.append(Claim("Retained mass rises from Barrier I to III (SPEC's measured numbers, Fig. 8b: not in its "
                        "trend list)", nums,
                        (HOLDS if strictly_increasing([r["m"]["retained_fraction"] for r in rs]) else FAILS)
                        if len(rs) >= 2 else f"{NA} (fewer than 2 runs)", "strictly increasing from I to III"))
    return claims


# ---------------------------------------------------------------------------------------
# Group III: cables (static)

def study_cables(done, out_dir, written, expected_n):
    from .plot_cable_test import plot
    if done:
        written.append(plot([r["path"] for r in done], os.path.join(out_dir, "fig11_cable_profiles.png")))
    return [Claim("(No trend of SPEC's list is about the Group III load test)", "see fig11_cable_profiles.png",
                  "not applicable", "none")]


KINDS = {"slope": study_slope, "solid_fraction": study_solid_fraction,
         "failure_strength": study_failure_strength, "failure_stiffness": study_failure_stiffness,
         "barrier_types": study_barrier_types, "cables": study_cables}

# columns of the run table (metric key, header)
COLUMNS = [("peak_impact_N", "peak impact [N]"), ("stationary_impact_N", "stationary impact [N]"),
           ("F_T_N", "F_T [N]"), ("F_T_grains_N", "F_T grains only [N]"), ("retained_fraction", "retained fraction"),
           ("max_mean_velocity_x_m_s", "max mean v_x [m/s]"), ("max_elongation_m", "max elongation [m]"),
           ("max_tensile_N", "max total tensile [N]"), ("max_utilisation", "max bond utilisation"),
           ("broken_bonds", "broken bonds"),
           ("mode", "failure mode"), ("wall_time_s", "wall time [s]")]


def varying_columns(rows):
    keys = [k for k in rows[0][2] if k not in ("description", "tag", "out_dir")] if rows else []
    return [k for k in keys if len({repr(r[2][k]) for r in rows}) > 1] or ["preset"]


def summarize(study_dir, results_dir, table=None, extra_dirs=(), per_run=False):
    study_dir = os.path.abspath(study_dir)
    name, info = R.study_info(study_dir)
    if info["kind"] == "accuracy_cost":
        from .ladder import summarize_ladder
        return summarize_ladder(study_dir, results_dir, table)
    out_dir = results_dir if os.path.isabs(results_dir) else os.path.join(study_dir, results_dir)
    os.makedirs(out_dir, exist_ok=True)
    table = os.path.join(study_dir, table) if table and not os.path.isabs(table) else (table or R.default_table(study_dir))
    rows = R.study_rows(study_dir, table)
    search = [out_dir] + [os.path.abspath(d) for d in extra_dirs]
    done, missing = [], []
    for line, desc, p, stem in rows:
        path = R.find_h5(stem, search)
        if path is None or not complete(path):       # absent, running or cut short
            missing.append((line, desc, stem))
            continue
        run = R.load_run(path)
        m = R.metrics(run) if info["kind"] != "cables" else {"wall_time_s": run["wall_time_s"]}
        done.append(dict(line=line, desc=desc, p=p, stem=stem, path=path, run=run, m=m))
    written = []
    claims = KINDS[info["kind"]](done, out_dir, written, len(rows)) if done else []
    if per_run and info["kind"] != "cables":
        from .plot_run import plot_run
        for r in done:
            written += plot_run(r["path"], os.path.join(out_dir, "runs", r["stem"]), skipped=[])
    md = render(name, study_dir, table, search, rows, done, missing, claims, written, out_dir, info)
    with open(os.path.join(out_dir, "summary.md"), "w") as f:
        f.write(md)
    return dict(summary=os.path.join(out_dir, "summary.md"), figures=written, missing=missing, done=done)


def render(name, study_dir, table, search, rows, done, missing, claims, written, out_dir, info):
    rel = lambda p: os.path.relpath(p, R.REPO) if p.startswith(R.REPO) else p  # noqa: E731
    out = [f"# Study `{name}`", "",
           f"Table `{rel(table)}` ({len(rows)} rows); HDF5 files looked up in "
           + ", ".join(f"`{rel(d)}`" for d in search) + f". Ran: {len(done)} of {len(rows)}.", "",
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
            cells += [fmt(r["m"].get(k, np.nan)) for k, _ in COLUMNS] + [f"`{r['stem']}.h5`"]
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
