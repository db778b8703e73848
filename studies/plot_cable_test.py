"""Plot Group III runs' cable profiles (Fig. 11 style) from their HDF5 files, one panel a run.

    /usr/bin/python3 -m studies.plot_cable_test run1.h5 [run2.h5 ...] out.png
"""
import json
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot(h5_paths, png_path):
    fig, axes = plt.subplots(1, len(h5_paths), figsize=(4.5 * len(h5_paths), 3.8), squeeze=False)
    for ax, path in zip(axes[0], h5_paths):
        with h5py.File(path) as f:
            scene = json.loads(f.attrs["scene"])
            for name in sorted(f["cables"], key=lambda s: int(s.split("_")[1])):
                g = f["cables"][name]
                ax.plot(g["z_m"][:], g["normalised_x"][:], marker=".", ms=3,
                        label=f"cable No. {name.split('_')[1]}")
            rest = "at rest" if f.attrs.get("static_reached") else "NOT at rest"
        ax.set_title(f"{scene['name']} ({rest})", fontsize=9)
        ax.set_xlabel("z along the cable [m]")
        ax.set_ylabel("(x - x_min) / (x_max - x_min)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)
    plt.close(fig)
    return png_path


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    print(plot(sys.argv[1:-1], sys.argv[-1]))
