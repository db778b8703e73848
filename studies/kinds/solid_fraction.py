"""Group II: normalised force and retained mass against the solid fraction (Fig. 8)."""
from ..claims import by_fluid
from ._plot import plt, savefig


def figures(done, out_dir, written):
    style = {"mixture": ("o-", "C0"), "dry": ("s--", "C1")}
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for fluid, rs in by_fluid(done).items():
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
