"""Group I: impact force, flow velocity and their relation against the slope (Figs. 5-7)."""
import numpy as np

from ..claims import velocity_force_fit
from ..formatting import fmt
from ._plot import _t, colours, plt, savefig


def figures(done, out_dir, written):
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

    v, f, ok, fit = velocity_force_fit(done)
    fig, ax = plt.subplots(figsize=(6, 4.2))
    ax.plot(v[ok], f[ok], "o", color="C0")
    for r, vi, fi in zip(done, v, f):
        if np.isfinite(vi) and np.isfinite(fi):
            ax.annotate(f"{r['p']['slope_deg']:g} deg", (vi, fi), fontsize=7, xytext=(3, 3), textcoords="offset points")
    if fit is not None:
        xx = np.linspace(v[ok].min(), v[ok].max(), 50)
        ax.plot(xx, fit[0] * xx + fit[1], "k--", lw=1,
                label=f"F = {fit[0]:.4g} v + {fit[1]:.4g}, R^2 = {fmt(fit[2], 3)}")
        ax.legend(fontsize=8)
    ax.set_xlabel("max mean flow velocity along x [m/s]"), ax.set_ylabel("peak impact force [N]")
    ax.grid(alpha=0.3)
    ax.set_title("Peak impact force vs max flow velocity (cf. Fig. 7)", fontsize=10)
    savefig(fig, out_dir, "fig07_peak_force_vs_velocity", written)
