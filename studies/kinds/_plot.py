"""What the study kinds' figures share."""
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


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


MODES_ORDER = ("I", "II", "III", "IV", "none")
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
