"""The drag law's effect on one case: impact force and flow velocity per law (no paper figure)."""
from ._plot import _t, colours, plt, savefig


def figures(done, out_dir, written):
    rs = sorted(done, key=lambda r: r["p"]["drag_law"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, c in zip(rs, colours(len(rs))):
        run, law = r["run"], r["p"]["drag_law"]
        if "impact_force_N" in run["impact"]:
            axes[0].plot(_t(run, "impact"), run["impact"]["impact_force_N"], color=c, lw=1, label=law)
        if "mean_velocity_x_m_s" in run["debris"]:
            axes[1].plot(run["debris"]["time_s"], run["debris"]["mean_velocity_x_m_s"], color=c, lw=1.1, label=law)
    axes[0].set_ylabel("impact force [N]"), axes[1].set_ylabel("mean debris velocity along x [m/s]")
    axes[0].set_title("Impact force per drag law", fontsize=10)
    axes[1].set_title("Mean debris velocity per drag law", fontsize=10)
    for ax in axes:
        ax.set_xlabel("time [s]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    savefig(fig, out_dir, "drag_law_force_velocity", written)
