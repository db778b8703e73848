"""Failure against the bond strength: tensile force and broken bonds (Figs. 13-14)."""
from ._plot import mode_points, plt, savefig, tensile_curves


def figures(done, out_dir, written):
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
