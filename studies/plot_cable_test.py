"""Plot a Group III run's cable profiles (Fig. 11 style) from its HDF5 file.

    /usr/bin/python3 -m studies.plot_cable_test run.h5 out.png
"""
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def plot(h5_path, png_path):
    with h5py.File(h5_path) as f:
        fig, ax = plt.subplots(figsize=(6, 4))
        for name in sorted(f["cables"], key=lambda s: int(s.split("_")[1])):
            g = f["cables"][name]
            ax.plot(g["z_m"][:], g["normalised_x"][:], marker=".", label=f"cable No. {name.split('_')[1]}")
        ax.set_xlabel("z along the cable [m]")
        ax.set_ylabel("(x - x_min) / (x_max - x_min)")
        ax.set_title(h5_path.split("/")[-1])
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(png_path, dpi=120)
    return png_path


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    print(plot(sys.argv[1], sys.argv[2]))
