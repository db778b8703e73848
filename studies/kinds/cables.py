"""Group III's static cable load test (Fig. 11)."""
import os




def figures(done, out_dir, written):
    from ..plot_cable_test import plot
    if done:
        written.append(plot([r["path"] for r in done], os.path.join(out_dir, "fig11_cable_profiles.png")))
