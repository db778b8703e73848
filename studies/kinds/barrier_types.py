"""Barriers I-III: elongation, forces per component, cables (Figs. 18-23)."""
import numpy as np

from ..claims import BARRIER_ORDER, components_of
from ._plot import plt, savefig


def figures(done, out_dir, written):
    rs = sorted(done, key=lambda r: BARRIER_ORDER.get(r["p"]["barrier_type"], 9))
    cs = ["C0", "C1", "C2", "C3", "C4"][: len(rs)]
    lab = lambda r: f"Barrier {r['p']['barrier_type']}"  # noqa: E731

    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for r, c in zip(rs, cs):
        n = r["run"]["net"]
        if "max_elongation_x_m" in n:
            axes[0].plot(n["time_s"], n["max_elongation_x_m"], color=c, label=lab(r))
        from ..plot_run import centre_column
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
