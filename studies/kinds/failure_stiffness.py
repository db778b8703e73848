"""Failure against the bond stiffness (Figs. 15-16)."""
from ._plot import colours, plt, savefig, tensile_curves


def figures(done, out_dir, written):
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
