"""Twins of one case: the impact force of each (the scatter a single run sits in)."""
from ._plot import _t, colours, plt, savefig


def figures(done, out_dir, written):
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for r, c in zip(done, colours(len(done))):
        run = r["run"]
        if "impact_force_N" in run["impact"]:
            ax.plot(_t(run, "impact"), run["impact"]["impact_force_N"], color=c, lw=0.9, label=r["desc"])
    ax.set_xlabel("time [s]"), ax.set_ylabel("impact force [N]"), ax.grid(alpha=0.3), ax.legend(fontsize=8)
    ax.set_title("Impact force of the twins", fontsize=10)
    savefig(fig, out_dir, "twins_impact_force", written)
